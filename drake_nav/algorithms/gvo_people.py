"""Algorithm 3's dynamic obstacles: f_d, the normalised density of each tracked person at the
robot's pose along an arc, as a Mahalanobis distance under the propagated covariance; and the
reaches beyond the paper (``person_margin``, the headways, the trailing reach) and the test
of a person standing free.
"""

import math

import numpy as np
from scipy.spatial import cKDTree

__all__ = [
    "ATTACHED_GAP",
    "CREEP_SPEED",
    "OWN_BAND",
    "TRAILING_CONE",
    "escaping",
    "free_standing",
    "person_density",
    "person_mahalanobis2",
    "trailing",
    "trailing_reach",
]


#: m beyond a standing track's radius that its own returns (and mapped cells) may lie.
OWN_BAND = 0.1

#: m beyond a standing track's radius within which a static point that is not its own makes it
#: part of the static world (a block's end or a pole beside a wall that the clusterer took
#: for a person), not a person standing free who may walk off.
ATTACHED_GAP = 0.2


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
    reach = robot_radius + person_radii[None, None, :]
    if extra_reach is not None:
        extra = np.asarray(extra_reach, float)
        reach = reach + (extra[:, None, None] if extra.ndim == 1 else extra[:, None, :])
    reach = reach.astype(np.float32)
    # In place over (A, K, T) buffers: the same operations in the same order as
    # shrink = max(|d| - reach, 0) / max(|d|, 1e-12); d *= shrink; a dx^2 + 2 b dx dy + c dy^2.
    norm = dx * dx
    tmp = dy * dy
    norm += tmp
    np.sqrt(norm, out=norm)
    np.subtract(norm, reach, out=tmp)
    np.maximum(tmp, 0.0, out=tmp)
    np.maximum(norm, np.float32(1e-12), out=norm)
    np.divide(tmp, norm, out=tmp)  # shrink
    dx *= tmp
    dy *= tmp
    out = np.multiply(ia[None], dx, out=norm)
    out *= dx
    np.multiply(2.0 * ib[None], dx, out=tmp)
    tmp *= dy
    out += tmp
    np.multiply(ic[None], dy, out=tmp)
    tmp *= dy
    out += tmp
    return out


def escaping(xy: np.ndarray, times: np.ndarray, here: np.ndarray, means: np.ndarray):
    """(A, T) bool: the actions whose arc ``xy`` (A, K, 2) at ``times`` (K,) never comes
    closer to each track's predicted centre ``mu_p + mu_v t`` than the robot is now (``here``)
    or was at the step before (``person_escape``)."""
    means = np.asarray(means, float).reshape(-1, 4)
    centres = means[None, :, :2] + times[:, None, None] * means[None, :, 2:]  # (K, T, 2)
    d = np.linalg.norm(xy[:, :, None, :] - centres[None], axis=-1)  # (A, K, T)
    d0 = np.linalg.norm(np.asarray(here, float)[None, :] - means[:, :2], axis=-1)  # (T,)
    steps = np.concatenate([np.broadcast_to(d0, (len(xy), 1, len(d0))), d], axis=1)
    return np.all(np.diff(steps, axis=1) >= -1e-9, axis=1)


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
