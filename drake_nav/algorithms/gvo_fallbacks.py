"""The GVO's fallbacks beyond the paper, each a ``GVOParams`` switch, applied after the paper's
choice in the order of :data:`FALLBACKS`: :func:`turn_away`, :func:`longest_speed_cap`,
:func:`brake_aware_fallback`, :func:`contact_fallback`, :func:`hit_escape`.
"""

import numpy as np

from drake_nav.algorithms.gvo_people import person_mahalanobis2
from drake_nav.algorithms.gvo_static import _turn_away
from drake_nav.algorithms.gvo_types import Choice, Evaluation

__all__ = [
    "FALLBACKS",
    "FALLBACK_MARGIN",
    "brake_aware_fallback",
    "contact_fallback",
    "hit_escape",
    "longest_speed_cap",
    "turn_away",
]


#: m kept from people by the contact fallback (a near miss predicted to the centimetre is a
#: collision at speed once the prediction is a few centimetres off).
FALLBACK_MARGIN = 0.1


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


def longest_speed_cap(ev: Evaluation, choice: Choice, pose, u_star, params, platform, velocity):
    """``longest_speed_cap``: where no action is safe and the longest-lasting one is faster than
    the robot goes now or u* asks, the longest-lasting of those no faster (among the ties, t_min
    being a multiple of dt, the nearest u*)."""
    if choice.rule != "longest":
        return None
    now = float(velocity[0]) if velocity is not None and np.isfinite(velocity[0]) else 0.0
    slow = ev.actions[:, 0] <= max(now, float(u_star[0]), 0.0) + 1e-9
    if slow[choice.k] or not slow.any():
        return None
    longest = slow & (ev.t_min >= ev.t_min[slow].max() - 1e-9)
    k = int(np.flatnonzero(longest)[np.argmin(ev.to_ref[longest])])
    return Choice(k, "longest", "no safe action: the longest-lasting one no faster than now or u*")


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
    clear = _touch_free(ev, _touch_m2(ev, ev.xy[:, ev.people_window], params, platform), params)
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


def _touch_m2(ev: Evaluation, xy: np.ndarray, params, platform) -> np.ndarray:
    """(A, K, T) squared Mahalanobis distances of the arcs ``xy`` (A, K, 2) over the people's
    window to each person's reach with FALLBACK_MARGIN instead of person_margin (no headway):
    below -2 ln p_th the arc touches that person."""
    return person_mahalanobis2(
        xy,
        ev.times[ev.people_window],
        ev.means,
        ev.covs,
        ev.radii + FALLBACK_MARGIN,
        platform.robot_radius,
        params.full_propagation,
    )


def _touch_free(ev: Evaluation, m2: np.ndarray, params) -> np.ndarray:
    """(A,) bool: the actions that keep the static margin and touch no one over the horizon."""
    return ~ev.bad_s.any(axis=1) & ~np.any(m2 < -2.0 * np.log(params.p_th), axis=(1, 2))


def hit_escape(ev: Evaluation, choice: Choice, pose, u_star, params, platform, velocity):
    """``hit_escape``: where no action keeps the margins (the longest-lasting one is chosen and
    no fallback before found one) and the people's predicted motion reaches the robot if it
    stands where it is, of the actions that keep the static margin and come within
    FALLBACK_MARGIN of no person over the horizon, no faster than the robot goes now or u*
    asks, the one with the most room: the largest least Mahalanobis distance to anyone.
    Standing still is no refuge from a person who does not see the robot."""
    if choice.rule != "longest" or len(ev.means) == 0:
        return None
    times = ev.times[ev.people_window]
    here = np.broadcast_to(np.asarray(pose[:2], float), (1, len(times), 2))
    stand = np.any(_touch_m2(ev, here, params, platform)[0] < -2.0 * np.log(params.p_th), axis=1)
    if not stand.any():
        return None
    m2 = _touch_m2(ev, ev.xy[:, ev.people_window], params, platform)
    clear = _touch_free(ev, m2, params)
    # No faster than the robot goes now or the follower asks: the arc with the most room is
    # most often the fastest, and a collision the prediction missed happens at its speed.
    now = float(velocity[0]) if velocity is not None and np.isfinite(velocity[0]) else 0.0
    clear &= ev.actions[:, 0] <= max(now, float(u_star[0]), 0.0) + 1e-9
    if not clear.any():
        return None
    # The most room, not the nearest u*: u* leads on into the people closing in.
    j = int(np.argmax(np.where(clear, m2.min(axis=(1, 2)), -np.inf)))
    return Choice(
        j,
        "fallback",
        f"standing here a person reaches the robot within {times[np.argmax(stand)]:.2f} s;"
        f" the action touching no one (within {FALLBACK_MARGIN:.2f} m) with the most room",
    )


#: The fallbacks after the paper's choice, in order: (GVOParams switch, function). Each may
#: replace the choice so far; the paper's stop rule is applied after them.
FALLBACKS = (
    ("turn_away", turn_away),
    ("longest_speed_cap", longest_speed_cap),
    ("brake_aware_fallback", brake_aware_fallback),
    ("contact_fallback", contact_fallback),
    ("hit_escape", hit_escape),
)
