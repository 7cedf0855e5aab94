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
    """A person's timed route: at ``times[k]`` the person is at ``points[k]``, linear between.

    Attributes:
        times: (K,) s, strictly increasing, starting at 0.
        points: (K, 2) m.
        speed: m/s, the (jittered) walking speed.
        start_time: s, the (jittered) time the person starts walking.
        arrival_time: s, when the person reaches the last waypoint.
    """

    times: np.ndarray
    points: np.ndarray
    speed: float
    start_time: float
    arrival_time: float

    def position(self, t: float) -> np.ndarray:
        """Position (m) at time t."""
        return np.array([np.interp(t, self.times, self.points[:, i]) for i in range(2)])

    @property
    def length(self) -> float:
        """Walked distance (m)."""
        return float(np.sum(np.linalg.norm(np.diff(self.points, axis=0), axis=1)))


def pedestrian_route(spec: PedestrianSpec, seed: int, index: int) -> Route:
    """The route of pedestrian ``index``, its speed and start time jittered from ``seed``.

    speed = spec.speed + U(-speed_jitter, +speed_jitter);
    start_time = spec.start_time + U(0, start_time_jitter).
    The person stands at the first waypoint until start_time, walks the waypoints in order at
    constant speed, then stands at the last one.
    """
    rng = rng_for(seed, "pedestrian", index)
    speed = spec.speed + rng.uniform(-spec.speed_jitter, spec.speed_jitter)
    start = spec.start_time + rng.uniform(0.0, spec.start_time_jitter)
    pts = np.asarray(spec.waypoints, float).reshape(-1, 2)
    # Drop repeated waypoints: a zero-length segment would repeat a knot time.
    keep = np.concatenate([[True], np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-9])
    pts = pts[keep]
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    walk_times = start + np.concatenate([[0.0], np.cumsum(seg / speed)])
    arrival = float(walk_times[-1])
    times = [0.0] if start > 0 else []
    points = [pts[0]] if start > 0 else []
    times += list(walk_times)
    points += list(pts)
    times.append(arrival + HOLD_AFTER_ARRIVAL)
    points.append(pts[-1])
    return Route(np.array(times), np.array(points), float(speed), float(start), arrival)
