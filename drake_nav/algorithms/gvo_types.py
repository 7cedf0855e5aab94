"""What one GVO decision computes and returns: t_min per action (:func:`first_violation`), the
evaluation of every action, the choice, and the decision.
"""

import dataclasses as dc

import numpy as np

from drake_nav.algorithms.gvo_actions import Thresholds

__all__ = ["Choice", "Evaluation", "GVODecision", "first_violation"]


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
