"""Klancar et al.'s closed-loop path follower (paper Sec. III-C, eq. 2-6). Pure numpy.

One control step (:func:`follow_step`):

1. :func:`closest_point` — the error is to the *closest point of the path* (the paper: "the
   error is defined as the closest distance from the current robot position to the spline");
2. :func:`tracking_errors` — eq. 2: ``(e1, e2, e3)`` in the robot frame;
3. :func:`reference_speed` — the reference speed: the cruise speed limited by v_max, by the
   curvature ahead (so that |w| <= w_max), by a stop at the goal (``v^2 <= a_max d``: half the
   deceleration limit), and by the acceleration limit from the previous command;
4. the reference actions ``(u_r1, u_r2) = (v_r, v_r kappa)`` taken ``lookahead`` metres ahead of
   the closest point ("looking several steps forward");
5. :func:`klancar_gains` — eq. 5-6: ``k1 = k3 = 2 xi sqrt(u_r2^2 + g u_r1^2)``, ``k2 = g |u_r1|``;
6. :func:`klancar_control` — eq. 3-4: ``u_e = -K e``, ``v = u_r1 cos(e3) - u_e1``,
   ``w = u_r2 - u_e2``; then saturated to the platform and rate-limited to one control period
   of the acceleration limits (so a replaced path cannot jerk the command).
"""

import dataclasses as dc

import numpy as np

from drake_nav.algorithms.kinematics import wrap_angle

__all__ = [
    "FollowerOutput",
    "closest_point",
    "follow_step",
    "klancar_control",
    "klancar_gains",
    "reference_speed",
    "tracking_errors",
]

#: Fraction of a_max used to slow down for the goal (gentler than the limit).
STOP_DECELERATION = 0.5

#: Follower statuses (also the order of their integer codes).
STATUSES = ("following", "goal_reached", "no_path", "invalid_pose")


def closest_point(x: np.ndarray, y: np.ndarray, s: np.ndarray, p: np.ndarray):
    """The path's closest point to p: (arc length s_c, point (2,), segment index, distance)."""
    a = np.column_stack([x[:-1], y[:-1]])
    d = np.column_stack([np.diff(x), np.diff(y)])
    dd = np.maximum(np.einsum("ij,ij->i", d, d), 1e-12)
    t = np.clip(np.einsum("ij,ij->i", p - a, d) / dd, 0.0, 1.0)
    q = a + t[:, None] * d
    dist = np.linalg.norm(q - p, axis=1)
    i = int(np.argmin(dist))
    return float(s[i] + t[i] * (s[i + 1] - s[i])), q[i], i, float(dist[i])


def tracking_errors(pose: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Eq. 2: errors of the reference pose [x_r, y_r, theta_r] in the robot's frame."""
    x, y, th = pose
    c, s = np.cos(th), np.sin(th)
    dx, dy = x - ref[0], y - ref[1]
    return np.array([-c * dx - s * dy, s * dx - c * dy, -float(wrap_angle(th - ref[2]))])


def klancar_gains(u_r1: float, u_r2: float, xi: float, g: float) -> tuple[float, float, float]:
    """Eq. 5-6: k1 = k3 = 2 xi sqrt(u_r2^2 + g u_r1^2), k2 = g |u_r1|."""
    k13 = 2.0 * xi * np.sqrt(u_r2**2 + g * u_r1**2)
    return k13, g * abs(u_r1), k13


def klancar_control(e: np.ndarray, u_r1: float, u_r2: float, xi: float, g: float):
    """Eq. 3-4: the feedback u_e = -K e and the actions (v, w)."""
    k1, k2, k3 = klancar_gains(u_r1, u_r2, xi, g)
    u_e1 = -k1 * e[0]
    u_e2 = -np.sign(u_r1) * k2 * e[1] - k3 * e[2]
    return u_r1 * np.cos(e[2]) - u_e1, u_r2 - u_e2


def reference_speed(
    s_c: float,
    s: np.ndarray,
    curvature: np.ndarray,
    v_prev: float,
    params,
    platform,
    dt: float,
) -> float:
    """The reference speed at arc length s_c (see the module docstring, step 3)."""
    length = float(s[-1])
    remaining = max(length - s_c, 0.0)
    v = min(params.v_cruise, platform.v_max)
    # Curvature over the distance needed to slow down from v, and at least 0.5 m.
    window = max(v**2 / (2 * platform.a_max), 0.5)
    ahead = (s >= s_c - 1e-9) & (s <= s_c + window)
    kappa = float(np.max(np.abs(curvature[ahead]))) if np.any(ahead) else 0.0
    if kappa > 1e-9:
        v = min(v, platform.w_max / kappa)
    v = min(v, np.sqrt(2.0 * STOP_DECELERATION * platform.a_max * remaining))
    return float(np.clip(v, v_prev - platform.a_max * dt, v_prev + platform.a_max * dt))


@dc.dataclass(frozen=True)
class FollowerOutput:
    """One control step's result."""

    v: float  # m/s
    w: float  # rad/s
    errors: np.ndarray  # (3,) e1 (m), e2 (m), e3 (rad), eq. 2
    progress: float  # m, arc length of the closest point
    cross_track: float  # m, distance to the path
    status: str  # one of STATUSES


def follow_step(
    path,
    pose: np.ndarray,
    v_prev: float,
    w_prev: float,
    params,
    platform,
    goal_tolerance: float,
    dt: float,
) -> FollowerOutput:
    """One control step of the follower.

    Args:
        path: a Path message (or anything with x, y, theta, curvature, s and status).
        pose: the robot's [x, y, yaw] (odometry).
        v_prev, w_prev: the previous command (for the acceleration limits).
        params: FollowerParams (xi, g, v_cruise m/s, lookahead m).
        platform: PlatformParams (v_max, w_max, a_max, alpha_max).
        goal_tolerance: m; within it of the goal the path serves (its end, or the
            ``goal`` it carries) the robot stops (status goal_reached); at the end of a path
            whose goal lies farther (a place to wait) it stands.
        dt: s, the control period.

    A missing, failed or one-point path, or a non-finite pose, gives a zero command (the
    DiffDriveController ramps it down within the acceleration limits) and the status says why.
    """

    def stop(status: str, progress: float = 0.0) -> FollowerOutput:
        return FollowerOutput(0.0, 0.0, np.zeros(3), progress, 0.0, status)

    if not np.all(np.isfinite(pose)):
        return stop("invalid_pose")
    if getattr(path, "status", "ok") != "ok" or len(path.x) < 2:
        return stop("no_path")
    x, y, th, kap, s = path.x, path.y, path.theta, path.curvature, path.s
    # The goal the path serves: its end, or (a path to a pose near a goal a person stands
    # on, or to a place to wait) the goal it carries.
    goal = getattr(path, "goal", None)
    end = np.array([x[-1], y[-1]]) if goal is None else np.asarray(goal, float)
    if np.linalg.norm(pose[:2] - end) <= goal_tolerance:
        return stop("goal_reached", float(s[-1]))
    s_c, q, _, dist = closest_point(x, y, s, np.asarray(pose[:2], float))
    th_c = float(np.interp(s_c, s, np.unwrap(th)))
    e = tracking_errors(np.asarray(pose, float), np.array([q[0], q[1], th_c]))
    v_r = reference_speed(s_c, s, kap, v_prev, params, platform, dt)
    s_look = min(s_c + params.lookahead, float(s[-1]))
    kappa_look = float(np.interp(s_look, s, kap))
    w_r = v_r * kappa_look
    v, w = klancar_control(e, v_r, w_r, params.xi, params.g)
    v = float(np.clip(v, platform.v_min, platform.v_max))
    w = float(np.clip(w, -platform.w_max, platform.w_max))
    v = float(np.clip(v, v_prev - platform.a_max * dt, v_prev + platform.a_max * dt))
    w = float(np.clip(w, w_prev - platform.alpha_max * dt, w_prev + platform.alpha_max * dt))
    return FollowerOutput(v, w, e, s_c, dist, "following")
