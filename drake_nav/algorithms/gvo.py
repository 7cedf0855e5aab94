"""Generalized velocity obstacles for the differential-drive robot (paper Algorithm 3, eq. 7-8).

Pure numpy/scipy, vectorised over actions x times x obstacles. One decision,
:func:`gvo_decide`, reads as Algorithm 3 followed by its named fallbacks:

Algorithm 3 (:func:`evaluate_actions`, then :func:`paper_choice`):

1. :func:`derived_thresholds` — the time windows and distances from the platform's limits;
2. :func:`sample_actions` — a deterministic grid of ``(v, w)`` over ``v in [v_min, v_max]``,
   ``|w| <= w_max``, plus the reference action u* and ``(0, 0)``;
3. robot poses along each action's arc at steps dt (eq. 7-8, exact straight line for w -> 0;
   :func:`drake_nav.algorithms.kinematics.arc_poses`);
4. :func:`static_distances` — D_s(t): distance from the robot's centre to the static points
   within dis_sta, for t < t_s_th, through a local distance grid (``scipy.ndimage``);
   violated where D_s < robot radius (+ ``static_margin``);
5. :func:`person_density` — f_d(t) = exp(-1/2 delta^T Sigma(t)^-1 delta) for each track, with
   mean ``mu_p + mu_v t`` and the paper's ``Sigma(t) = Sigma_p + t^2 Sigma_v`` (or the full
   constant-velocity propagation with the cross-covariance), delta the robot-person offset
   shortened by both radii (and ``person_margin``): f_d = 1 at contact; violated where
   f_d > p_th within t_d_th;
6. :func:`first_violation` — t_min(u): the earliest violation (the horizon if never);
7. :func:`paper_choice` — the accepted action nearest u* in the weighted 2-norm, else the
   rejected one with the largest t_min; the robot stops where that t_min < t_c_th.

Additions, each a :class:`~drake_nav.params.GVOParams` switch (all off in the paper
profile, :mod:`drake_nav.profiles`), acting in the evaluation: the acceleration window (the
box sampled), the escape from inside the static margin (``escape_speed``: a fan of slow arcs,
and turns in place away from one-sided obstacles), ``person_margin``, the time headways and
the trailing reach (:func:`trailing_reach`); and after the paper's choice, in the order of
:data:`FALLBACKS`: :func:`turn_away`, :func:`brake_aware_fallback`, :func:`contact_fallback`.
The system (:class:`drake_nav.systems.gvo.GVOSelector`) adds the static map's cells
(``static_map``), the stale-perception stop (``stale_stop``) and the shrunk static range
along a planned path (``path_static_range``).

``p_th`` maps to a Mahalanobis radius: ``f_d > p_th`` exactly when
``delta^T Sigma^-1 delta < -2 ln p_th`` (p_th = 0.1: 2.15 standard deviations).
"""

import dataclasses as dc
import math

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from drake_nav.algorithms.kinematics import arc_poses

__all__ = [
    "ATTACHED_GAP",
    "ESCAPE_FAN",
    "FALLBACKS",
    "Choice",
    "Evaluation",
    "GVODecision",
    "StaticDistanceField",
    "Thresholds",
    "acceleration_box",
    "action_box",
    "brake_aware_fallback",
    "contact_fallback",
    "derived_thresholds",
    "evaluate_actions",
    "first_violation",
    "free_standing",
    "gvo_decide",
    "paper_choice",
    "person_density",
    "person_mahalanobis2",
    "sample_actions",
    "static_distances",
    "trailing",
    "trailing_reach",
    "turn_away",
]


#: Slow arcs (yaw rates across the window) added for the escape from the static margin.
ESCAPE_FAN = 41

#: rad/s: the slowest turn in place that counts as an escape from inside the static margin
#: (standing still does not).
TURN_IN_PLACE_MIN = 0.2

#: m kept from people by the contact fallback (a near miss predicted to the centimetre is a
#: collision at speed once the prediction is a few centimetres off).
FALLBACK_MARGIN = 0.1

#: m beyond a standing track's radius that its own returns (and mapped cells) may lie.
OWN_BAND = 0.1

#: m beyond a standing track's radius within which a static point that is not its own makes it
#: part of the static world (a block's end or a pole beside a wall that the clusterer took
#: for a person), not a person standing free who may walk off.
ATTACHED_GAP = 0.2


@dc.dataclass(frozen=True)
class Thresholds:
    """Resolved thresholds (s, m)."""

    t_s_th: float
    t_d_th: float
    t_c_th: float
    dis_sta: float


def derived_thresholds(params, platform, cruise_speed: float | None = None) -> Thresholds:
    """Thresholds left at None derived from the platform's limits (the paper: "all the
    thresholds in this model depend on the kinematic constraints of the robot").

    t_stop = v_max / a_max is the time to brake from full speed;
    t_s_th = 1.5 t_stop (static obstacles: a little more than braking needs);
    t_d_th = t_s_th + 1.5 s (people move: look further ahead);
    t_c_th = 0.5 t_stop (if every action collides sooner than half the braking time, stop);
    dis_sta = v_max t_s_th + robot radius + static margin (nothing farther can be reached);
    with ``params.path_static_range`` and a planned path followed at ``cruise_speed`` (m/s),
    cruise_speed t_s_th + robot radius + static margin (the paper: "provided with a reference
    path, the range of static obstacles considered can be suppressed").
    """
    t_stop = platform.v_max / platform.a_max
    t_s = params.t_s_th if params.t_s_th is not None else 1.5 * t_stop
    t_d = params.t_d_th if params.t_d_th is not None else t_s + 1.5
    t_c = params.t_c_th if params.t_c_th is not None else 0.5 * t_stop
    reach_speed = platform.v_max
    if params.path_static_range and cruise_speed is not None:
        reach_speed = min(float(cruise_speed), platform.v_max)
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
        ij = np.floor((pts - self.origin) / resolution).astype(int)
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
        q = np.floor((pos - self.origin) / self.resolution).astype(int)
        inside = np.all((q >= 0) & (q < size), axis=-1)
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


def person_density(
    positions: np.ndarray,
    times: np.ndarray,
    means: np.ndarray,
    covs: np.ndarray,
    person_radii: np.ndarray,
    robot_radius: float,
    full_propagation: bool = False,
) -> np.ndarray:
    """f_d = exp(-1/2 m^2) (A, K, T); see :func:`person_mahalanobis2`."""
    m2 = person_mahalanobis2(
        positions, times, means, covs, person_radii, robot_radius, full_propagation
    )
    return np.exp(-0.5 * m2)


def person_mahalanobis2(
    positions: np.ndarray,
    times: np.ndarray,
    means: np.ndarray,
    covs: np.ndarray,
    person_radii: np.ndarray,
    robot_radius: float,
    full_propagation: bool = False,
    extra_reach: np.ndarray | None = None,
) -> np.ndarray:
    """delta^T Sigma(t)^-1 delta (A, K, T) of each track T at the robot's positions (A, K, 2).

    ``extra_reach`` (A,) or (A, T) m is added to the radii per action (and track): the time
    headways.

    Person at t ~ N(mu_p + mu_v t, Sigma(t)), Sigma(t) = Sigma_p + t^2 Sigma_v (the paper), or
    with the cross-covariance: Sigma_p + t (Sigma_pv + Sigma_vp) + t^2 Sigma_v. The offset is
    shortened by the robot's and the person's radii, so f_d = 1 at contact, and a larger
    covariance never gives a smaller f_d.
    """
    A, K = positions.shape[:2]
    if len(means) == 0:
        return np.full((A, K, 0), np.inf)
    t = np.asarray(times, float)
    mu = means[None, :, :2] + t[:, None, None] * means[None, :, 2:]  # (K, T, 2)
    Sp, Sv = covs[:, :2, :2], covs[:, 2:, 2:]
    S = Sp[None] + (t**2)[:, None, None, None] * Sv[None]  # (K, T, 2, 2)
    if full_propagation:
        Spv = covs[:, :2, 2:]
        S = S + t[:, None, None, None] * (Spv + np.swapaxes(Spv, -1, -2))[None]
    # The 2 x 2 inverse and quadratic form written out (much faster than einsum here), in
    # single precision over the (actions x times x tracks) block: millimetres either way.
    a, b, c = S[..., 0, 0] + 1e-9, S[..., 0, 1], S[..., 1, 1] + 1e-9  # (K, T)
    det = a * c - b * b
    ia, ib, ic = ((v / det).astype(np.float32) for v in (c, -b, a))
    pos = positions.astype(np.float32)
    mu32 = mu.astype(np.float32)
    dx = pos[:, :, None, 0] - mu32[None, :, :, 0]  # (A, K, T)
    dy = pos[:, :, None, 1] - mu32[None, :, :, 1]
    norm = np.sqrt(dx * dx + dy * dy)
    reach = robot_radius + person_radii[None, None, :]
    if extra_reach is not None:
        extra = np.asarray(extra_reach, float)
        reach = reach + (extra[:, None, None] if extra.ndim == 1 else extra[:, None, :])
    reach = reach.astype(np.float32)
    shrink = np.maximum(norm - reach, 0.0) / np.maximum(norm, np.float32(1e-12))
    dx, dy = dx * shrink, dy * shrink
    return ia[None] * dx * dx + 2.0 * ib[None] * dx * dy + ic[None] * dy * dy


def free_standing(means: np.ndarray, radii: np.ndarray, static_points: np.ndarray) -> np.ndarray:
    """(T,) bool: no static point lies between radius + OWN_BAND and radius + ATTACHED_GAP of
    each track's centre. A standing person's own returns lie on its body; a track on a
    block's end or against a wall has the rest of that structure just beyond it."""
    means = np.asarray(means, float).reshape(-1, 4)
    out = np.ones(len(means), bool)
    pts = np.asarray(static_points, float).reshape(-1, 2)
    if len(means) == 0 or len(pts) == 0:
        return out
    radii = np.broadcast_to(np.asarray(radii, float), (len(means),))
    tree = cKDTree(pts)
    for k, (centre, r) in enumerate(zip(means[:, :2], radii, strict=True)):
        near = tree.query_ball_point(centre, r + ATTACHED_GAP)
        if near:
            d = np.linalg.norm(pts[near] - centre, axis=1)
            out[k] = not np.any(d > r + OWN_BAND)
    return out


def _headway_reach(
    v: np.ndarray, means, radii, moving, static_points, params
) -> np.ndarray | None:
    """(A, T) m added to each track's reach per action: headway x |v| for every track, and
    standing_headway x |v| more for the tracks that stand free (not moving, and not part of
    the static world: :func:`free_standing`); None: no headway at all."""
    n_tracks = len(means)
    per_track = np.full(n_tracks, params.headway)
    if moving is not None and params.standing_headway > 0.0:
        moving = np.asarray(moving, bool).reshape(-1)
        if moving.shape != (n_tracks,):
            raise ValueError(f"track_moving: shape {moving.shape}, expected ({n_tracks},)")
        stands = ~moving
        if stands.any():
            stands[stands] = free_standing(means[stands], radii[stands], static_points)
        per_track = per_track + np.where(stands, params.standing_headway, 0.0)
    if not np.any(per_track > 0.0):
        return None
    return np.abs(np.asarray(v, float))[:, None] * per_track[None, :]


#: m/s: slower actions count as standing (for the turn away, below), slower tracks (without
#: the tracker's flags) as not walking (for :func:`trailing`).
CREEP_SPEED = 0.05

#: rad: a walker ahead whose velocity points within this of the line from the robot to them
#: walks away from the robot (the robot trails them; for :func:`trailing_reach`).
TRAILING_CONE = math.radians(60.0)


def trailing(pose, means: np.ndarray, moving=None) -> np.ndarray:
    """(T,) bool: the tracks the robot trails: ahead of it (in front of its axle line),
    walking (``moving``; None: faster than CREEP_SPEED), and walking away from it (the velocity
    within TRAILING_CONE of the line from the robot to them)."""
    means = np.asarray(means, float).reshape(-1, 4)
    rel = means[:, :2] - np.asarray(pose[:2], float)
    yaw = float(pose[2])
    ahead = rel @ np.array([math.cos(yaw), math.sin(yaw)]) > 0.0
    speed = np.hypot(means[:, 2], means[:, 3])
    if moving is None:
        walking = speed > CREEP_SPEED
    else:
        walking = np.asarray(moving, bool).reshape(-1)
        if walking.shape != speed.shape:
            raise ValueError(f"track_moving: shape {walking.shape}, expected {speed.shape}")
    away = np.sum(rel * means[:, 2:], axis=1) >= math.cos(TRAILING_CONE) * speed * np.hypot(
        rel[:, 0], rel[:, 1]
    )
    return ahead & walking & away & (speed > 0.0)


def trailing_reach(v: np.ndarray, pose, means, moving, params, platform) -> np.ndarray | None:
    """(A, T) m added to the reach of the walkers the robot trails (:func:`trailing`): the
    ground a walker who turns back at their speed s_p closes while the robot, at the action's
    speed v, reacts (``params.reaction_time``) and brakes to rest (v / a_max), at the closing
    speed s_p + v: (s_p + v) (reaction_time + v / a_max). None: off, or no one trailed."""
    if params.reaction_time <= 0.0 or len(means) == 0:
        return None
    trailed = trailing(pose, means, moving)
    if not trailed.any():
        return None
    v = np.abs(np.asarray(v, float))
    speed = np.where(trailed, np.hypot(means[:, 2], means[:, 3]), 0.0)
    closing = speed[None, :] + v[:, None]
    return np.where(
        trailed[None, :], closing * (params.reaction_time + v[:, None] / platform.a_max), 0.0
    )


def _sum_reach(*reaches):
    """The sum of the (A, T) reaches that are not None (None if all are)."""
    given = [r for r in reaches if r is not None]
    return sum(given[1:], given[0]) if given else None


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
    # A turn that stands must turn: the nearest reference among all the turns away was a
    # turn in place at 0.02-0.06 rad/s (the yaw rate nearest u*'s), and the robot stood at a
    # wall's end for 12 s (the paper's scene4, seed 3, 2026-12-17).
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


def first_violation(violated: np.ndarray, times: np.ndarray, horizon: float) -> np.ndarray:
    """(A,) t_min: the first time each row (A, K) is violated, the horizon if never."""
    any_v = violated.any(axis=1)
    first = np.argmax(violated, axis=1)
    return np.where(any_v, times[first], horizon)


@dc.dataclass(frozen=True)
class GVODecision:
    """One decision and its diagnostics."""

    command: np.ndarray  # (2,) [v, w]
    mode: str  # follow, avoid, stop, invalid
    reason: str
    actions: np.ndarray  # (A, 2) the sampled actions
    accepted: np.ndarray  # (A,) bool
    t_min: np.ndarray  # (A,) s
    chosen_t_min: float


@dc.dataclass(frozen=True)
class Evaluation:
    """Algorithm 3's verdict on every sampled action (its lines 1-22), and what the choice
    and its fallbacks read.

    Attributes:
        th: the resolved thresholds.
        actions: (A, 2) the sampled (v, w), u* first.
        times: (K,) s, the prediction steps; xy: (A, K, 2) m, the robot along each arc.
        people_window: (K,) bool, the steps within t_d_th.
        bad_s: (A, K) bool, the static violations (after the escape, if on).
        t_min: (A,) s, the first violation (the horizon if none); accepted: (A,) bool.
        escape: (A,) bool, the actions the escape admitted (all False when off or outside).
        near_people: u*'s arc comes within p_th / 10 of a person's density.
        d_ref: (K_s,) m, D_s along u*'s arc within t_s_th.
        d_here: m, the robot's distance to static points now; limit: m, radius + margin.
        to_ref: (A,) the weighted squared 2-norm to u*.
        points: (N, 2) the static points; means, covs, radii: the tracks.
    """

    th: Thresholds
    actions: np.ndarray
    times: np.ndarray
    xy: np.ndarray
    people_window: np.ndarray
    bad_s: np.ndarray
    t_min: np.ndarray
    accepted: np.ndarray
    escape: np.ndarray
    near_people: bool
    d_ref: np.ndarray
    d_here: float
    limit: float
    to_ref: np.ndarray
    points: np.ndarray
    means: np.ndarray
    covs: np.ndarray
    radii: np.ndarray


@dc.dataclass(frozen=True)
class Choice:
    """A chosen action: its index, the rule that chose it and why (for the diagnostics).

    ``rule``: ``follow`` (u* itself, nothing near), ``nearest`` (the accepted action nearest
    u*), ``longest`` (no action accepted: the paper's longest-lasting, or a fallback's
    replacement, still subject to the paper's stop) or ``fallback`` (a fallback's action that
    is not stopped).
    """

    k: int
    rule: str
    reason: str = ""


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


def evaluate_actions(
    pose: np.ndarray,
    u_star: np.ndarray,
    pts: np.ndarray,
    means: np.ndarray,
    covs: np.ndarray,
    radii: np.ndarray,
    params,
    platform,
    velocity: np.ndarray | None = None,
    acceleration_window: float | None = None,
    track_moving: np.ndarray | None = None,
    cruise_speed: float | None = None,
) -> Evaluation:
    """Algorithm 3, lines 1-22: sample the actions, predict each arc (eq. 7-8), reject those
    that come within the robot's radius (+ static_margin) of a static point within t_s_th or
    where a person's density exceeds p_th within t_d_th, and record each one's t_min.

    The additions that act here, each off in the paper profile: the acceleration window (the
    box sampled), the escape (``escape_speed``: a fan of slow arcs, and escape verdicts, when
    the robot is already inside the static margin), ``person_margin``, the time headways and
    the trailing reach (each widens the person reach).
    """
    th = derived_thresholds(params, platform, cruise_speed)
    horizon = max(th.t_s_th, th.t_d_th)
    times = np.arange(1, int(np.ceil(horizon / params.dt)) + 1) * params.dt
    window = acceleration_box(platform, velocity, acceleration_window)
    actions = sample_actions(u_star, platform, params.n_actions, window)
    here = np.asarray(pose[:2], float)
    limit = platform.robot_radius + params.static_margin
    field = StaticDistanceField(pts, here, th.dis_sta)
    d_here = float(field(here[None])[0])
    inside = d_here < limit and params.escape_speed is not None
    if inside:
        actions = _escape_fan(actions, platform, window, params)
    poses = arc_poses(np.asarray(pose, float), actions[:, :1], actions[:, 1:], times[None, :])
    xy = poses[..., :2]  # (A, K, 2)
    # Static obstacles within t_s_th: D_s(t) < robot radius (+ static_margin).
    static_window = times <= th.t_s_th + 1e-9
    d_s = field(xy[:, static_window])
    bad_s = np.zeros(xy.shape[:2], bool)
    bad_s[:, static_window] = d_s < limit
    escape = np.zeros(len(actions), bool)
    if inside:
        escape = _escape(pose, actions, d_s, d_here, limit, pts, params)
        bad_s[escape] = False
    # People within t_d_th: f_d(t) > p_th, i.e. m^2 < -2 ln p_th (no exponentials needed).
    people_window = times <= th.t_d_th + 1e-9
    bad_d = np.zeros(xy.shape[:2], bool)
    near_people = False
    if len(means):
        trail = None
        if params.trailing_reach:
            trail = trailing_reach(actions[:, 0], pose, means, track_moving, params, platform)
        m2 = person_mahalanobis2(
            xy[:, people_window],
            times[people_window],
            means,
            covs,
            radii + params.person_margin,
            platform.robot_radius,
            params.full_propagation,
            _sum_reach(
                _headway_reach(actions[:, 0], means, radii, track_moving, pts, params), trail
            ),
        )
        bad_d[:, people_window] = np.any(m2 < -2.0 * np.log(params.p_th), axis=2)
        near_people = bool(np.any(m2[0] < -2.0 * np.log(params.p_th / 10)))
    violated = bad_s | bad_d
    wv, ww = params.w_v, params.w_w
    to_ref = wv * (actions[:, 0] - actions[0, 0]) ** 2 + ww * (actions[:, 1] - actions[0, 1]) ** 2
    return Evaluation(
        th=th,
        actions=actions,
        times=times,
        xy=xy,
        people_window=people_window,
        bad_s=bad_s,
        t_min=first_violation(violated, times, horizon),
        accepted=~violated.any(axis=1),
        escape=escape,
        near_people=near_people,
        d_ref=d_s[0],
        d_here=d_here,
        limit=limit,
        to_ref=to_ref,
        points=pts,
        means=means,
        covs=covs,
        radii=radii,
    )


def paper_choice(ev: Evaluation) -> Choice:
    """Algorithm 3, lines 23-26: the accepted action nearest u* in the weighted 2-norm
    (``follow`` when that is u* itself and nothing is near its arc: no static point within
    half dis_sta, no person's density above p_th / 10), else the rejected action with the
    largest t_min (among the ties, t_min being a multiple of dt, the one nearest u*)."""
    d_ref = ev.d_ref
    static_far = (
        len(ev.points) == 0 or np.all(np.isinf(d_ref)) or np.min(d_ref) > ev.th.dis_sta / 2
    )
    if ev.accepted[0] and not ev.near_people and static_far:
        return Choice(0, "follow")
    if ev.accepted.any():
        cost = np.where(ev.accepted, ev.to_ref, np.inf)
        k = int(np.argmin(cost))
        reason = (
            f"escape: {ev.d_here:.2f} m from static points, inside the {ev.limit:.2f} m margin"
            if ev.escape[k]
            else ""
        )
        return Choice(k, "nearest", reason)
    longest = ev.t_min >= ev.t_min.max() - 1e-9
    k = int(np.flatnonzero(longest)[np.argmin(ev.to_ref[longest])])
    return Choice(k, "longest", "no safe action: the longest-lasting one")


# ---- Beyond the paper: the fallbacks, tried in this order, each with its GVOParams switch ----


def turn_away(ev: Evaluation, choice: Choice, pose, u_star, params, platform, velocity):
    """``turn_away``: where the accepted action nearest u* stands beside an obstacle ahead on
    one side while u* moves on, the nearest one turning away from it (:func:`_turn_away`)."""
    if choice.rule != "nearest":
        return None
    cost = np.where(ev.accepted, ev.to_ref, np.inf)
    turn = _turn_away(
        pose, u_star, ev.actions, ev.accepted, cost, choice.k, ev.points, ev.d_here, ev.limit
    )
    return None if turn is None else Choice(turn[0], "nearest", turn[1])


def brake_aware_fallback(ev: Evaluation, choice: Choice, pose, u_star, params, platform, velocity):
    """``brake_aware_fallback``: where the longest-lasting action leaves less than t_c_th to
    brake to rest from its speed (t_min - v / a_max) before its first violation, the one with
    the most such time in hand (in whole steps dt; among the ties the nearest u*)."""
    if choice.rule != "longest":
        return None
    brake = np.maximum(ev.actions[:, 0], 0.0) / platform.a_max
    if ev.t_min[choice.k] - brake[choice.k] >= ev.th.t_c_th:
        return None
    in_hand = np.floor((ev.t_min - brake) / params.dt + 1e-9) * params.dt
    most = in_hand >= in_hand.max() - 1e-9
    k = int(np.flatnonzero(most)[np.argmin(ev.to_ref[most])])
    return Choice(k, "longest", "no safe action: the one with the most time in hand to brake")


def contact_fallback(ev: Evaluation, choice: Choice, pose, u_star, params, platform, velocity):
    """``contact_fallback``: where the stop is due (no action accepted, the chosen t_min <
    t_c_th) and people are near, the action nearest u*, no faster than the robot goes now,
    that keeps the static margin and comes within FALLBACK_MARGIN of no person (instead of
    person_margin; no headway) over the horizon: the robot brakes over v / a_max, and a
    walker whose line it is crossing walks into its side."""
    if choice.rule != "longest" or ev.t_min[choice.k] >= ev.th.t_c_th or len(ev.means) == 0:
        return None
    m2_touch = person_mahalanobis2(
        ev.xy[:, ev.people_window],
        ev.times[ev.people_window],
        ev.means,
        ev.covs,
        ev.radii + FALLBACK_MARGIN,
        platform.robot_radius,
        params.full_propagation,
    )
    clear = ~ev.bad_s.any(axis=1) & ~np.any(m2_touch < -2.0 * np.log(params.p_th), axis=(1, 2))
    if velocity is not None and np.isfinite(velocity[0]):
        # Never faster than now: a person who has just set off is tracked slower than they
        # walk, and speeding up to pass in front of them on that estimate turned an emergency
        # into a collision at speed.
        clear &= ev.actions[:, 0] <= max(float(velocity[0]), 0.0) + 1e-9
    if not clear.any():
        return None
    j = int(np.flatnonzero(clear)[np.argmin(ev.to_ref[clear])])
    return Choice(
        j,
        "fallback",
        f"every action breaks a margin within {ev.t_min[choice.k]:.2f} s; one touching no one"
        f" (within {FALLBACK_MARGIN:.2f} m)",
    )


#: The fallbacks after the paper's choice, in order: (GVOParams switch, function). Each may
#: replace the choice so far; the paper's stop rule is applied after them.
FALLBACKS = (
    ("turn_away", turn_away),
    ("brake_aware_fallback", brake_aware_fallback),
    ("contact_fallback", contact_fallback),
)


def gvo_decide(
    pose: np.ndarray,
    u_star: np.ndarray,
    static_points: np.ndarray,
    track_means: np.ndarray,
    track_covs: np.ndarray,
    track_radii: np.ndarray,
    params,
    platform,
    velocity: np.ndarray | None = None,
    acceleration_window: float | None = None,
    track_moving: np.ndarray | None = None,
    cruise_speed: float | None = None,
) -> GVODecision:
    """Algorithm 3 for one control step: :func:`evaluate_actions` (lines 1-22),
    :func:`paper_choice` (lines 23-26), the switched-on :data:`FALLBACKS` in order, then the
    paper's stop (lines 27-28: the robot stops where the chosen t_min < t_c_th).

    Args:
        pose: [x (m), y (m), yaw (rad)] (odometry).
        u_star: the reference action [v (m/s), w (rad/s)] (the follower's).
        static_points: (N, 2) m, this scan's static returns (world).
        track_means, track_covs, track_radii: the confirmed tracks (T, 4), (T, 4, 4), (T,).
        params: GVOParams (n_actions, dt, thresholds, p_th, margins, weights, switches).
        platform: PlatformParams.
        velocity: the current [v (m/s), w (rad/s)], for the acceleration window and the
            contact fallback.
        acceleration_window: s; if set, actions are limited to what the platform's
            acceleration limits reach from ``velocity`` in that time.
        track_moving: (T,) bool, the tracks that walk; the others stand, and those standing
            free (:func:`free_standing`) get ``params.standing_headway``, the walking ones
            the robot trails the trailing reach (:func:`trailing_reach`; None: every track
            faster than CREEP_SPEED walks).
        cruise_speed: m/s, the follower's cruise speed where a planned path is followed
            (for ``params.path_static_range``; None: no path).
    """
    empty = np.zeros((0, 2))

    def invalid(reason: str) -> GVODecision:
        return GVODecision(
            np.zeros(2), "invalid", reason, empty, np.zeros(0, bool), np.zeros(0), 0.0
        )

    for name, value in (("robot_pose", pose), ("reference_action", u_star)):
        if not np.all(np.isfinite(value)):
            return invalid(f"non-finite {name}")
    pts = np.asarray(static_points, float).reshape(-1, 2)
    if not np.all(np.isfinite(pts)):
        return invalid("non-finite static_points")
    means = np.asarray(track_means, float).reshape(-1, 4)
    covs = np.asarray(track_covs, float).reshape(-1, 4, 4)
    if not (np.all(np.isfinite(means)) and np.all(np.isfinite(covs))):
        return invalid("non-finite tracks")
    radii = np.asarray(track_radii, float)
    ev = evaluate_actions(
        pose,
        u_star,
        pts,
        means,
        covs,
        radii,
        params,
        platform,
        velocity,
        acceleration_window,
        track_moving,
        cruise_speed,
    )
    choice = paper_choice(ev)
    if choice.rule == "follow":
        return GVODecision(
            ev.actions[0].copy(), "follow", "", ev.actions, ev.accepted, ev.t_min, ev.t_min[0]
        )
    for switch, fallback in FALLBACKS:
        if getattr(params, switch):
            choice = fallback(ev, choice, pose, u_star, params, platform, velocity) or choice
    t_chosen = float(ev.t_min[choice.k])
    if choice.rule == "longest" and t_chosen < ev.th.t_c_th:
        return GVODecision(
            np.zeros(2),
            "stop",
            f"every action collides within {t_chosen:.2f} s",
            ev.actions,
            ev.accepted,
            ev.t_min,
            t_chosen,
        )
    return GVODecision(
        ev.actions[choice.k].copy(),
        "avoid",
        choice.reason,
        ev.actions,
        ev.accepted,
        ev.t_min,
        t_chosen,
    )
