"""The dynamic window approach (Fox, Burgard, Thrun 1997), the classic local-planner baseline.

Pure numpy. One decision (:func:`dwa_decide`):

1. :func:`dynamic_window` — the velocities reachable within one control period from the
   current ``(v, w)`` under the acceleration limits, intersected with the platform's box;
2. a grid of ``n_v x n_w`` actions in it; each is simulated for ``predict_time`` at steps
   ``dt`` along its arc (:func:`drake_nav.algorithms.kinematics.arc_poses`);
3. :func:`arc_clearance` — the smallest surface clearance along each arc to the static points
   and the tracks' predicted means (people move at their estimated velocity);
4. admissible actions: no collision along the arc and ``v <= sqrt(2 a_max clearance)`` (the
   robot can still brake before the obstacle);
5. :func:`dwa_scores` — ``heading_weight * heading + clearance_weight * clearance +
   velocity_weight * velocity``, each term normalised over the admissible set as in the
   original paper (heading: 1 - |bearing of the goal from the arc's end pose| / pi; clearance
   capped at ``clearance_cap``; velocity: v / v_max); the best wins, and with none admissible the
   robot stops.
"""

import dataclasses as dc

import numpy as np

from drake_nav.algorithms.gvo_static import static_distances
from drake_nav.algorithms.kinematics import arc_poses, wrap_angle

__all__ = ["DWADecision", "arc_clearance", "dwa_decide", "dwa_scores", "dynamic_window"]


def dynamic_window(velocity: np.ndarray, platform, period: float) -> tuple:
    """((v_lo, v_hi), (w_lo, w_hi)): reachable in ``period`` s, within the platform's box."""
    v, w = float(velocity[0]), float(velocity[1])
    dv, dw = platform.a_max * period, platform.alpha_max * period
    v_lo, v_hi = max(platform.v_min, v - dv), min(platform.v_max, v + dv)
    w_lo, w_hi = max(-platform.w_max, w - dw), min(platform.w_max, w + dw)
    if v_lo > v_hi:  # the current speed is outside the box (e.g. noise): clamp into it
        v_lo = v_hi = float(np.clip(v, platform.v_min, platform.v_max))
    if w_lo > w_hi:
        w_lo = w_hi = float(np.clip(w, -platform.w_max, platform.w_max))
    return (v_lo, v_hi), (w_lo, w_hi)


def arc_clearance(
    xy: np.ndarray,
    times: np.ndarray,
    points: np.ndarray,
    means: np.ndarray,
    radii: np.ndarray,
    robot_radius: float,
) -> np.ndarray:
    """(A,) the smallest surface clearance (m) along each arc (A, K, 2) at times (K,)."""
    best = np.full(xy.shape[0], np.inf)
    if len(points):
        # The same local distance grid as the GVO's (scipy's Euclidean distance transform).
        centre = xy[:, 0].mean(axis=0)
        extent = float(np.max(np.linalg.norm(xy - centre, axis=2))) + 1.0
        d = static_distances(xy, points, centre, extent)
        best = np.minimum(best, d.min(axis=1) - robot_radius)
    for m, r in zip(means, radii, strict=True):
        p = m[:2] + times[:, None] * m[2:]  # (K, 2) the person's predicted mean
        d = np.linalg.norm(xy - p[None], axis=2) - robot_radius - r
        best = np.minimum(best, d.min(axis=1))
    return best


def dwa_scores(
    actions: np.ndarray, end_poses: np.ndarray, clearance: np.ndarray, goal, params, platform
) -> np.ndarray:
    """The DWA objective per action, each term normalised over the given (admissible) set."""
    bearing = np.arctan2(goal[1] - end_poses[:, 1], goal[0] - end_poses[:, 0])
    heading = 1.0 - np.abs(wrap_angle(bearing - end_poses[:, 2])) / np.pi
    dist = np.minimum(clearance, params.clearance_cap)
    velocity = actions[:, 0] / platform.v_max

    def normalise(x):
        total = np.sum(x)
        return x / total if total > 1e-12 else np.zeros_like(x)

    return (
        params.heading_weight * normalise(heading)
        + params.clearance_weight * normalise(dist)
        + params.velocity_weight * normalise(velocity)
    )


@dc.dataclass(frozen=True)
class DWADecision:
    """One decision: the command, the candidates and which were admissible."""

    command: np.ndarray
    mode: str  # dwa, stop, goal_reached, invalid
    actions: np.ndarray
    admissible: np.ndarray
    scores: np.ndarray


def dwa_decide(
    pose: np.ndarray,
    velocity: np.ndarray,
    goal: np.ndarray,
    static_points: np.ndarray,
    track_means: np.ndarray,
    track_radii: np.ndarray,
    params,
    platform,
    period: float,
    goal_tolerance: float,
    margin: float = 0.05,
) -> DWADecision:
    """One DWA decision (see the module docstring). Non-finite inputs stop the robot."""
    empty = np.zeros((0, 2))
    for value in (pose, velocity, goal, track_means):
        if not np.all(np.isfinite(value)):
            return DWADecision(np.zeros(2), "invalid", empty, np.zeros(0, bool), np.zeros(0))
    pts = np.asarray(static_points, float).reshape(-1, 2)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if np.hypot(goal[0] - pose[0], goal[1] - pose[1]) <= goal_tolerance:
        return DWADecision(np.zeros(2), "goal_reached", empty, np.zeros(0, bool), np.zeros(0))
    (v_lo, v_hi), (w_lo, w_hi) = dynamic_window(velocity, platform, period)
    V, W = np.meshgrid(np.linspace(v_lo, v_hi, params.n_v), np.linspace(w_lo, w_hi, params.n_w))
    actions = np.column_stack([V.ravel(), W.ravel()])
    times = np.arange(1, int(np.ceil(params.predict_time / params.dt)) + 1) * params.dt
    poses = arc_poses(np.asarray(pose, float), actions[:, :1], actions[:, 1:], times[None, :])
    reach = platform.v_max * params.predict_time + 1.0
    near = pts[np.sum((pts - pose[:2]) ** 2, axis=1) <= reach**2]
    clearance = arc_clearance(
        poses[..., :2],
        times,
        near,
        np.asarray(track_means).reshape(-1, 4),
        np.asarray(track_radii, float),
        platform.robot_radius,
    )
    admissible = (clearance > margin) & (
        actions[:, 0] <= np.sqrt(2.0 * platform.a_max * np.maximum(clearance - margin, 0.0))
    )
    scores = np.full(len(actions), -np.inf)
    if not admissible.any():
        return DWADecision(np.zeros(2), "stop", actions, admissible, scores)
    scores[admissible] = dwa_scores(
        actions[admissible], poses[admissible, -1], clearance[admissible], goal, params, platform
    )
    k = int(np.argmax(scores))
    return DWADecision(actions[k].copy(), "dwa", actions, admissible, scores)
