"""Multi-person Kalman tracking, state ``[px, py, vx, vy]`` (paper Sec. III-A). Pure numpy.

Constant-velocity model with white-acceleration process noise, driven by filterpy's
``predict`` / ``update`` functions on arrays (no ``KalmanFilter`` objects: the state lives in a
Drake Context, which deep-copies it on every update). One scan is one :func:`tracker_step`:

1. :func:`predict_tracks` — every track to the scan's time (dt from simulated time);
2. :func:`associate` — gated global nearest neighbour: Mahalanobis d^2 of each cluster centre
   under each track's innovation covariance (predicted with the maneuver noise, below), solved with
   ``scipy.optimize.linear_sum_assignment``, pairs beyond the gate rejected; then
   :func:`reacquire` (``reacquire``, on by default; beyond the paper) — the tracks and
   clusters left over, paired within the distance a person
   can cover (``max_speed`` x the time since the track's last update, plus 3 standard
   deviations): a standing person who sets off at a run, or whose first fixes lag (returns on
   mapped cells), keeps its track (confirmed, its id) instead of starting a new one that needs
   confirming;
3. :func:`update_tracks` — the Kalman update of each associated track; a track whose
   normalised innovation exceeds ``maneuver_chi2`` (a person starting, stopping or turning)
   is first re-predicted from the last scan (``maneuver``, on by default; beyond the paper)
   with a velocity jump of standard deviation
   ``maneuver_scale x accel_noise_std x dt`` (a step in velocity: the update then reads the
   new velocity from the innovation, where a white-acceleration step of that size read twice
   the speed of a person who set off, and a standing person walking off at 1.5 m/s was
   deleted as faster than any walker); a re-acquired one is re-initialised at the measurement
   (its velocity as uncertain as a new track's, so that the next scans learn it, and the GVO
   gives it the wide berth of an unknown motion);
4. unassociated tracks coast (prediction only, covariance growing) and are deleted after
   ``max_misses`` (``tentative_max_misses`` before confirmation); unassociated clusters start
   tentative tracks, confirmed after ``confirm_hits``;
5. tracks significantly faster than ``max_speed`` are deleted (:func:`implausibly_fast`);
6. :func:`moving_flags` — ``moving`` once the speed estimate is both above ``moving_speed`` and
   significant (``v^T P_v^-1 v > moving_chi2``), with hysteresis (it stays moving while the
   speed is above half the threshold); with ``free_space_evidence`` (beyond the paper) also
   only once ``motion_evidence`` of the track's measurements stood where the map had seen free
   floor (``Clusters.seen_free``): a changing centroid alone is no evidence of motion; with
   ``evidence_window`` it starts and stays moving only while the last such measurement is
   at most that old (evidence earned once does not last).
"""

import dataclasses as dc

import numpy as np
from filterpy.common import Q_discrete_white_noise
from filterpy.kalman import predict, update
from scipy.optimize import linear_sum_assignment

from drake_nav.params import TrackerParams

__all__ = [
    "H",
    "TrackState",
    "associate",
    "cv_model",
    "fuse_radius",
    "in_view",
    "maneuver_prior",
    "moving_flags",
    "position_std",
    "predict_tracks",
    "reacquire",
    "tracker_step",
    "update_tracks",
]

#: Measurement matrix: the tracker measures position.
H = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]])


@dc.dataclass(frozen=True)
class TrackState:
    """All tracks at time ``t`` (arrays of length K; small, so cheap to deep-copy)."""

    ids: np.ndarray  # (K,) int
    x: np.ndarray  # (K, 4) [px, py, vx, vy]
    P: np.ndarray  # (K, 4, 4)
    ages: np.ndarray  # (K,) s
    hits: np.ndarray  # (K,) int
    misses: np.ndarray  # (K,) int, consecutive
    moving: np.ndarray  # (K,) bool
    t: float  # s, time of the estimate
    next_id: int = 1
    radius: np.ndarray | None = None  # (K,) m, each person's radius estimate
    radius_var: np.ndarray | None = None  # (K,) m^2
    evidence: np.ndarray | None = None  # (K,) int, measurements that stood on seen-free floor
    evidence_t: np.ndarray | None = None  # (K,) s, the last such measurement's time (-inf: none)

    def __post_init__(self) -> None:
        if self.evidence is None:
            object.__setattr__(self, "evidence", np.zeros(len(self.ids), np.int64))
        if self.evidence_t is None:
            object.__setattr__(self, "evidence_t", np.full(len(self.ids), -np.inf))
        if self.radius is None:
            object.__setattr__(self, "radius", np.full(len(self.ids), 0.3))
        if self.radius_var is None:
            object.__setattr__(self, "radius_var", np.full(len(self.ids), 0.05**2))

    @classmethod
    def empty(cls, t: float = 0.0) -> "TrackState":
        z = np.zeros(0)
        return cls(
            z.astype(np.int64),
            np.zeros((0, 4)),
            np.zeros((0, 4, 4)),
            z,
            z.astype(np.int64),
            z.astype(np.int64),
            z.astype(bool),
            float(t),
        )

    def __len__(self) -> int:
        return len(self.ids)

    def confirmed(self, params: TrackerParams) -> np.ndarray:
        return self.hits >= params.confirm_hits

    def select(self, keep: np.ndarray) -> "TrackState":
        return dc.replace(
            self,
            ids=self.ids[keep],
            x=self.x[keep],
            P=self.P[keep],
            ages=self.ages[keep],
            hits=self.hits[keep],
            misses=self.misses[keep],
            moving=self.moving[keep],
            radius=self.radius[keep],
            radius_var=self.radius_var[keep],
            evidence=self.evidence[keep],
            evidence_t=self.evidence_t[keep],
        )


def cv_model(dt: float, accel_std: float) -> tuple[np.ndarray, np.ndarray]:
    """Transition F and process noise Q of the constant-velocity model over ``dt`` (s)."""
    F = np.eye(4)
    F[0, 2] = F[1, 3] = dt
    Q = Q_discrete_white_noise(dim=2, dt=dt, var=accel_std**2, block_size=2, order_by_dim=False)
    return F, Q


def predict_tracks(state: TrackState, t: float, params: TrackerParams) -> TrackState:
    """Every track predicted to time ``t`` (no change when dt <= 0)."""
    dt = float(t) - state.t
    if dt <= 0 or len(state) == 0:
        return dc.replace(state, t=max(state.t, float(t)))
    F, Q = cv_model(dt, params.accel_noise_std)
    x = np.empty_like(state.x)
    P = np.empty_like(state.P)
    for k in range(len(state)):
        x[k], P[k] = predict(state.x[k], state.P[k], F, Q)
    return dc.replace(state, x=x, P=P, ages=state.ages + dt, t=float(t))


def maneuver_prior(P: np.ndarray, dt: float, params: TrackerParams) -> np.ndarray:
    """Covariances (K, 4, 4) with a velocity jump added: (maneuver_scale x accel_noise_std x
    dt)^2 on each velocity axis (a person may change velocity that much between scans)."""
    P = np.array(P, float, copy=True)
    jump = (params.maneuver_scale * params.accel_noise_std * dt) ** 2
    P[:, 2, 2] += jump
    P[:, 3, 3] += jump
    return P


def associate(
    state: TrackState,
    z: np.ndarray,
    R: np.ndarray,
    gate_chi2: float,
    P_gate: np.ndarray | None = None,
) -> tuple[list[tuple[int, int]], np.ndarray, np.ndarray]:
    """Gated assignment of measurements z (C, 2) with covariances R (C, 2, 2) to tracks.

    ``P_gate`` (T, 4, 4), if given, replaces the tracks' covariances in the gate (the
    maneuver-inflated prediction, so that a person who starts walking is not lost).
    Returns the (track, measurement) pairs and the indices of the unassigned tracks and
    measurements.
    """
    n_t, n_z = len(state), len(z)
    if n_t == 0 or n_z == 0:
        return [], np.arange(n_t), np.arange(n_z)
    P = state.P if P_gate is None else P_gate
    S = P[:, None, :2, :2] + R[None, :, :, :]  # (T, C, 2, 2)
    nu = z[None, :, :] - state.x[:, None, :2]  # (T, C, 2)
    d2 = np.einsum("tci,tcij,tcj->tc", nu, np.linalg.inv(S), nu)
    big = 1e9
    cost = np.where(d2 <= gate_chi2, d2, big)
    rows, cols = linear_sum_assignment(cost)
    pairs = [(int(r), int(c)) for r, c in zip(rows, cols, strict=True) if cost[r, c] < big]
    used_t = {p[0] for p in pairs}
    used_z = {p[1] for p in pairs}
    return (
        pairs,
        np.array([k for k in range(n_t) if k not in used_t], np.int64),
        np.array([j for j in range(n_z) if j not in used_z], np.int64),
    )


def reacquire(
    state: TrackState,
    lost: np.ndarray,
    new: np.ndarray,
    z: np.ndarray,
    R: np.ndarray,
    reach: np.ndarray,
) -> tuple[list[tuple[int, int]], np.ndarray, np.ndarray]:
    """Second pass of the association: the tracks ``lost`` and measurements ``new`` that the
    Mahalanobis gate left unpaired, paired (``linear_sum_assignment`` on the distance) where a
    measurement lies within ``reach`` (T,) m of a track's predicted position plus 3 standard
    deviations of the track's and the measurement's position (largest axis).

    Returns the new pairs and the tracks and measurements still unpaired.
    """
    lost, new = np.asarray(lost, np.int64), np.asarray(new, np.int64)
    if len(lost) == 0 or len(new) == 0:
        return [], lost, new
    d = np.linalg.norm(z[new][None, :, :] - state.x[lost][:, None, :2], axis=2)  # (L, N)
    S = state.P[lost][:, None, :2, :2] + R[new][None]
    sigma = np.sqrt(np.linalg.eigvalsh(S)[..., -1])
    limit = reach[lost][:, None] + 3.0 * sigma
    big = 1e9
    cost = np.where(d <= limit, d, big)
    rows, cols = linear_sum_assignment(cost)
    pairs = [
        (int(lost[r]), int(new[c])) for r, c in zip(rows, cols, strict=True) if cost[r, c] < big
    ]
    used_t = {p[0] for p in pairs}
    used_z = {p[1] for p in pairs}
    return (
        pairs,
        np.array([k for k in lost if k not in used_t], np.int64),
        np.array([j for j in new if j not in used_z], np.int64),
    )


def update_tracks(
    state: TrackState,
    pairs: list[tuple[int, int]],
    z: np.ndarray,
    R: np.ndarray,
    maneuver: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None,
    maneuver_chi2: float = np.inf,
    reset: dict[int, tuple[float, float]] | None = None,
) -> TrackState:
    """Kalman update of each associated track; hits + 1 and misses reset for them.

    ``maneuver`` = (prior x, prior P, F, Q) lets a track whose normalised innovation ``d^2``
    exceeds ``maneuver_chi2`` be re-predicted from its prior (P already holding the velocity
    jump, see :func:`maneuver_prior`) before the update (a person starting, stopping or
    turning: the constant-velocity model's white acceleration is too small for that step).
    ``reset`` maps a track index to (position variance, velocity variance) m^2, (m/s)^2 added
    to its predicted covariance, with the position-velocity correlation dropped, before the
    update (a re-acquired track: the update puts it at the measurement and keeps its velocity
    open).
    """
    x, P = state.x.copy(), state.P.copy()
    hits, misses = state.hits.copy(), state.misses.copy()
    reset = reset or {}
    for k, j in pairs:
        if k in reset:
            var_p, var_v = reset[k]
            P[k, :2, 2:] = P[k, 2:, :2] = 0.0
            P[k, :2, :2] += var_p * np.eye(2)
            P[k, 2:, 2:] += var_v * np.eye(2)
        elif maneuver is not None:
            nu = z[j] - x[k, :2]
            S = P[k, :2, :2] + R[j]
            if nu @ np.linalg.solve(S, nu) > maneuver_chi2:
                x0, P0, F, Q_m = maneuver[0][k], maneuver[1][k], maneuver[2], maneuver[3]
                x[k], P[k] = predict(x0, P0, F, Q_m)
        xk, Pk = update(x[k], P[k], z[j], R[j], H)
        x[k], P[k] = xk, 0.5 * (Pk + Pk.T)
        hits[k] += 1
        misses[k] = 0
    return dc.replace(state, x=x, P=P, hits=hits, misses=misses)


def position_std(P: np.ndarray) -> np.ndarray:
    """(K,) m: the largest standard deviation of each track's position (its covariance's
    larger eigenvalue, square-rooted)."""
    P = np.asarray(P, float).reshape(-1, 4, 4)
    a, b, c = P[:, 0, 0], P[:, 0, 1], P[:, 1, 1]
    return np.sqrt(0.5 * (a + c) + np.sqrt(0.25 * (a - c) ** 2 + b * b))


def in_view(positions: np.ndarray, radii: np.ndarray, sensor) -> np.ndarray:
    """(K,) bool: each person (centre, radius) lies wholly within the lidar's field of view and
    range. ``sensor``: (x (m), y (m), yaw (rad), fov (rad), range_max (m))."""
    x, y, yaw, fov, range_max = (float(v) for v in sensor)
    rel = np.asarray(positions, float).reshape(-1, 2) - [x, y]
    dist = np.hypot(rel[:, 0], rel[:, 1])
    bearing = np.arctan2(rel[:, 1], rel[:, 0]) - yaw
    bearing = np.abs(np.arctan2(np.sin(bearing), np.cos(bearing)))
    half_width = np.arcsin(np.clip(np.asarray(radii, float) / np.maximum(dist, 1e-9), 0.0, 1.0))
    return (bearing + half_width <= fov / 2) & (dist + np.asarray(radii, float) <= range_max)


def occluded(
    positions: np.ndarray,
    radii: np.ndarray,
    pose,
    angles: np.ndarray,
    ranges: np.ndarray,
    margin: float = 0.1,
) -> np.ndarray:
    """(K,) bool: every beam across each person (centre, radius) returned nearer than the
    person's near side less ``margin``: something stands between the lidar and them.

    ``pose``: the sensor's (x (m), y (m), yaw (rad)); ``angles``, ``ranges``: the scan (sensor
    frame, angles increasing). A beam with no return (inf, NaN) sees past: not occluded. A
    person outside the scan's angles is not occluded (see :func:`in_view`).
    """
    x, y, yaw = (float(v) for v in pose[:3])
    angles = np.asarray(angles, float)
    ranges = np.asarray(ranges, float)
    rel = np.asarray(positions, float).reshape(-1, 2) - [x, y]
    radii = np.asarray(radii, float).reshape(-1)
    dist = np.hypot(rel[:, 0], rel[:, 1])
    bearing = np.arctan2(rel[:, 1], rel[:, 0]) - yaw
    bearing = np.arctan2(np.sin(bearing), np.cos(bearing))
    half = np.arcsin(np.clip(radii / np.maximum(dist, 1e-9), 0.0, 1.0))
    out = np.zeros(len(rel), bool)
    near = np.where(np.isfinite(ranges) & (ranges > 0), ranges, np.inf)
    for k in range(len(rel)):
        lo, hi = np.searchsorted(angles, [bearing[k] - half[k], bearing[k] + half[k]])
        if hi <= lo or lo == 0 or hi >= len(angles):
            continue  # between two beams, or at the scan's edge
        out[k] = bool(np.all(near[lo:hi] < dist[k] - radii[k] - margin))
    return out


def implausibly_fast(state: TrackState, params: TrackerParams) -> np.ndarray:
    """(K,) bool: the speed estimate is above max_speed and significant — no walking person
    moves so fast; such tracks come from clutter (e.g. a wall beside a robot that spins)."""
    v = state.x[:, 2:]
    speed = np.linalg.norm(v, axis=1)
    if len(v) == 0:
        return np.zeros(0, bool)
    significance = np.einsum("ki,kij,kj->k", v, np.linalg.inv(state.P[:, 2:, 2:]), v)
    return (speed > params.max_speed) & (significance > params.moving_chi2)


def moving_flags(state: TrackState, params: TrackerParams) -> np.ndarray:
    """(K,) bool: the speed is above moving_speed and significant; hysteresis to half.

    With ``free_space_evidence``, a track starts moving only once ``motion_evidence`` of its
    measurements brought evidence of motion; with ``evidence_window`` as well, it starts and
    stays moving only while its last such measurement is at most that old."""
    if len(state) == 0:
        return np.zeros(0, bool)
    v = state.x[:, 2:]
    speed = np.linalg.norm(v, axis=1)
    Pv = state.P[:, 2:, 2:]
    significance = np.einsum("ki,kij,kj->k", v, np.linalg.inv(Pv), v)
    start = (speed > params.moving_speed) & (significance > params.moving_chi2)
    keep = state.moving & (speed > 0.5 * params.moving_speed)
    if params.free_space_evidence:
        start &= state.evidence >= params.motion_evidence
        if params.evidence_window is not None:
            recent = state.t - state.evidence_t <= params.evidence_window + 1e-9
            start &= recent
            keep &= recent
    return start | keep


def fuse_radius(
    mean: np.ndarray, var: np.ndarray, meas: np.ndarray, meas_var: np.ndarray, floor_var: float
) -> tuple[np.ndarray, np.ndarray]:
    """Fuse per-scan radius measurements into constant-radius estimates (scalar Kalman).

    Measurements with infinite variance (arcs too short to tell) change nothing; the variance
    never drops below ``floor_var`` (people are not exact cylinders).
    """
    ok = np.isfinite(meas) & np.isfinite(meas_var)
    gain = np.where(ok, var / (var + np.where(ok, meas_var, 1.0)), 0.0)
    new_mean = mean + gain * (np.where(ok, meas, mean) - mean)
    new_var = np.maximum((1.0 - gain) * var, floor_var)
    return new_mean, new_var


#: rad, how near the line of sight from the sensor a track's velocity must point for the
#: vacated evidence (``vacated_evidence``).
AWAY_ANGLE = np.deg2rad(30.0)


def _going_away(x: np.ndarray, sensor) -> np.ndarray:
    """(K,) bool: states [px, py, vx, vy] whose velocity points away from the sensor within
    AWAY_ANGLE of the line of sight."""
    los = x[:, :2] - np.asarray(sensor[:2], float)
    v = x[:, 2:]
    cos = np.sum(los * v, axis=1) / np.maximum(
        np.linalg.norm(los, axis=1) * np.linalg.norm(v, axis=1), 1e-12
    )
    return cos > np.cos(AWAY_ANGLE)


def tracker_step(
    state: TrackState,
    t: float,
    z: np.ndarray,
    R: np.ndarray,
    params: TrackerParams,
    radii: np.ndarray | None = None,
    radius_vars: np.ndarray | None = None,
    radius_prior: tuple[float, float] = (0.3, 0.05),
    sensor: tuple | None = None,
    seen_free: np.ndarray | None = None,
    scan: tuple | None = None,
    vacated: np.ndarray | None = None,
) -> TrackState:
    """One scan: predict to ``t``, associate and update, coast, spawn, prune, flag moving.

    Args:
        state: tracks at the previous scan.
        t: s, the scan's time.
        z: (C, 2) m, measured person centres (may be empty).
        R: (C, 2, 2) m^2, their covariances.
        params: the tracker's parameters.
        radii, radius_vars: (C,) each arc's own radius estimate (m, m^2; inf: unknown).
        radius_prior: (m, m) population mean and standard deviation of a person's radius.
        sensor: the lidar at the scan, (x (m), y (m), yaw (rad), fov (rad), range_max (m)),
            for ``params.coast_unseen`` (None: every unassociated track is a miss).
        seen_free: (C,) bool, each measurement's returns fell on floor the map had seen free
            (the evidence of motion of ``params.free_space_evidence``; None: all True).
        vacated: ids of the tracks whose marked cells this scan's beams crossed (with
            ``params.vacated_evidence`` and ``sensor``, each one measurement of evidence of
            motion more for a track going away from the sensor along its line of sight).
        scan: (angles (N,) rad, ranges (N,) m) of this scan in the sensor frame, with
            ``sensor``, for ``params.coast_occluded`` (None: no occlusion reasoning).
    """
    z = np.asarray(z, float).reshape(-1, 2)
    R = np.asarray(R, float).reshape(-1, 2, 2)
    n_z = len(z)
    radii = np.full(n_z, np.nan) if radii is None else np.asarray(radii, float)
    radius_vars = np.full(n_z, np.inf) if radius_vars is None else np.asarray(radius_vars, float)
    seen_free = np.ones(n_z, bool) if seen_free is None else np.asarray(seen_free, bool)
    good = np.all(np.isfinite(z), axis=1) & np.all(np.isfinite(R), axis=(1, 2))
    z, R, radii, radius_vars = z[good], R[good], radii[good], radius_vars[good]
    seen_free = seen_free[good]
    prior = state
    state = predict_tracks(state, t, params)
    maneuver, P_gate = None, None
    dt = state.t - prior.t
    if params.maneuver and dt > 0 and len(prior):
        F, Q = cv_model(dt, params.accel_noise_std)
        P_jump = maneuver_prior(prior.P, dt, params)
        maneuver = (prior.x, P_jump, F, Q)
        P_gate = np.einsum("ij,njk,lk->nil", F, P_jump, F) + Q
    pairs, lost, new = associate(state, z, R, params.gate_chi2, P_gate)
    # How far each person may have gone from its prediction since its track's last update
    # (``misses`` scans before this one, at about this scan's spacing).
    reach = params.max_speed * max(dt, 0.0) * (1.0 + state.misses)
    extra = []
    if params.reacquire:
        extra, lost, new = reacquire(state, lost, new, z, R, reach)
    reset = {k: (reach[k] ** 2, params.initial_velocity_std**2) for k, _ in extra}
    state = update_tracks(state, pairs + extra, z, R, maneuver, params.maneuver_chi2, reset)
    pairs = pairs + extra
    if pairs:
        rows = np.array([p[0] for p in pairs])
        cols = np.array([p[1] for p in pairs])
        r_mean, r_var = state.radius.copy(), state.radius_var.copy()
        r_mean[rows], r_var[rows] = fuse_radius(
            r_mean[rows], r_var[rows], radii[cols], radius_vars[cols], params.radius_floor_std**2
        )
        evidence = state.evidence.copy()
        brought = seen_free[cols].copy()
        if params.vacated_evidence and vacated is not None and len(vacated) and sensor:
            # A track seen this scan whose earlier cells the beams now cross, going away from
            # the sensor along its line of sight (where floor seen free cannot show).
            away = _going_away(state.x[rows], sensor)
            brought |= np.isin(state.ids[rows], vacated) & away
        evidence[rows] += brought
        evidence_t = state.evidence_t.copy()
        evidence_t[rows[brought]] = state.t
        state = dc.replace(
            state, radius=r_mean, radius_var=r_var, evidence=evidence, evidence_t=evidence_t
        )
    misses = state.misses.copy()
    unseen = np.zeros(len(state), bool)
    if params.coast_unseen and sensor is not None and len(lost):
        # Beyond the paper: a confirmed track out of the lidar's view (its blind sector behind,
        # or beyond its range) is not missed, it coasts; it goes once its position is too
        # uncertain (unseen_max_std) or it comes back into view unseen.
        lost = np.asarray(lost, np.int64)
        out = (
            ~in_view(state.x[lost, :2], state.radius[lost], sensor) & state.confirmed(params)[lost]
        )
        unseen[lost[out]] = True
        lost = lost[~out]
    if params.coast_occluded and sensor is not None and scan is not None and len(lost):
        # Beyond the paper: a confirmed track hidden behind something nearer (every beam
        # across it returned short of it) is not missed, it coasts as an unseen one does.
        lost = np.asarray(lost, np.int64)
        hid = occluded(state.x[lost, :2], state.radius[lost], sensor[:3], scan[0], scan[1])
        hid &= state.confirmed(params)[lost]
        unseen[lost[hid]] = True
        lost = lost[~hid]
    misses[lost] += 1
    state = dc.replace(state, misses=misses)
    if len(new):
        v0 = params.initial_velocity_std**2
        P0 = np.zeros((len(new), 4, 4))
        P0[:, :2, :2] = R[new]
        P0[:, 2, 2] = P0[:, 3, 3] = v0
        n = len(new)
        r0, v0r = fuse_radius(
            np.full(n, radius_prior[0]),
            np.full(n, radius_prior[1] ** 2),
            radii[new],
            radius_vars[new],
            params.radius_floor_std**2,
        )
        state = TrackState(
            ids=np.concatenate([state.ids, state.next_id + np.arange(n)]),
            x=np.vstack([state.x, np.column_stack([z[new], np.zeros((n, 2))])]),
            P=np.concatenate([state.P, P0]),
            ages=np.concatenate([state.ages, np.zeros(n)]),
            hits=np.concatenate([state.hits, np.ones(n, np.int64)]),
            misses=np.concatenate([state.misses, np.zeros(n, np.int64)]),
            moving=np.concatenate([state.moving, np.zeros(n, bool)]),
            t=state.t,
            next_id=state.next_id + n,
            radius=np.concatenate([state.radius, r0]),
            radius_var=np.concatenate([state.radius_var, v0r]),
            evidence=np.concatenate([state.evidence, seen_free[new].astype(np.int64)]),
            evidence_t=np.concatenate(
                [state.evidence_t, np.where(seen_free[new], state.t, -np.inf)]
            ),
        )
    confirmed = state.confirmed(params)
    limit = np.where(confirmed, params.max_misses, params.tentative_max_misses)
    keep = (state.misses <= limit) & ~implausibly_fast(state, params)
    if unseen.any():
        unseen = np.concatenate([unseen, np.zeros(len(state) - len(unseen), bool)])
        keep &= ~(unseen & (position_std(state.P) > params.unseen_max_std))
    state = state.select(keep)
    if len(state) > params.max_tracks:
        # Keep confirmed tracks first, then the most hit.
        order = np.lexsort((-state.hits, ~state.confirmed(params)))
        state = state.select(np.sort(order[: params.max_tracks]))
    return dc.replace(state, moving=moving_flags(state, params))
