"""Reactive pedestrians: where each person heads, and how they avoid each other, the static
world and the robot. Pure numpy (ORCA through the optional ``pyrvo`` package).

One crowd step (:class:`drake_nav.systems.crowd.CrowdSimulator` calls them in order):

1. :func:`advance_agenda` — each person's current waypoint: wait until the start time, head for
   the waypoints in order (a waypoint is reached within ``ARRIVAL`` m; a pause there is waited
   out), stand at the last;
2. :func:`preferred_velocities` — toward the current waypoint at the person's speed (slowing
   within ``SLOW_RADIUS`` of the last so as not to overshoot), zero while waiting or standing;
3. the model: :class:`OrcaCrowd` (van den Berg et al. 2011, reciprocal velocity obstacles: the
   RVO2 library through ``pyrvo``, CrowdNav's settings) or :func:`social_force_accelerations`
   (Helbing & Molnar 1995: a driving term, elliptic repulsion from other people, exponential
   repulsion from obstacles, a field-of-view weight), integrated by
   :func:`social_force_step`.

Obstacles are polygons (:func:`obstacle_polygons`): the room's walls, each box and each
cylinder (a 16-gon around it).
"""

import dataclasses as dc
import math

import numpy as np

__all__ = [
    "ARRIVAL",
    "Agenda",
    "OrcaCrowd",
    "OrcaParams",
    "SocialForceParams",
    "advance_agenda",
    "obstacle_polygons",
    "polygon_distances",
    "preferred_velocities",
    "social_force_accelerations",
    "social_force_step",
]

#: m: a waypoint is reached within this distance of the person's centre.
ARRIVAL = 0.25

#: m: within this of the last waypoint a person slows down in proportion (no overshoot).
SLOW_RADIUS = 0.5


@dc.dataclass(frozen=True)
class Agenda:
    """Each person's route as a plan to walk: waypoints, pauses, speed, start time.

    Attributes:
        waypoints: per person, (K, 2) m, in walking order (the first is where they stand).
        pauses: per person, (K,) s, standing time on reaching each waypoint.
        speeds: (P,) m/s, preferred walking speeds.
        start_times: (P,) s, when each starts walking.
    """

    waypoints: tuple
    pauses: tuple
    speeds: np.ndarray
    start_times: np.ndarray

    @classmethod
    def from_routes(cls, routes) -> "Agenda":
        """From scripted routes (:class:`drake_nav.pedestrians.Route`): the polyline's distinct
        points in order, a pause where the route stands at a point between two knots."""
        waypoints, pauses = [], []
        for r in routes:
            pts, stand = [np.asarray(r.points[0], float)], [0.0]
            for k in range(1, len(r.points)):
                if np.linalg.norm(r.points[k] - r.points[k - 1]) < 1e-9:
                    if k < len(r.points) - 1 and r.times[k - 1] >= r.start_time - 1e-9:
                        stand[-1] += float(r.times[k] - r.times[k - 1])
                    continue
                pts.append(np.asarray(r.points[k], float))
                stand.append(0.0)
            waypoints.append(np.array(pts))
            pauses.append(np.array(stand))
        return cls(
            tuple(waypoints),
            tuple(pauses),
            np.array([r.speed for r in routes], float),
            np.array([r.start_time for r in routes], float),
        )


def advance_agenda(
    agenda: Agenda, t: float, positions: np.ndarray, target: np.ndarray, wait_until: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(target, wait_until) after time ``t`` with the people at ``positions`` (P, 2).

    ``target[i]`` is the index of person i's current waypoint (0 until they start), and
    ``wait_until[i]`` the time their pause at the previous waypoint ends (-inf: none). A person
    who reaches their target (within ARRIVAL) moves on to the next, first waiting out the
    reached one's pause; the last is kept.
    """
    target, wait_until = target.copy(), wait_until.copy()
    for i, pts in enumerate(agenda.waypoints):
        if t < agenda.start_times[i]:
            continue
        if target[i] == 0 and len(pts) > 1:
            target[i] = 1
        k = int(target[i])
        if k >= len(pts) - 1 or t < wait_until[i]:
            continue
        if np.linalg.norm(positions[i] - pts[k]) <= ARRIVAL:
            pause = float(agenda.pauses[i][k])
            if pause > 0.0 and not np.isfinite(wait_until[i]):
                wait_until[i] = t + pause
                continue
            wait_until[i] = -np.inf
            target[i] = k + 1
    return target, wait_until


def preferred_velocities(
    agenda: Agenda, t: float, positions: np.ndarray, target: np.ndarray, wait_until: np.ndarray
) -> np.ndarray:
    """(P, 2) m/s: toward each person's current waypoint at their speed; zero before the start,
    during a pause and at the last waypoint (slowing within SLOW_RADIUS of it)."""
    out = np.zeros((len(agenda.waypoints), 2))
    for i, pts in enumerate(agenda.waypoints):
        if t < agenda.start_times[i] or t < wait_until[i] or len(pts) < 2:
            continue
        k = int(target[i])
        d = pts[k] - positions[i]
        dist = float(np.hypot(*d))
        if dist < 1e-9:
            continue
        speed = agenda.speeds[i]
        if k == len(pts) - 1:
            speed *= min(dist / SLOW_RADIUS, 1.0)
            if dist <= 0.05:
                continue
        out[i] = d / dist * speed
    return out


# ---- static obstacles ---------------------------------------------------------------------


def _rect(cx, cy, sx, sy, yaw=0.0) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    corners = np.array([[-sx, -sy], [sx, -sy], [sx, sy], [-sx, sy]]) / 2.0
    return corners @ np.array([[c, s], [-s, c]]) + [cx, cy]  # counterclockwise


def obstacle_polygons(world, wall_thickness: float = 0.1, cylinder_sides: int = 16) -> list:
    """Counterclockwise polygons (each (V, 2) m) of the scenario's static world: four walls
    just outside the bounds (when ``world.walls``), each box, each cylinder (a regular
    polygon circumscribing it)."""
    polys = []
    if world.walls:
        x0, y0, x1, y1 = world.bounds
        t, w, h = wall_thickness, x1 - x0, y1 - y0
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        polys += [
            _rect(cx, y0 - t / 2, w + 2 * t, t),
            _rect(cx, y1 + t / 2, w + 2 * t, t),
            _rect(x0 - t / 2, cy, t, h),
            _rect(x1 + t / 2, cy, t, h),
        ]
    for b in world.boxes:
        polys.append(_rect(b.center[0], b.center[1], b.size[0], b.size[1], b.yaw))
    for c in world.cylinders:
        a = np.linspace(0.0, 2 * math.pi, cylinder_sides, endpoint=False)
        r = c.radius / math.cos(math.pi / cylinder_sides)
        polys.append(np.column_stack([c.center[0] + r * np.cos(a), c.center[1] + r * np.sin(a)]))
    return polys


def polygon_distances(points: np.ndarray, polygons: list) -> tuple[np.ndarray, np.ndarray]:
    """For each point (P, 2): the distance (m) to the nearest polygon's boundary (negative
    inside) and the unit vector pointing out of that polygon there (P, 2): from the nearest
    boundary point to the point outside, from the point to it inside."""
    points = np.asarray(points, float).reshape(-1, 2)
    best = np.full(len(points), np.inf)
    away = np.zeros((len(points), 2))
    for poly in polygons:
        a = poly
        b = np.roll(poly, -1, axis=0)
        ab = b - a  # (V, 2)
        ap = points[:, None, :] - a[None]  # (P, V, 2)
        s = np.clip(np.sum(ap * ab, -1) / np.maximum(np.sum(ab * ab, -1), 1e-12), 0.0, 1.0)
        closest = a[None] + s[..., None] * ab[None]
        diff = points[:, None, :] - closest
        dist = np.hypot(diff[..., 0], diff[..., 1])  # (P, V)
        j = np.argmin(dist, axis=1)
        d = dist[np.arange(len(points)), j]
        vec = diff[np.arange(len(points)), j]
        # Inside a counterclockwise polygon every edge has the point on its left.
        cross = ab[None, :, 0] * ap[..., 1] - ab[None, :, 1] * ap[..., 0]
        inside = np.all(cross > 0.0, axis=1)
        unit = vec / np.maximum(d, 1e-12)[:, None]
        d = np.where(inside, -d, d)
        unit = np.where(inside[:, None], -unit, unit)
        closer = d < best
        best = np.where(closer, d, best)
        away = np.where(closer[:, None], unit, away)
    return best, away


# ---- social force (Helbing & Molnar 1995) -------------------------------------------------


@dc.dataclass(frozen=True)
class SocialForceParams:
    """Helbing & Molnar (1995)'s social force model, their published values.

    Attributes:
        tau: s, relaxation time of the driving term (0.5).
        v0_ab: m^2/s^2, strength of the repulsive potential between people (2.1).
        sigma: m, its range (0.3).
        step_time: s, the Delta t of the elliptic potential's semi-minor axis (2).
        u0: m^2/s^2, strength of the obstacle potential (10).
        r_obstacle: m, its range (0.2).
        phi_deg: deg, half the angle of sight (100: 200 degrees in all).
        c_behind: weight of a force from outside the sight (0.5).
        max_speed_factor: the speed is capped at this x the preferred speed (1.3).
    """

    tau: float = 0.5
    v0_ab: float = 2.1
    sigma: float = 0.3
    step_time: float = 2.0
    u0: float = 10.0
    r_obstacle: float = 0.2
    phi_deg: float = 100.0
    c_behind: float = 0.5
    max_speed_factor: float = 1.3


def _semi_minor(r: np.ndarray, step: np.ndarray) -> np.ndarray:
    """b of the elliptic potential: 2b = sqrt((|r| + |r - s|)^2 - |s|^2), with r the offset
    from b to a and s = v_b Delta t e_b the step b makes."""
    n1 = np.hypot(r[..., 0], r[..., 1])
    d = r - step
    n2 = np.hypot(d[..., 0], d[..., 1])
    s2 = np.sum(step * step, -1)
    return 0.5 * np.sqrt(np.maximum((n1 + n2) ** 2 - s2, 1e-12))


def _sight(e: np.ndarray, force: np.ndarray, params: SocialForceParams) -> np.ndarray:
    """The field-of-view weight: 1 where the force's source lies within phi of the walking
    direction e (-force within phi of e), c_behind otherwise."""
    norm = np.hypot(force[..., 0], force[..., 1])
    seen = np.sum(e * -force, -1) >= norm * math.cos(math.radians(params.phi_deg))
    return np.where(seen, 1.0, params.c_behind)


def social_force_accelerations(
    positions: np.ndarray,
    velocities: np.ndarray,
    preferred: np.ndarray,
    radii: np.ndarray,
    others: np.ndarray,
    other_velocities: np.ndarray,
    other_radii: np.ndarray,
    polygons: list,
    params: SocialForceParams | None = None,
    self_index: np.ndarray | None = None,
) -> np.ndarray:
    """(P, 2) m/s^2 on each person: (v0 e - v) / tau + sum_b w f_ab + w f_aB.

    ``others`` (Q, 2) with velocities (Q, 2) and radii (Q,) are the bodies people avoid (the
    other people and, when visible, the robot); ``self_index`` (P,) gives each person's own
    row among them (-1: none), which does not repel it. f_ab = -grad_r V0 exp(-(b - R) / sigma)
    with b the elliptic potential's semi-minor axis (:func:`_semi_minor`; a numerical gradient,
    central differences of 1 mm) and R = r_a + r_b; f_aB = (U0 / R_obst) exp(-d / R_obst) away
    from the nearest obstacle point at distance d from the person's centre, as the paper has
    it. Beyond the 1995 paper, which treats people as points: b is measured between body
    surfaces (by the radii), else 0.3 m bodies walking head-on at a standing one came to rest
    overlapping it. (Measured from the body's surface, d made the obstacle term 4.5 times as
    strong for a 0.3 m body, and a person could not enter a 1.0 m doorway at all.)
    """
    params = params or SocialForceParams()
    speed_pref = np.hypot(preferred[:, 0], preferred[:, 1])
    e = np.where(
        speed_pref[:, None] > 1e-9, preferred / np.maximum(speed_pref, 1e-9)[:, None], 0.0
    )
    acc = (preferred - velocities) / params.tau
    if len(others):
        other_speed = np.hypot(other_velocities[:, 0], other_velocities[:, 1])
        e_b = np.where(
            other_speed[:, None] > 1e-9,
            other_velocities / np.maximum(other_speed, 1e-9)[:, None],
            0.0,
        )
        step = (other_speed * params.step_time)[:, None] * e_b  # (Q, 2)
        reach = np.asarray(radii, float)[:, None] + np.asarray(other_radii, float)[None, :]
        r = positions[:, None, :] - others[None, :, :]  # (P, Q, 2)

        def potential(rr):
            gap = np.maximum(_semi_minor(rr, step[None]) - reach, 0.0)
            return params.v0_ab * np.exp(-gap / params.sigma)

        h = 1e-3
        grad = np.zeros_like(r)
        for axis in range(2):
            dr = np.zeros(2)
            dr[axis] = h
            grad[..., axis] = (potential(r + dr) - potential(r - dr)) / (2 * h)
        force = -grad
        if self_index is not None:
            rows = np.flatnonzero(np.asarray(self_index) >= 0)
            force[rows, np.asarray(self_index)[rows]] = 0.0
        w = _sight(e[:, None, :], force, params)
        acc = acc + np.sum(w[..., None] * force, axis=1)
    if polygons:
        d, away = polygon_distances(positions, polygons)
        f = (params.u0 / params.r_obstacle) * np.exp(-np.maximum(d, 0.0) / params.r_obstacle)
        force = f[:, None] * away
        acc = acc + _sight(e, force, params)[:, None] * force
    return acc


def social_force_step(
    positions, velocities, accelerations, dt: float, max_speeds: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Semi-implicit Euler over dt: v += a dt (capped at max_speeds), then p += v dt."""
    v = velocities + accelerations * dt
    speed = np.hypot(v[:, 0], v[:, 1])
    scale = np.where(speed > max_speeds, max_speeds / np.maximum(speed, 1e-12), 1.0)
    v = v * scale[:, None]
    return positions + v * dt, v


# ---- ORCA (RVO2 through pyrvo) --------------------------------------------------------------


@dc.dataclass(frozen=True)
class OrcaParams:
    """ORCA's agent settings, CrowdNav's (Chen et al. 2019) for its humans.

    Attributes:
        neighbor_dist: m, other agents farther than this are ignored (10).
        max_neighbors: most neighbours considered (10).
        time_horizon: s, toward other agents (5).
        time_horizon_obst: s, toward obstacles (5).
        safety_space: m, added to each person's radius (0.01).
        max_speed_factor: an agent's speed cap, x its preferred speed (1.0).
    """

    neighbor_dist: float = 10.0
    max_neighbors: int = 10
    time_horizon: float = 5.0
    time_horizon_obst: float = 5.0
    safety_space: float = 0.01
    max_speed_factor: float = 1.0


class OrcaCrowd:
    """ORCA velocities for the people, one step at a time, from their states alone.

    The RVO2 simulator holds the static obstacles (built once) and one agent per person (plus
    one for the robot where it is visible); each :meth:`velocities` call sets every agent's
    position, velocity and preferred velocity from its arguments before the step, so nothing
    carries over between calls (the crowd's state lives in the caller's Context).

    Raises:
        ImportError: ``pyrvo`` is not installed (``pip install 'drake-nav[crowds]'``).
    """

    def __init__(
        self,
        radii: np.ndarray,
        speeds: np.ndarray,
        polygons: list,
        dt: float,
        params: OrcaParams = OrcaParams(),
        robot_radius: float | None = None,
    ):
        try:
            import pyrvo
        except ImportError as e:  # pragma: no cover - exercised without the extra
            raise ImportError(
                "crowd_model kind orca needs the pyrvo package: pip install 'drake-nav[crowds]'"
            ) from e
        self._pyrvo = pyrvo
        sim = pyrvo.RVOSimulator()
        sim.set_time_step(float(dt))
        for poly in polygons:
            sim.add_obstacle([[float(x), float(y)] for x, y in poly])
        sim.process_obstacles()

        def add(radius: float, max_speed: float) -> None:
            sim.add_agent(
                [0.0, 0.0],
                params.neighbor_dist,
                params.max_neighbors,
                params.time_horizon,
                params.time_horizon_obst,
                float(radius) + params.safety_space,
                float(max_speed),
                [0.0, 0.0],
            )

        self.n_people = len(radii)
        for r, s in zip(radii, speeds, strict=True):
            add(r, s * params.max_speed_factor)
        self.robot = robot_radius is not None
        if self.robot:
            add(robot_radius, 10.0)  # its velocity is set each step, never limited
        self._sim = sim

    def velocities(
        self,
        positions: np.ndarray,
        velocities: np.ndarray,
        preferred: np.ndarray,
        robot_position: np.ndarray | None = None,
        robot_velocity: np.ndarray | None = None,
    ) -> np.ndarray:
        """(P, 2) m/s: each person's ORCA velocity for the next step."""
        sim = self._sim
        for i in range(self.n_people):
            sim.set_agent_position(i, [float(x) for x in positions[i]])
            sim.set_agent_velocity(i, [float(x) for x in velocities[i]])
            sim.set_agent_pref_velocity(i, [float(x) for x in preferred[i]])
        if self.robot:
            j = self.n_people
            far = robot_position is None
            p = np.array([1e6, 1e6]) if far else robot_position
            u = np.zeros(2) if far else robot_velocity
            sim.set_agent_position(j, [float(x) for x in p])
            sim.set_agent_velocity(j, [float(x) for x in u])
            sim.set_agent_pref_velocity(j, [float(x) for x in u])
        sim.do_step()
        out = np.zeros((self.n_people, 2))
        for i in range(self.n_people):
            vel = sim.get_agent_velocity(i)
            out[i] = (vel.x, vel.y)
        return out
