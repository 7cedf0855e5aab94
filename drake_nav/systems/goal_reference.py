"""GoalReference: a reference action straight at the goal (the paper's GVO-only baseline)."""

import numpy as np
from pydrake.systems.framework import Context, DiscreteValues, LeafSystem

from drake_nav import schedule
from drake_nav.algorithms.kinematics import wrap_angle
from drake_nav.params import FollowerParams, PlatformParams

__all__ = ["GoalReference", "goal_reference_action"]

HEADING_GAIN = 2.0  # 1/s, w = gain x heading error


def goal_reference_action(
    pose: np.ndarray,
    goal: np.ndarray,
    v_cruise: float,
    platform: PlatformParams,
    goal_tolerance: float,
) -> np.ndarray:
    """[v, w] toward the goal: turn at HEADING_GAIN x the heading error (saturated), drive at
    v_cruise x cos(error) (none when facing away), slow for the stop, zero within tolerance."""
    if not (np.all(np.isfinite(pose)) and np.all(np.isfinite(goal))):
        return np.zeros(2)
    d = np.asarray(goal, float) - pose[:2]
    dist = float(np.hypot(*d))
    if dist <= goal_tolerance:
        return np.zeros(2)
    err = float(wrap_angle(np.arctan2(d[1], d[0]) - pose[2]))
    w = float(np.clip(HEADING_GAIN * err, -platform.w_max, platform.w_max))
    v = min(v_cruise, platform.v_max, np.sqrt(platform.a_max * dist)) * max(np.cos(err), 0.0)
    return np.array([v, w])


class GoalReference(LeafSystem):
    """Periodic (offset 4 ms after the scan, like the follower): the action toward the goal.

    .. pydrake_system::

        name: GoalReference
        input_ports:
        - robot_pose
        - goal
        output_ports:
        - reference_action

    Args:
        follower: its v_cruise (m/s) is the cruise speed.
        platform: limits.
        goal_tolerance: m.
        period: s.
        offset: s.
    """

    def __init__(
        self,
        follower: FollowerParams,
        platform: PlatformParams,
        *,
        goal_tolerance: float,
        period: float,
        offset: float = schedule.GOAL_REFERENCE,
    ):
        super().__init__()
        self._v, self._platform, self._tol = follower.v_cruise, platform, goal_tolerance
        self.DeclareVectorInputPort("robot_pose", 3)
        self.DeclareVectorInputPort("goal", 2)
        state = self.DeclareDiscreteState(2)
        self.DeclarePeriodicDiscreteUpdateEvent(period, offset, self._update)
        self.DeclareStateOutputPort("reference_action", state)

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        pose = self.GetInputPort("robot_pose").Eval(context)
        goal = self.GetInputPort("goal").Eval(context)
        discrete_state.set_value(
            goal_reference_action(pose, goal, self._v, self._platform, self._tol)
        )
