"""Generalized velocity obstacles for the differential-drive robot (paper Algorithm 3, eq. 7-8).

Pure numpy/scipy, vectorised over actions x times x obstacles; the steps live in
:mod:`gvo_actions`, :mod:`gvo_static`, :mod:`gvo_people`, :mod:`gvo_types` and
:mod:`gvo_fallbacks`. One decision,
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
:data:`FALLBACKS`: :func:`turn_away`, :func:`brake_aware_fallback`, :func:`contact_fallback`,
:func:`hit_escape`.
The system (:class:`drake_nav.systems.gvo.GVOSelector`) adds the static map's cells
(``static_map``), the stale-perception stop (``stale_stop``) and the shrunk static range
along a planned path (``path_static_range``).

``p_th`` maps to a Mahalanobis radius: ``f_d > p_th`` exactly when
``delta^T Sigma^-1 delta < -2 ln p_th`` (p_th = 0.1: 2.15 standard deviations).
"""

import numpy as np

from drake_nav.algorithms.gvo_actions import (
    Thresholds,
    acceleration_box,
    action_box,
    derived_thresholds,
    sample_actions,
)
from drake_nav.algorithms.gvo_fallbacks import (
    FALLBACKS,
    brake_aware_fallback,
    contact_fallback,
    hit_escape,
    turn_away,
)
from drake_nav.algorithms.gvo_people import (
    ATTACHED_GAP,
    _headway_reach,
    _sum_reach,
    escaping,
    free_standing,
    person_density,
    person_mahalanobis2,
    trailing,
    trailing_reach,
)
from drake_nav.algorithms.gvo_static import (
    ESCAPE_FAN,
    StaticDistanceField,
    _escape,
    _escape_fan,
    static_distances,
)
from drake_nav.algorithms.gvo_types import Choice, Evaluation, GVODecision, first_violation
from drake_nav.algorithms.kinematics import arc_poses, stopping_arcs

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
    "hit_escape",
    "paper_choice",
    "person_density",
    "person_mahalanobis2",
    "sample_actions",
    "static_distances",
    "trailing",
    "trailing_reach",
    "turn_away",
]


def _any_last(a: np.ndarray) -> np.ndarray:
    """``np.any(a, axis=-1)`` of a bool array with a short last axis (one OR per entry of
    it, far faster than numpy's reduction along it)."""
    out = a[..., 0].copy()
    for j in range(1, a.shape[-1]):
        out |= a[..., j]
    return out


def _people_violations(
    xy,
    *,
    times,
    window,
    here,
    pose,
    actions,
    means,
    covs,
    radii,
    track_moving,
    pts,
    params,
    platform,
    u_star,
    velocity,
):
    """(bad_d (A, K) bool, near_people): the steps of the arcs ``xy`` (A, K, 2) where a
    person's density exceeds p_th within t_d_th (``window``), and whether anyone is near the
    first action's arc (density above p_th / 10)."""
    bad_d = np.zeros(xy.shape[:2], bool)
    if not len(means):
        return bad_d, False
    trail = None
    if params.trailing_reach:
        trail = trailing_reach(actions[:, 0], pose, means, track_moving, params, platform)
    m2 = person_mahalanobis2(
        xy[:, window],
        times[window],
        means,
        covs,
        radii + params.person_margin,
        platform.robot_radius,
        params.full_propagation,
        _sum_reach(_headway_reach(actions[:, 0], means, radii, track_moving, pts, params), trail),
    )
    inside_reach = m2 < -2.0 * np.log(params.p_th)  # (A, K, T)
    if params.person_escape:
        # Already inside a person's reach whatever the robot does: moving away from them
        # is no violation (for that person).
        trapped = np.all(inside_reach[:, 0, :], axis=0)  # (T,)
        if np.any(trapped):
            away = escaping(xy[:, window], times[window], here, means)
            inside_reach &= ~(away & trapped[None, :])[:, None, :]
    bad_d[:, window] = _any_last(inside_reach)
    if params.yield_speed:
        _yield_speed(bad_d, actions, u_star, velocity)
    return bad_d, bool(np.any(m2[0] < -2.0 * np.log(params.p_th / 10)))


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
    window = acceleration_box(platform, velocity, acceleration_window)
    actions = sample_actions(u_star, platform, params.n_actions, window)
    th = derived_thresholds(params, platform, cruise_speed, float(np.max(np.abs(actions[:, 0]))))
    horizon = max(th.t_s_th, th.t_d_th)
    times = np.arange(1, int(np.ceil(horizon / params.dt)) + 1) * params.dt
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
    people = dict(
        times=times,
        window=people_window,
        here=here,
        pose=pose,
        actions=actions,
        means=means,
        covs=covs,
        radii=radii,
        track_moving=track_moving,
        pts=pts,
        params=params,
        platform=platform,
        u_star=u_star,
        velocity=velocity,
    )
    bad_d, near_people = _people_violations(xy, **people)
    violated = bad_s | bad_d
    t_min = first_violation(violated, times, horizon)
    accepted = ~violated.any(axis=1)
    if params.stop_after is not None:
        # The same action held for stop_after, then braked to rest: admissible where either
        # arc is clear (the robot can still stop short of what the held arc meets).
        xy_stop = stopping_arcs(pose, actions, times, params.stop_after, platform)
        bad_stop = field(xy_stop) < limit  # every step: the robot stops inside the horizon
        bad_stop[escape] = False
        stop_d, _ = _people_violations(xy_stop, **people)
        violated_stop = bad_stop | stop_d
        t_min = np.maximum(t_min, first_violation(violated_stop, times, horizon))
        accepted = accepted | ~violated_stop.any(axis=1)
    wv, ww = params.w_v, params.w_w
    to_ref = wv * (actions[:, 0] - actions[0, 0]) ** 2 + ww * (actions[:, 1] - actions[0, 1]) ** 2
    return Evaluation(
        th=th,
        actions=actions,
        times=times,
        xy=xy,
        people_window=people_window,
        bad_s=bad_s,
        t_min=t_min,
        accepted=accepted,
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


def _yield_speed(bad_d, actions, u_star, velocity) -> None:
    """``yield_speed``: where a person's reach rejects an action no faster than the larger of
    u*'s speed and the current one, every faster action is rejected (in place, from its first
    step) too: the robot yields rather than speeding up to pass ahead."""
    cap = max(float(u_star[0]), float(velocity[0]) if velocity is not None else -np.inf)
    faster = actions[:, 0] > cap + 1e-9
    if np.any(bad_d[~faster]):
        bad_d[faster, 0] = True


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
