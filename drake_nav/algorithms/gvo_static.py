"""Algorithm 3's static obstacles: D_s, the distance from the robot's centre to the static points
along each arc (a local distance grid), and, beyond the paper (``gvo.escape_speed``,
``gvo.turn_away``), the escape from inside the static margin and the one-sided test.
"""

import math

import numpy as np
from scipy import ndimage

from drake_nav.algorithms.grid import cell_index
from drake_nav.algorithms.gvo_actions import action_box
from drake_nav.algorithms.gvo_people import CREEP_SPEED

__all__ = [
    "ESCAPE_FAN",
    "TURN_AWAY_RANGE",
    "TURN_IN_PLACE_MIN",
    "StaticDistanceField",
    "static_distances",
]


#: Slow arcs (yaw rates across the window) added for the escape from the static margin.
ESCAPE_FAN = 41

#: rad/s: the slowest turn in place that counts as an escape from inside the static margin
#: (standing still does not).
TURN_IN_PLACE_MIN = 0.2


class StaticDistanceField:
    """Distance (m) to the nearest static point, on a local grid built once per decision.

    The points within ``extent`` of ``centre`` are rasterised into a grid of ``resolution``
    and a Euclidean distance transform gives every cell's distance; a position reads its cell
    (minus the half diagonal of a cell, so never more than the true distance). Positions off
    the grid, or with no points, read inf (farther than any of its points can reach).
    """

    def __init__(self, points, centre, extent: float, resolution: float = 0.05) -> None:
        pts = np.asarray(points, float).reshape(-1, 2)
        centre = np.asarray(centre, float)
        pts = pts[np.sum((pts - centre) ** 2, axis=1) <= extent**2]
        self.resolution = resolution
        self.dist = None
        if len(pts) == 0:
            return
        half = extent + 0.5
        self.origin = centre - half
        size = int(np.ceil(2 * half / resolution))
        occ = np.zeros((size, size), bool)
        ij = cell_index(pts, self.origin, resolution)
        ok = np.all((ij >= 0) & (ij < size), axis=1)
        occ[ij[ok, 1], ij[ok, 0]] = True
        self.dist = ndimage.distance_transform_edt(~occ) * resolution

    def __call__(self, positions: np.ndarray) -> np.ndarray:
        """(...,) distances of positions (..., 2)."""
        pos = np.asarray(positions, float)
        out = np.full(pos.shape[:-1], np.inf)
        if self.dist is None:
            return out
        size = self.dist.shape[0]
        q = cell_index(pos, self.origin, self.resolution)
        qx, qy = q[..., 0], q[..., 1]
        inside = (qx >= 0) & (qx < size) & (qy >= 0) & (qy < size)
        qi = q[inside]
        out[inside] = np.maximum(self.dist[qi[:, 1], qi[:, 0]] - 0.71 * self.resolution, 0.0)
        return out


def static_distances(
    positions: np.ndarray,
    points: np.ndarray,
    centre: np.ndarray,
    extent: float,
    resolution: float = 0.05,
) -> np.ndarray:
    """Distance (m) from each position (..., 2) to the nearest static point (one-shot
    :class:`StaticDistanceField`)."""
    return StaticDistanceField(points, centre, extent, resolution)(positions)


#: m beyond the static margin within which a static point ahead makes the turn away.
TURN_AWAY_RANGE = 0.15


def _one_sided(rel: np.ndarray, within: float) -> np.ndarray | None:
    """The mean direction (2,) of the points rel (N, 2) within ``within`` (m) of the origin if
    they lie in an open half plane through it (all less than 90 degrees from that mean: an
    obstacle on one side, not a box around the robot), else None."""
    near = rel[np.sum(rel * rel, axis=1) <= within * within]
    if len(near) == 0:
        return None
    unit = near / np.maximum(np.linalg.norm(near, axis=1, keepdims=True), 1e-12)
    mean = unit.mean(axis=0)
    if np.linalg.norm(mean) < 1e-6 or not np.all(unit @ mean > 0.0):
        return None
    return mean


def _turn_away(pose, u_star, actions, accepted, cost, k, pts, d_here, limit):
    """(action index, reason) or None: where the reference asks to move on but the accepted
    action nearest it (k, by ``cost``) stands (every forward arc near the reference enters
    the static margin), the robot is outside the margin by at most TURN_AWAY_RANGE, and the
    static points ahead (within TURN_AWAY_RANGE of the nearest) all lie on one side: the accepted
    action nearest the reference among those turning *away* from them. The nearest one
    otherwise turned the robot toward the points, slowly, where the path bends around them (a
    wall's end), and it stood there: the turn away opens forward arcs along the obstacle."""
    if u_star[0] <= CREEP_SPEED or actions[k, 0] > CREEP_SPEED or len(pts) == 0:
        return None
    if not limit <= d_here <= limit + TURN_AWAY_RANGE:
        return None  # inside the margin the escape (above) decides
    here = np.asarray(pose[:2], float)
    rel = pts - here
    dist = np.hypot(rel[:, 0], rel[:, 1])
    close = dist <= d_here + TURN_AWAY_RANGE
    side = np.arctan2(rel[close, 1], rel[close, 0]) - float(pose[2])
    side = np.arctan2(np.sin(side), np.cos(side))  # wrapped, + on the left
    side = side[np.abs(side) < math.pi / 2]  # the points ahead
    if len(side) == 0 or (np.any(side > 0) and np.any(side < 0)):
        return None  # nothing ahead, or points ahead on both sides (boxed in, a corridor)
    away = -1.0 if side[0] > 0 else 1.0  # turn right from points on the left
    nearest = float(np.min(dist))
    # A turn that stands must turn: otherwise the nearest u* among the turns away is a turn
    # in place at the yaw rate nearest u*'s, a few hundredths of a rad/s, and the robot stands
    # at the wall's end (docs/gvo.md, turn_away).
    away_ok = accepted & (away * actions[:, 1] > 0.0)
    turning = (actions[:, 0] > CREEP_SPEED) | (away * actions[:, 1] >= TURN_IN_PLACE_MIN)
    turns = np.flatnonzero(away_ok & turning if np.any(away_ok & turning) else away_ok)
    if len(turns) == 0:
        return None
    k = int(turns[np.argmin(cost[turns])])
    return k, (
        f"turn away: the action nearest the reference stands; static points {nearest:.2f} m"
        f" away ahead on the {'left' if away < 0 else 'right'}"
    )


def _escape_fan(actions, platform, window, params) -> np.ndarray:
    """The actions with the escape's fan added: slow arcs at escape_speed across the window's
    yaw rates, and turns in place where the window allows standing."""
    (v_lo, v_hi), (w_lo, w_hi) = action_box(platform, window)
    v_esc = min(params.escape_speed, v_hi)
    w_fan = np.linspace(w_lo, w_hi, ESCAPE_FAN)
    if v_esc > max(v_lo, 0.0):
        actions = np.vstack([actions, np.column_stack([np.full(ESCAPE_FAN, v_esc), w_fan])])
    if v_lo <= 0.0:
        actions = np.vstack([actions, np.column_stack([np.zeros(ESCAPE_FAN), w_fan])])
    return actions


def _escape(pose, actions, d_s, d_here, limit, pts, params) -> np.ndarray:
    """(A,) bool: the actions that escape from inside the static margin (beyond the paper).

    Already inside the margin (noisy or newly mapped points came to a robot beside a wall)
    every action, standing still too, violates at once, and stopping would freeze the robot
    for good. Actions no faster than escape_speed that never come closer than now and are out
    of the margin by the end of the window are not static violations: slow, because inside
    the margin the distance grid's half-cell slack is used up; out by the end, because one
    allowed to slide along the margin grazed blocks. Where none does and the points near lie
    on one side, turns in place (at least TURN_IN_PLACE_MIN) away from them: a turn in place
    moves no part of the round robot, and it may face the robot to the way out; toward the
    points it opens no forward arc (a robot swung to and fro beside a wall that way).
    """
    escape = (
        (actions[:, 0] <= params.escape_speed + 1e-9)
        & np.all(d_s >= d_here, axis=1)
        & (d_s[:, -1] >= limit)
    )
    here = np.asarray(pose[:2], float)
    side = None if escape.any() else _one_sided(pts - here, d_here + TURN_AWAY_RANGE)
    if side is not None:
        # Points on the left of the heading (cross product >= 0): turn right.
        yaw = float(pose[2])
        away = -1.0 if math.cos(yaw) * side[1] - math.sin(yaw) * side[0] >= 0.0 else 1.0
        escape |= (
            (np.abs(actions[:, 0]) <= 1e-9)
            & (away * actions[:, 1] >= TURN_IN_PLACE_MIN)
            & np.all(d_s >= d_here, axis=1)
        )
    return escape
