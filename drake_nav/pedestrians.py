"""Scripted pedestrian routes: waypoints, speed and start time to a timed polyline.

Pure numpy (no pydrake): the world builder turns the knots into a Drake trajectory.
"""

import dataclasses as dc
from functools import partial

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from drake_nav.scenario import PedestrianSpec, Scenario, ScenarioError, static_distance
from drake_nav.seeding import rng_for

__all__ = ["Route", "generated_pedestrians", "pedestrian_route", "scenario_for_seed"]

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


#: Grid (m) on which `random` people plan their walks.
RANDOM_GRID = 0.25


def _clear_segment(scenario: Scenario, a: np.ndarray, b: np.ndarray, clearance: float) -> bool:
    n = max(int(np.ceil(np.linalg.norm(b - a) / 0.05)), 1)
    pts = a + (b - a) * np.linspace(0.0, 1.0, n + 1)[:, None]
    return bool(np.all(static_distance(scenario, pts) > clearance))


def random_waypoints(spec: PedestrianSpec, scenario: Scenario, rng: np.random.Generator):
    """A `random` person's route: a start drawn in free space (>= 1.5 m from the robot's
    start), then legs to goals drawn in free space (>= 3 m away when possible, never within
    0.8 m of the robot's goal), each walked along the shortest 8-connected path on a
    RANDOM_GRID grid of cells clear of the static obstacles by the person's radius + 0.15 m
    (scipy's Dijkstra), shortcut where the straight line stays clear; legs until the walk
    outlasts the scenario's time limit.

    Raises:
        ValueError: no free cell to start in.
    """
    x0, y0, x1, y1 = scenario.world.bounds
    xs = np.arange(x0 + RANDOM_GRID / 2, x1, RANDOM_GRID)
    ys = np.arange(y0 + RANDOM_GRID / 2, y1, RANDOM_GRID)
    gx, gy = np.meshgrid(xs, ys)
    centres = np.column_stack([gx.ravel(), gy.ravel()])
    margin = spec.radius + 0.15
    free = static_distance(scenario, centres) > margin
    if scenario.world.walls is False:
        inside = (centres[:, 0] > x0 + margin) & (centres[:, 0] < x1 - margin)
        free &= inside & (centres[:, 1] > y0 + margin) & (centres[:, 1] < y1 - margin)
    start_ok = free & (np.linalg.norm(centres - scenario.robot.start[:2], axis=1) >= 1.5)
    goal_ok = free & (np.linalg.norm(centres - scenario.robot.goal, axis=1) >= 0.8)
    if not start_ok.any():
        raise ValueError("behavior random: no free space to start in")
    # 8-connected graph over the free cells.
    ny, nx = gx.shape
    idx = np.arange(nx * ny).reshape(ny, nx)
    rows, cols, w = [], [], []
    for di, dj in ((0, 1), (1, 0), (1, 1), (1, -1)):
        src = idx[0 : ny - di, max(0, -dj) : nx - max(0, dj)].ravel()
        dst = idx[di:ny, max(0, dj) : nx - max(0, -dj)].ravel()
        ok = free[src] & free[dst]
        rows.append(src[ok])
        cols.append(dst[ok])
        w.append(np.full(ok.sum(), RANDOM_GRID * np.hypot(di, dj)))
    graph = coo_matrix(
        (np.concatenate(w), (np.concatenate(rows), np.concatenate(cols))), shape=(nx * ny,) * 2
    ).tocsr()
    here = int(rng.choice(np.flatnonzero(start_ok)))
    points = [centres[here]]
    walked, horizon = 0.0, spec.speed * scenario.time_limit
    for _ in range(20):
        dist, pred = dijkstra(graph, directed=False, indices=here, return_predecessors=True)
        reach = goal_ok & np.isfinite(dist) & (np.arange(len(dist)) != here)
        far = reach & (dist >= 3.0)
        pool = np.flatnonzero(far if far.any() else reach)
        if len(pool) == 0:
            break
        goal = int(rng.choice(pool))
        cells = [goal]
        while cells[-1] != here:
            cells.append(int(pred[cells[-1]]))
        path = centres[cells[::-1]]
        # Shortcut: from each kept point, the farthest later one in clear line of sight.
        i, kept = 0, []
        while i < len(path) - 1:
            j = len(path) - 1
            while j > i + 1 and not _clear_segment(scenario, path[i], path[j], spec.radius + 0.05):
                j -= 1
            kept.append(path[j])
            i = j
        points.extend(kept)
        walked += float(dist[goal])
        here = goal
        if walked >= horizon:
            break
    return np.array(points)


def pedestrian_route(
    spec: PedestrianSpec, seed: int, index: int, scenario: Scenario | None = None
) -> Route:
    """The route of pedestrian ``index``, its speed and start time jittered from ``seed``.

    speed = spec.speed + U(-speed_jitter, +speed_jitter);
    start_time = spec.start_time + U(0, start_time_jitter).
    The person stands at the first waypoint until start_time, walks the waypoints in order at
    constant speed along the polyline, then stands at the last one. Behaviours: ``stop`` halts
    ``behavior_time`` s after starting to walk, stands ``behavior_duration`` s (default: for
    good) and walks on; ``reverse`` turns back at ``behavior_time`` and walks back to the
    first waypoint; ``random`` walks :func:`random_waypoints` (needs ``scenario``). While
    walking the body sways sideways like a walking person's:
    ``sway * sin(2 pi sway_frequency t + phase)`` across the direction of walking (phase drawn
    from the seed), faded out near waypoints.
    """
    rng = rng_for(seed, "pedestrian", index)
    speed = spec.speed + rng.uniform(-spec.speed_jitter, spec.speed_jitter)
    start = spec.start_time + rng.uniform(0.0, spec.start_time_jitter)
    phase = rng.uniform(0.0, 2 * np.pi)
    if spec.behavior == "random":
        if scenario is None:
            raise ValueError("behavior random needs the scenario (its static geometry)")
        pts = random_waypoints(spec, scenario, rng_for(seed, "pedestrian_walk", index))
    else:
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


#: Draws per person before a generator gives up (the room is too full for its people).
GENERATOR_ATTEMPTS = 2000


def generated_pedestrians(scenario: Scenario, seed: int) -> list[PedestrianSpec]:
    """The people ``scenario.generator`` draws for ``seed`` (see
    :class:`~drake_nav.scenario.GeneratorSpec`), each walking from its start to its goal.

    Raises:
        ScenarioError: no start or goal found within the bounds, clear of the others, after
            GENERATOR_ATTEMPTS draws (too many people for the room).
    """
    g = scenario.generator
    if g.kind == "none":
        return []
    rng = rng_for(seed, "crowd_generator")
    x0, y0, x1, y1 = scenario.world.bounds
    centre = np.array([(x0 + x1) / 2, (y0 + y1) / 2])
    r_robot = scenario.params.platform.robot_radius
    starts = [(np.asarray(scenario.robot.start[:2], float), r_robot)]
    goals = [(np.asarray(scenario.robot.goal, float), r_robot)]

    def clear(p, taken):
        inside = x0 + g.person_radius <= p[0] <= x1 - g.person_radius
        inside = inside and y0 + g.person_radius <= p[1] <= y1 - g.person_radius
        return inside and all(
            np.linalg.norm(p - q) >= g.person_radius + r + g.discomfort for q, r in taken
        )

    def draw(make, taken, what):
        for _ in range(GENERATOR_ATTEMPTS):
            p = make()
            if clear(p, taken):
                return p
        raise ScenarioError(
            scenario.source or None,
            "generator.people",
            g.people,
            f"no clear {what} for person {len(taken)} in {GENERATOR_ATTEMPTS} draws: too many "
            "people for the room",
        )

    def on_circle():
        angle = rng.uniform(0.0, 2 * np.pi)
        offset = (rng.random(2) - 0.5) * g.noise
        return centre + g.radius * np.array([np.cos(angle), np.sin(angle)]) + offset

    def in_half(side):
        x = rng.random() * g.width / 2 * side
        return centre + np.array([x, (rng.random() - 0.5) * g.width])

    out = []
    for _ in range(g.people):
        if g.kind == "circle_crossing":
            # The goal is the start's reflection through the centre: both must be clear.
            start = draw(
                lambda: _with_clear_mirror(on_circle, centre, clear, starts + goals),
                starts + goals,
                "start",
            )
            goal = 2 * centre - start
        else:  # square_crossing: a side drawn per person, the goal in the other half
            side = 1.0 if rng.random() < 0.5 else -1.0
            start = draw(partial(in_half, side), starts, "start")
            goal = draw(partial(in_half, -side), goals, "goal")
        starts.append((start, g.person_radius))
        goals.append((goal, g.person_radius))
        out.append(
            PedestrianSpec(
                waypoints=[start.tolist(), goal.tolist()], speed=g.speed, radius=g.person_radius
            )
        )
    return out


def _with_clear_mirror(make, centre, clear, taken):
    """A point from ``make`` whose reflection through ``centre`` is clear too (else a point
    that fails ``clear``, so that the caller draws again)."""
    p = make()
    return p if clear(2 * centre - p, taken) else np.full(2, np.inf)


def scenario_for_seed(scenario: Scenario, seed: int) -> Scenario:
    """The scenario with its generator's people for ``seed`` added to ``pedestrians`` (and the
    generator then off); the scenario itself where it has none."""
    if scenario.generator.kind == "none":
        return scenario
    people = generated_pedestrians(scenario, seed)
    return dc.replace(
        scenario,
        pedestrians=[*scenario.pedestrians, *people],
        generator=dc.replace(scenario.generator, kind="none"),
    )
