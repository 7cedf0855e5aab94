"""Where to go when a standing person takes the goal: the safe pose nearest the goal.

A person who stops on or beside the goal turns its cells into obstacles on the map. Success
asks only that the robot's centre come within the goal tolerance, so the planner may aim at
the nearest point inside that tolerance that keeps the plan's clearance; where there is none,
at the nearest point that keeps a wider berth, to wait there until the person leaves. Both are
cell centres of the planner's clearance map, in the free space joined to the start. Pure numpy.
"""

import numpy as np
from scipy import ndimage

from drake_nav.algorithms.clearance import ClearanceMap

__all__ = ["nearest_safe_point"]


def nearest_safe_point(
    cmap: ClearanceMap,
    start: np.ndarray,
    goal: np.ndarray,
    threshold: float,
    *,
    within: float = np.inf,
) -> np.ndarray | None:
    """(2,) the cell centre nearest ``goal`` (m) whose clearance exceeds ``threshold`` (m),
    within ``within`` m of the goal, that free space joins to ``start``; None where none does.

    Free space is the cells whose clearance exceeds ``threshold``, or, near a start that sits
    closer to an obstacle, its own clearance less 1 mm (a robot parked by a wall still leaves
    it, as the planner's end thresholds allow). Ties go to the first cell in row order.
    """
    start = np.asarray(start, float)[:2]
    goal = np.asarray(goal, float)[:2]
    clear = cmap.distance - cmap.slack
    h, w = clear.shape
    c_start = float(cmap.clearance(start)[0])
    labels, _ = ndimage.label(clear > min(threshold, c_start - 1e-3))
    j, i = np.floor((start - cmap.origin) / cmap.resolution).astype(int)
    if not (0 <= i < h and 0 <= j < w) or labels[i, j] == 0:
        return None
    res = cmap.resolution
    cx = cmap.origin[0] + (np.arange(w) + 0.5) * res
    cy = cmap.origin[1] + (np.arange(h) + 0.5) * res
    d2 = (cx[None, :] - goal[0]) ** 2 + (cy[:, None] - goal[1]) ** 2
    ok = (clear > threshold) & (labels == labels[i, j]) & (d2 <= within * within)
    if not ok.any():
        return None
    k = int(np.argmin(np.where(ok, d2, np.inf)))
    return np.array([cx[k % w], cy[k // w]])
