"""KlancarFollower: closed-loop path following as a Drake system (paper eq. 2-6)."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, Context, DiscreteValues, LeafSystem

from drake_nav import schedule
from drake_nav.algorithms.klancar import STATUSES, follow_step
from drake_nav.messages import Path
from drake_nav.params import FollowerParams, PlatformParams

__all__ = ["KlancarFollower"]


# Discrete state: [v, w, e1, e2, e3, progress, cross_track, status code].
_V, _W, _E, _S, _CT, _STATUS = 0, 1, slice(2, 5), 5, 6, 7
_SIZE = 8


class KlancarFollower(LeafSystem):
    """Follows ``path`` with Klancar's controller (see :mod:`drake_nav.algorithms.klancar`).

    Periodic at the control rate (scan-synchronous, offset ``schedule.FOLLOWER``). The error is to
    the closest point of the path, the reference actions are taken ``lookahead`` ahead; the
    reference speed is the cruise speed limited by curvature (|w| <= w_max), v_max, a stop at
    the goal and the acceleration limits, so a path replaced mid-run changes the command by
    at most one control period of those limits. Within ``goal_tolerance`` of the path's end the
    command is zero and ``goal_reached`` is 1. A missing or failed path, or a NaN pose: zero
    command, with the status saying why.

    .. pydrake_system::

        name: KlancarFollower
        input_ports:
        - path
        - robot_pose
        output_ports:
        - reference_action
        - errors
        - progress
        - goal_reached
        - status

    ``reference_action`` ``[v (m/s), w (rad/s)]``; ``errors`` ``[e1 (m), e2 (m), e3 (rad)]``
    (eq. 2); ``progress`` ``[s (m), cross-track distance (m)]``; ``goal_reached`` ``[0 or 1]``;
    ``status`` ``[code]``, an index into ``drake_nav.algorithms.klancar.STATUSES``
    (following, goal_reached, no_path, invalid_pose).

    Args:
        params: xi, g (1/m^2), v_cruise (m/s), lookahead (m).
        platform: v_max (m/s), w_max (rad/s), a_max (m/s^2), alpha_max (rad/s^2).
        goal_tolerance: m, the scenario's one goal tolerance.
        period: s, the control period.
        offset: s.
    """

    def __init__(
        self,
        params: FollowerParams,
        platform: PlatformParams,
        *,
        goal_tolerance: float,
        period: float,
        offset: float = schedule.FOLLOWER,
    ):
        super().__init__()
        self._params, self._platform = params, platform
        self._tol, self._dt = goal_tolerance, period
        self.DeclareAbstractInputPort("path", AbstractValue.Make(Path.failed("none")))
        self.DeclareVectorInputPort("robot_pose", 3)
        x0 = np.zeros(_SIZE)
        x0[_STATUS] = STATUSES.index("no_path")
        self._state = self.DeclareDiscreteState(x0)
        self.DeclarePeriodicDiscreteUpdateEvent(period, offset, self._update)
        self.DeclareVectorOutputPort(
            "reference_action", 2, self._slice(slice(0, 2)), {self.xd_ticket()}
        )
        self.DeclareVectorOutputPort("errors", 3, self._slice(_E), {self.xd_ticket()})
        self.DeclareVectorOutputPort(
            "progress", 2, self._slice(slice(_S, _CT + 1)), {self.xd_ticket()}
        )
        self.DeclareVectorOutputPort(
            "goal_reached",
            1,
            lambda c, out: out.SetFromVector([float(c.get_discrete_state_vector()[_STATUS] == 1)]),
            {self.xd_ticket()},
        )
        self.DeclareVectorOutputPort(
            "status", 1, self._slice(slice(_STATUS, _STATUS + 1)), {self.xd_ticket()}
        )

    @staticmethod
    def _slice(sl: slice):
        def calc(context: Context, output: BasicVector) -> None:
            output.SetFromVector(context.get_discrete_state_vector().value()[sl])

        return calc

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        path: Path = self.GetInputPort("path").Eval(context)
        pose = self.GetInputPort("robot_pose").Eval(context)
        old = context.get_discrete_state_vector().value()
        out = follow_step(
            path,
            np.asarray(pose),
            old[_V],
            old[_W],
            self._params,
            self._platform,
            self._tol,
            self._dt,
        )
        new = np.zeros(_SIZE)
        new[_V], new[_W] = out.v, out.w
        new[_E] = out.errors
        new[_S], new[_CT] = out.progress, out.cross_track
        new[_STATUS] = STATUSES.index(out.status)
        discrete_state.set_value(new)
