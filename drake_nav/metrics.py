"""Social-navigation metrics of an episode, from its ground-truth trajectory (pure numpy).

Beside the EpisodeMonitor's (outcome, time to goal, path length, least distances, time within
0.45 m of a person, danger rate, impact speed, mean |dw/dt|), the field's standard ones
(Francis et al. 2023; CrowdNav; SocNavBench):

- ``path_efficiency``: the shortest collision-free path's length over the path driven (success
  only): the shortest 16-neighbour grid route on the scenario's known static geometry with the
  robot's radius as clearance, shortcut by line of sight (:func:`shortest_length`); none where
  the goal moves during the run (no one shortest path);
- ``personal_zone_time``: s with a person within PERSONAL_ZONE (1.2 m, Hall's personal
  distance) surface to surface (the monitor's ``personal_space_time`` is the intimate zone,
  0.45 m);
- ``min_time_to_collision``: s, the least time to contact over the episode were the robot and
  each person to keep their velocities (:func:`time_to_collision`; 0 at contact);
- ``stalled_time``: s the robot made less than STALL_PROGRESS toward the goal over the
  STALL_WINDOW before (outside the goal tolerance);
- ``mean_abs_jerk``: m/s^3, the mean |d^2 v / dt^2| of the forward speed (differences over
  JERK_STEP);
- ``at_fault``: for a collision, ``robot`` where the robot's speed toward the person at contact
  exceeds FAULT_SPEED (it drove into them), else ``person`` (they walked into it).
"""

import math

import numpy as np

__all__ = [
    "EPISODE_METRICS",
    "EPISODE_OUTCOMES",
    "FAULT_SPEED",
    "MONITOR_METRICS",
    "PERSONAL_ZONE",
    "RESULT_OUTCOMES",
    "SOCIAL_METRICS",
    "at_fault",
    "shortest_length",
    "social_metrics",
    "stalled_time",
    "time_to_collision",
]

#: How an episode ends (the EpisodeMonitor decides, from ground truth).
EPISODE_OUTCOMES = ("success", "collision", "timeout")
#: Outcomes in results.csv: an episode's, or ``error`` where its simulation raised.
RESULT_OUTCOMES = (*EPISODE_OUTCOMES, "error")

PERSONAL_ZONE = 1.2  # m, surface to surface (Hall's personal distance)
STALL_WINDOW = 1.0  # s
STALL_PROGRESS = 0.05  # m over STALL_WINDOW
JERK_STEP = 0.1  # s, the finite-difference step of the jerk
FAULT_SPEED = 0.1  # m/s, the robot's speed toward a person above which a contact is its fault

#: The metrics :func:`social_metrics` adds (names in result.json and results.csv).
SOCIAL_METRICS = (
    "path_efficiency",
    "personal_zone_time",
    "min_time_to_collision",
    "stalled_time",
    "mean_abs_jerk",
    "at_fault",
)

#: The EpisodeMonitor's metrics, from ground truth during the run
#: (:func:`drake_nav.systems.monitor.metrics_from_state`).
MONITOR_METRICS = (
    "time_to_goal",
    "path_length",
    "min_pedestrian_distance",
    "min_static_clearance",
    "personal_space_time",
    "danger_rate",
    "impact_speed",
    "mean_abs_dw_dt",
)

#: Every numeric episode metric, in the order of result.json, results.csv and the summary:
#: the monitor's, then the social ones (``at_fault`` is text, a column of its own).
EPISODE_METRICS = (*MONITOR_METRICS, *(m for m in SOCIAL_METRICS if m != "at_fault"))


def _velocities(t: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Central-difference velocities of positions xy (K, ..., 2) sampled at t (K,)."""
    if len(t) < 2:
        return np.zeros_like(xy)
    return np.gradient(xy, t, axis=0)


def time_to_collision(dp: np.ndarray, dv: np.ndarray, r: float | np.ndarray) -> np.ndarray:
    """Smallest tau >= 0 with |dp + dv tau| = r (the offset dp (..., 2) of a person from the
    robot, dv their relative velocity, r the radii's sum): 0 where already in contact, inf
    where they never meet."""
    dp, dv = np.asarray(dp, float), np.asarray(dv, float)
    a = np.sum(dv * dv, -1)
    b = 2.0 * np.sum(dp * dv, -1)
    c = np.sum(dp * dp, -1) - np.asarray(r, float) ** 2
    disc = b * b - 4.0 * a * c
    with np.errstate(divide="ignore", invalid="ignore"):
        tau = (-b - np.sqrt(np.maximum(disc, 0.0))) / (2.0 * a)
    meets = (disc >= 0.0) & (a > 1e-12) & (tau >= 0.0)
    out = np.where(meets, tau, np.inf)
    return np.where(c <= 0.0, 0.0, out)


def stalled_time(t: np.ndarray, to_goal: np.ndarray, tolerance: float) -> float:
    """s during which the distance to the goal (``to_goal``, m, at t) fell by less than
    STALL_PROGRESS over the STALL_WINDOW before, the robot outside the goal tolerance."""
    if len(t) < 2:
        return 0.0
    back = np.searchsorted(t, t - STALL_WINDOW)
    full = t - t[0] >= STALL_WINDOW - 1e-9
    progress = to_goal[back] - to_goal
    stalled = full & (progress < STALL_PROGRESS) & (to_goal > tolerance)
    dt = np.diff(t, append=t[-1])
    return float(np.sum(dt[stalled]))


def at_fault(robot_xy: np.ndarray, robot_v: np.ndarray, ped_xy: np.ndarray) -> str:
    """``robot`` where the robot's velocity toward the person (m/s, along the line between
    their centres) exceeds FAULT_SPEED at contact, else ``person``."""
    n = np.asarray(ped_xy, float) - np.asarray(robot_xy, float)
    n = n / max(float(np.hypot(*n)), 1e-12)
    return "robot" if float(np.asarray(robot_v, float) @ n) > FAULT_SPEED else "person"


def shortest_length(scenario, resolution: float = 0.05) -> float | None:
    """m: the shortest path start -> goal keeping the robot's radius from the scenario's known
    static geometry (a 16-neighbour grid route, shortcut by line of sight); None if cut off."""
    from drake_nav.algorithms.clearance import sample_distance
    from drake_nav.algorithms.geodesic import grid_routes
    from drake_nav.algorithms.smoothing import shortcut_path
    from drake_nav.scenario import static_distance

    r = scenario.params.platform.robot_radius
    cmap = sample_distance(
        lambda pts: static_distance(scenario, pts), scenario.world.bounds, resolution
    )
    start = np.asarray(scenario.robot.start[:2], float)
    goal = np.asarray(scenario.robot.goal, float)
    (route,) = grid_routes(cmap, start, goal, [(r, 0.0)])
    if route is None:
        return None
    short = shortcut_path(route, None, cmap, r, math.pi)
    path = route if short is None else short
    return float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))


def social_metrics(
    traj: np.ndarray,
    scenario,
    outcome: str,
    path_length: float,
    shortest: float | None = None,
) -> dict:
    """The SOCIAL_METRICS of an episode from its trajectory (columns t, x, y, yaw, v, w, then
    ped<i>_x, ped<i>_y; the scenario's people in order, generated ones included) and outcome.
    ``shortest``: the scenario's :func:`shortest_length` if known (computed otherwise, for a
    success)."""
    t = traj[:, 0]
    robot = traj[:, 1:3]
    v = traj[:, 4]
    heading = np.column_stack([np.cos(traj[:, 3]), np.sin(traj[:, 3])])
    robot_v = v[:, None] * heading
    r_robot = scenario.params.platform.robot_radius
    tol = scenario.robot.goal_tolerance
    goals = np.array([scenario.goal_at(float(tk)) for tk in t]) if len(t) else np.zeros((0, 2))
    to_goal = np.linalg.norm(robot - goals, axis=1)
    out: dict = {}
    if outcome == "success" and path_length > 1e-6 and not scenario.faults.goal_changes:
        shortest = shortest_length(scenario) if shortest is None else shortest
        out["path_efficiency"] = None if shortest is None else min(shortest / path_length, 1.0)
    else:
        out["path_efficiency"] = None
    out["stalled_time"] = stalled_time(t, to_goal, tol)
    step = 1
    if len(t) > 1:
        step = max(round(JERK_STEP / max(float(np.median(np.diff(t))), 1e-9)), 1)
    if len(v) > 2 * step:
        h = float(t[step] - t[0])
        jerk = (v[2 * step :] - 2.0 * v[step:-step] + v[: -2 * step]) / (h * h)
        out["mean_abs_jerk"] = float(np.mean(np.abs(jerk)))
    else:
        out["mean_abs_jerk"] = 0.0
    n_ped = (traj.shape[1] - 6) // 2
    if n_ped == 0:
        out.update(personal_zone_time=0.0, min_time_to_collision=None, at_fault=None)
        return out
    peds = traj[:, 6 : 6 + 2 * n_ped].reshape(len(t), n_ped, 2)
    ped_v = _velocities(t, peds)
    radii = np.array([p.radius for p in scenario.pedestrians[:n_ped]], float)
    dp = peds - robot[:, None, :]
    gaps = np.linalg.norm(dp, axis=2) - radii[None, :] - r_robot  # (K, P), surface to surface
    least = gaps.min(axis=1)
    dt = np.diff(t, append=t[-1])
    out["personal_zone_time"] = float(np.sum(dt[least < PERSONAL_ZONE]))
    ttc = time_to_collision(dp, ped_v - robot_v[:, None, :], radii[None, :] + r_robot)
    best = float(np.min(ttc))
    out["min_time_to_collision"] = best if np.isfinite(best) else None
    out["at_fault"] = None
    if outcome == "collision":
        k = int(np.argmin(least))
        j = int(np.argmin(gaps[k]))
        if gaps[k, j] <= 0.01:  # a person (1 cm: the log's sampling), not a static obstacle
            out["at_fault"] = at_fault(robot[k], robot_v[k], peds[k, j])
    return out
