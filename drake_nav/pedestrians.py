"""Scripted pedestrian routes: waypoints, speed and start time to a timed polyline.

Pure numpy (no pydrake): the world builder turns the knots into a Drake trajectory.
"""

import dataclasses as dc

import numpy as np

from drake_nav.scenario import PedestrianSpec
from drake_nav.seeding import rng_for

__all__ = ["Route", "pedestrian_route"]

#: How long (s) a route holds its last waypoint after arriving; longer than any episode.
HOLD_AFTER_ARRIVAL = 1.0e4


@dc.dataclass(frozen=True)
class Route:
    """A person's timed route: at ``times[k]`` the person's path point is ``points[k]``.

    The person walks the polyline linearly in time, plus a lateral gait sway (see
    :func:`pedestrian_route`).

    Attributes:
        times: (K,) s, strictly increasing, starting at 0.
        points: (K, 2) m, the polyline (waypoints) at those times.
        speed: m/s, the (jittered) walking speed.
        start_time: s, the (jittered) time the person starts walking.
        arrival_time: s, when the person reaches the last waypoint.
        sway: m, amplitude of the lateral sway.
        sway_frequency: Hz.
        sway_phase: rad.
    """

    times: np.ndarray
    points: np.ndarray
    speed: float
    start_time: float
    arrival_time: float
    sway: float = 0.0
    sway_frequency: float = 0.9
    sway_phase: float = 0.0

    def path_position(self, t: np.ndarray | float) -> np.ndarray:
        """Position (m) on the polyline at time(s) t, without sway: (2,) or (N, 2)."""
        t = np.asarray(t, float)
        out = np.stack([np.interp(t, self.times, self.points[:, i]) for i in range(2)], -1)
        return out

    def position(self, t: np.ndarray | float) -> np.ndarray:
        """Position (m) at time(s) t, sway included: (2,) or (N, 2)."""
        t = np.asarray(t, float)
        base = self.path_position(t)
        if self.sway <= 0 or len(self.points) < 2:
            return base
        tt = np.atleast_1d(t)
        seg = np.clip(np.searchsorted(self.times, tt, side="right") - 1, 0, len(self.times) - 2)
        d = self.points[seg + 1] - self.points[seg]
        length = np.linalg.norm(d, axis=1)
        moving = length > 1e-9
        normal = np.where(moving[:, None], np.column_stack([-d[:, 1], d[:, 0]]), 0.0)
        normal /= np.where(moving, length, 1.0)[:, None]
        # Fade in and out over SWAY_FADE metres of each leg: no jump at starts and corners.
        along = (tt - self.times[seg]) * self.speed
        fade = np.clip(np.minimum(along, length - along) / SWAY_FADE, 0.0, 1.0) * moving
        walking = (tt >= self.start_time) & (tt <= self.arrival_time)
        phase = 2 * np.pi * self.sway_frequency * (tt - self.start_time) + self.sway_phase
        offset = self.sway * np.sin(phase) * fade * walking
        out = np.atleast_2d(base) + offset[:, None] * normal
        return out.reshape(base.shape)

    def sampled(self, rate_hz: float = 20.0) -> tuple[np.ndarray, np.ndarray]:
        """Knot times (s) and positions (m, (N, 2)) for a trajectory source: the route's knots
        plus samples at ``rate_hz`` while walking (when there is sway)."""
        if self.sway <= 0:
            return self.times, self.points
        walk = np.arange(self.start_time, self.arrival_time, 1.0 / rate_hz)
        times = np.unique(np.concatenate([self.times, walk]))
        return times, self.position(times)

    @property
    def length(self) -> float:
        """Walked distance (m) along the polyline."""
        return float(np.sum(np.linalg.norm(np.diff(self.points, axis=0), axis=1)))


#: Distance (m) over which the sway fades in after a waypoint and out before the next.
SWAY_FADE = 0.5


def _behavior_waypoints(pts: np.ndarray, distance: float, spec: PedestrianSpec):
    """The route of a `stop` or `reverse` behaviour: the waypoints up to ``distance`` along
    the polyline, then (stop) a pause of behavior_duration and the rest of the route, or
    (reverse) back along the walked part to the first waypoint."""
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    if distance >= cum[-1]:
        return pts, np.zeros(len(pts))  # it arrives before the behaviour's time
    k = int(np.searchsorted(cum, distance, side="right") - 1)
    p = pts[k] + (pts[k + 1] - pts[k]) * (distance - cum[k]) / seg[k]
    walked = np.vstack([pts[: k + 1], p])
    if np.linalg.norm(walked[-1] - walked[-2]) < 1e-9:
        walked = walked[:-1]
    if spec.behavior == "stop":
        rest = pts[k + 1 :]
        out = np.vstack([walked, rest])
        pauses = np.zeros(len(out))
        pauses[len(walked) - 1] = spec.behavior_duration
        return out, pauses
    back = walked[::-1][1:]
    out = np.vstack([walked, back])
    return out, np.zeros(len(out))


def pedestrian_route(spec: PedestrianSpec, seed: int, index: int) -> Route:
    """The route of pedestrian ``index``, its speed and start time jittered from ``seed``.

    speed = spec.speed + U(-speed_jitter, +speed_jitter);
    start_time = spec.start_time + U(0, start_time_jitter).
    The person stands at the first waypoint until start_time, walks the waypoints in order at
    constant speed along the polyline, then stands at the last one. Behaviours: ``stop`` halts
    ``behavior_time`` s after starting to walk, stands ``behavior_duration`` s (default: for
    good) and walks on; ``reverse`` turns back at ``behavior_time`` and walks back to the
    first waypoint. While walking the body
    sways sideways like a walking person's: ``sway * sin(2 pi sway_frequency t + phase)``
    across the direction of walking (phase drawn from the seed), faded out near waypoints.
    """
    rng = rng_for(seed, "pedestrian", index)
    speed = spec.speed + rng.uniform(-spec.speed_jitter, spec.speed_jitter)
    start = spec.start_time + rng.uniform(0.0, spec.start_time_jitter)
    phase = rng.uniform(0.0, 2 * np.pi)
    pts = np.asarray(spec.waypoints, float).reshape(-1, 2)
    # Drop repeated waypoints: a zero-length segment would repeat a knot time.
    keep = np.concatenate([[True], np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-9])
    pts = pts[keep]
    pauses = np.zeros(len(pts))  # s, standing time at each waypoint
    if spec.behavior in ("stop", "reverse") and len(pts) >= 2:
        pts, pauses = _behavior_waypoints(pts, speed * spec.behavior_time, spec)
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    walk_times = start + np.concatenate([[0.0], np.cumsum(seg / speed)])
    walk_times += np.concatenate([[0.0], np.cumsum(pauses[:-1])])
    arrival = float(walk_times[-1])
    times = [0.0] if start > 0 else []
    points = [pts[0]] if start > 0 else []
    for k, (tk, pk) in enumerate(zip(walk_times, pts, strict=True)):
        times.append(tk)
        points.append(pk)
        if pauses[k] > 0 and k < len(pts) - 1:
            times.append(tk + pauses[k])
            points.append(pk)
    times.append(arrival + HOLD_AFTER_ARRIVAL)
    points.append(pts[-1])
    return Route(
        np.array(times),
        np.array(points),
        float(speed),
        float(start),
        arrival,
        sway=spec.sway,
        sway_frequency=spec.sway_frequency,
        sway_phase=float(phase),
    )
