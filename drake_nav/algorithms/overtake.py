"""Passing a slower walker ahead: which track to pass, and where they will be meanwhile.

A walker ahead on the path who goes the robot's way more slowly than it cruises holds the
robot behind them (the GVO keeps its distance: ``gvo.trailing_reach``). Passing them is a plan
round the ground they will cover while the robot passes: a capsule from where they are along
their velocity, as long as the pass takes. Where the passage beside it is too narrow for the
plan's clearance, there is no such plan, and the robot trails. Pure numpy.
"""

import numpy as np

__all__ = ["PASS_SPEED_RATIO", "swept_cells", "walker_to_pass"]

#: A walker is passed only if slower along the path than this share of the cruise speed.
PASS_SPEED_RATIO = 0.8


def walker_to_pass(
    path_xy: np.ndarray,
    path_s: np.ndarray,
    pose_xy: np.ndarray,
    means: np.ndarray,
    radii: np.ndarray,
    *,
    lookahead: float,
    reach: float,
    cruise: float,
) -> int | None:
    """The index of the nearest walker (tracks' ``means`` (K, 4), ``radii`` (K,) m) to pass:
    within ``lookahead`` m of path ahead of the robot (arc length from its nearest point),
    their centre within ``reach`` + their radius of the path, going along it (their velocity's
    component along the path's tangent there positive) at less than PASS_SPEED_RATIO of
    ``cruise`` (m/s); None where there is none."""
    if len(means) == 0 or len(path_xy) < 2:
        return None
    i0 = int(np.argmin(np.linalg.norm(path_xy - pose_xy, axis=1)))
    ahead, s = path_xy[i0:], path_s[i0:] - path_s[i0]
    if len(ahead) < 2:
        return None
    tangent = np.gradient(ahead, axis=0)
    tangent /= np.maximum(np.linalg.norm(tangent, axis=1, keepdims=True), 1e-12)
    best, best_s = None, np.inf
    for k, (m, r) in enumerate(zip(means, radii, strict=True)):
        d = np.linalg.norm(ahead - m[:2], axis=1)
        j = int(np.argmin(d))
        if s[j] > lookahead or d[j] > reach + r or j == 0:
            continue  # beyond the lookahead, off the path, or not ahead of the robot
        along = float(m[2:] @ tangent[j])
        if along <= 0.0 or along >= PASS_SPEED_RATIO * cruise:
            continue
        if s[j] < best_s:
            best, best_s = k, s[j]
    return best


def swept_cells(
    shape: tuple[int, int],
    origin: np.ndarray,
    resolution: float,
    position: np.ndarray,
    velocity: np.ndarray,
    radius: float,
    duration: float,
) -> np.ndarray:
    """(H, W) bool: the cells whose centres lie within ``radius`` (m) of the segment from
    ``position`` to ``position + duration * velocity`` (m, m/s, s): the ground a walker covers
    over ``duration``."""
    h, w = shape
    a = np.asarray(position, float)
    b = a + duration * np.asarray(velocity, float)
    xs = origin[0] + (np.arange(w) + 0.5) * resolution
    ys = origin[1] + (np.arange(h) + 0.5) * resolution
    px, py = xs[None, :] - a[0], ys[:, None] - a[1]
    ab = b - a
    L2 = float(ab @ ab)
    t = np.clip((px * ab[0] + py * ab[1]) / L2, 0.0, 1.0) if L2 > 0 else np.zeros((h, w))
    return np.hypot(px - t * ab[0], py - t * ab[1]) <= radius
