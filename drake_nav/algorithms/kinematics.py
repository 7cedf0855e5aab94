"""Differential-drive (unicycle) kinematics: paper eq. 1 and its closed form, eq. 7-8.

Pure numpy. Poses are ``[x, y, theta]`` (m, m, rad) in the world frame; actions ``(v, w)`` are
forward speed (m/s) and yaw rate (rad/s).
"""

import numpy as np

__all__ = ["STRAIGHT_W", "arc_poses", "integrate_unicycle", "stopping_arcs", "wrap_angle"]

#: |w| below this (rad/s) uses the exact straight-line limit of eq. 7-8.
STRAIGHT_W = 1e-9


def wrap_angle(a: np.ndarray | float) -> np.ndarray | float:
    """Angles wrapped to [-pi, pi)."""
    return (np.asarray(a) + np.pi) % (2.0 * np.pi) - np.pi


def arc_poses(pose: np.ndarray, v: np.ndarray, w: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Poses after holding ``(v, w)`` for times ``t`` from ``pose`` (paper eq. 7-8).

    x(t) = x0 + v/w (sin(theta + w t) - sin(theta)),
    y(t) = y0 - v/w (cos(theta + w t) - cos(theta)),  theta(t) = theta + w t;
    for w -> 0 the exact limit x0 + v t cos(theta), y0 + v t sin(theta).

    Args:
        pose: (3,) start pose [x, y, theta].
        v, w: actions, any shape that broadcasts with ``t`` (e.g. (n, 1) against (m,)).
        t: s, times (>= 0).

    Returns:
        (..., 3) poses with the broadcast shape of v, w and t.
    """
    x0, y0, th = (float(c) for c in pose)
    v, w, t = np.broadcast_arrays(np.asarray(v, float), np.asarray(w, float), np.asarray(t, float))
    straight = np.abs(w) < STRAIGHT_W
    w_safe = np.where(straight, 1.0, w)
    th_t = th + w * t
    x = np.where(straight, x0 + v * t * np.cos(th), x0 + v / w_safe * (np.sin(th_t) - np.sin(th)))
    y = np.where(straight, y0 + v * t * np.sin(th), y0 - v / w_safe * (np.cos(th_t) - np.cos(th)))
    return np.stack([x, y, th_t], axis=-1)


def stopping_arcs(
    pose: np.ndarray, actions: np.ndarray, times: np.ndarray, t_go: float, platform
) -> np.ndarray:
    """(A, K, 2) positions at ``times`` (K,) s of each action (A, 2) ``[v, w]`` held from
    ``pose`` for ``t_go`` s, then braked to rest at the platform's ``a_max`` and ``alpha_max``
    (|v| and |w| falling linearly to 0, each in its own time), and at rest after.

    Integrated over the times' steps from 0: the trapezoid on v and w, the midpoint heading
    (exact for the heading where the braking starts on a step; the position within a few mm
    at dt = 0.1 s).
    """
    a = np.asarray(actions, float).reshape(-1, 2)
    t = np.concatenate([[0.0], np.asarray(times, float)])  # (K + 1,)
    braking = np.maximum(t[None, :] - float(t_go), 0.0)
    v0, w0 = a[:, :1], a[:, 1:]
    v = np.sign(v0) * np.maximum(np.abs(v0) - platform.a_max * braking, 0.0)
    w = np.sign(w0) * np.maximum(np.abs(w0) - platform.alpha_max * braking, 0.0)
    dt = np.diff(t)[None, :]
    th = float(pose[2]) + np.concatenate(
        [np.zeros((len(a), 1)), np.cumsum(0.5 * (w[:, 1:] + w[:, :-1]) * dt, axis=1)], axis=1
    )
    mid = 0.5 * (th[:, 1:] + th[:, :-1])
    ds = 0.5 * (v[:, 1:] + v[:, :-1]) * dt
    x = float(pose[0]) + np.cumsum(ds * np.cos(mid), axis=1)
    y = float(pose[1]) + np.cumsum(ds * np.sin(mid), axis=1)
    return np.stack([x, y], axis=-1)


def integrate_unicycle(pose0: np.ndarray, times: np.ndarray, commands: np.ndarray) -> np.ndarray:
    """Integrate eq. 1 exactly under a piecewise-constant command history.

    Args:
        pose0: (3,) pose at ``times[0]``.
        times: (K,) s, increasing; ``commands[k]`` holds on [times[k], times[k + 1]).
        commands: (K, 2) ``[v, w]``.

    Returns:
        (K, 3) poses at ``times`` (the last command is not applied past times[-1]).
    """
    times = np.asarray(times, float)
    commands = np.asarray(commands, float).reshape(-1, 2)
    poses = np.empty((len(times), 3))
    poses[0] = pose0
    for k in range(1, len(times)):
        v, w = commands[k - 1]
        poses[k] = arc_poses(poses[k - 1], v, w, times[k] - times[k - 1])
    return poses
