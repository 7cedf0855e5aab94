"""Algorithm 3's action set: the thresholds derived from the platform's limits, the deterministic
grid of ``(v, w)`` over the box the platform allows, and (beyond the paper,
``gvo.acceleration_window``) the box the acceleration limits reach from the current velocity.
"""

import dataclasses as dc

import numpy as np

__all__ = ["Thresholds", "acceleration_box", "action_box", "derived_thresholds", "sample_actions"]


@dc.dataclass(frozen=True)
class Thresholds:
    """Resolved thresholds (s, m)."""

    t_s_th: float
    t_d_th: float
    t_c_th: float
    dis_sta: float


def derived_thresholds(
    params, platform, cruise_speed: float | None = None, fastest: float | None = None
) -> Thresholds:
    """Thresholds left at None derived from the platform's limits (the paper: "all the
    thresholds in this model depend on the kinematic constraints of the robot").

    t_stop = v_max / a_max is the time to brake from full speed;
    t_s_th = 1.5 t_stop (static obstacles: a little more than braking needs);
    t_d_th = t_s_th + 1.5 s (people move: look further ahead);
    t_c_th = 0.5 t_stop (if every action collides sooner than half the braking time, stop);
    dis_sta = v_max t_s_th + robot radius + static margin (nothing farther can be reached);
    with ``params.path_static_range`` and a planned path followed at ``cruise_speed`` (m/s),
    cruise_speed t_s_th + robot radius + static margin (the paper: "provided with a reference
    path, the range of static obstacles considered can be suppressed"), and with
    ``params.static_range_reach`` and the ``fastest`` sampled action's speed (m/s) given, at
    least what that action reaches (no action is checked against fewer points than its arc
    reaches).
    """
    t_stop = platform.v_max / platform.a_max
    t_s = params.t_s_th if params.t_s_th is not None else 1.5 * t_stop
    t_d = params.t_d_th if params.t_d_th is not None else t_s + 1.5
    t_c = params.t_c_th if params.t_c_th is not None else 0.5 * t_stop
    reach_speed = platform.v_max
    if params.path_static_range and cruise_speed is not None:
        reach_speed = min(float(cruise_speed), platform.v_max)
        if params.static_range_reach and fastest is not None:
            reach_speed = min(max(reach_speed, float(fastest)), platform.v_max)
    dis = (
        params.dis_sta
        if params.dis_sta is not None
        else reach_speed * t_s + platform.robot_radius + params.static_margin
    )
    return Thresholds(float(t_s), float(t_d), float(min(t_c, 0.99 * t_d)), float(dis))


def action_box(platform, window=None) -> tuple[tuple[float, float], tuple[float, float]]:
    """((v_lo, v_hi), (w_lo, w_hi)): the acceleration window if given, else the platform's box."""
    return window or ((platform.v_min, platform.v_max), (-platform.w_max, platform.w_max))


def sample_actions(u_star, platform, n: int, window=None) -> np.ndarray:
    """(N, 2) actions: a grid of about n (v, w) plus u* (first) and (0, 0) (second).

    The grid has ``n_v = round(sqrt(n / 4))`` speeds and ``n / n_v`` yaw rates (w is the finer
    axis: turning is what avoids). ``window`` = ((v_lo, v_hi), (w_lo, w_hi)) restricts it
    (the acceleration window), else the platform's box.
    """
    (v_lo, v_hi), (w_lo, w_hi) = action_box(platform, window)
    n_v = max(round(np.sqrt(n / 4.0)), 2)
    n_w = max(int(np.ceil(n / n_v)), 2)
    V, W = np.meshgrid(np.linspace(v_lo, v_hi, n_v), np.linspace(w_lo, w_hi, n_w))
    grid = np.column_stack([V.ravel(), W.ravel()])
    u = np.clip(
        np.asarray(u_star, float),
        [platform.v_min, -platform.w_max],
        [platform.v_max, platform.w_max],
    )
    return np.vstack([u, [0.0, 0.0], grid])


def acceleration_box(platform, velocity, acceleration_window):
    """((v_lo, v_hi), (w_lo, w_hi)) the acceleration limits reach from ``velocity`` in
    ``acceleration_window`` s, or None (the whole box) without a window or velocity."""
    if acceleration_window is None or velocity is None or not np.all(np.isfinite(velocity)):
        return None
    dv, dw = platform.a_max * acceleration_window, platform.alpha_max * acceleration_window
    return (
        (max(platform.v_min, velocity[0] - dv), min(platform.v_max, velocity[0] + dv)),
        (max(-platform.w_max, velocity[1] - dw), min(platform.w_max, velocity[1] + dw)),
    )
