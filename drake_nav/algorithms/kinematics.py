"""Differential-drive (unicycle) kinematics: paper eq. 1 and its closed form, eq. 7-8.

Pure numpy. Poses are ``[x, y, theta]`` (m, m, rad) in the world frame; actions ``(v, w)`` are
forward speed (m/s) and yaw rate (rad/s).
"""

import numpy as np

__all__ = ["STRAIGHT_W", "arc_poses", "integrate_unicycle", "wrap_angle"]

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
