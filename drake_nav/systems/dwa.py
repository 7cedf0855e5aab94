"""DWAPlanner: the dynamic window approach as a Drake system (the field's standard baseline)."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import Context, DiscreteValues, LeafSystem

from drake_nav import schedule
from drake_nav.algorithms.dwa import dwa_decide
from drake_nav.messages import Tracks
from drake_nav.params import DWAParams, PlatformParams

__all__ = ["DWAPlanner"]


class DWAPlanner(LeafSystem):
    """Chooses the command by the dynamic window approach (see :mod:`drake_nav.algorithms.dwa`).

    Periodic at the control rate, offset 5 ms after the scan (where the GVO runs in the other
    methods), on the same perception: this scan's static points and the confirmed tracks'
    predicted means. Zero command within ``goal_tolerance`` of the goal or on non-finite input.

    .. pydrake_system::

        name: DWAPlanner
        input_ports:
        - robot_pose
        - robot_velocity
        - static_points
        - tracks
        - goal
        output_ports:
        - command

    Args:
        params: DWAParams (weights, predict_time s, dt s, samples, clearance_cap m).
        platform: PlatformParams (limits, robot radius).
        goal_tolerance: m.
        period: s, the control period (the dynamic window's time).
        offset: s.
    """

    def __init__(
        self,
        params: DWAParams,
        platform: PlatformParams,
        *,
        goal_tolerance: float,
        period: float,
        offset: float = schedule.DWA,
    ):
        super().__init__()
        self._params, self._platform = params, platform
        self._tol, self._period = goal_tolerance, period
        self.DeclareVectorInputPort("robot_pose", 3)
        self.DeclareVectorInputPort("robot_velocity", 2)
        self.DeclareAbstractInputPort("static_points", AbstractValue.Make(np.zeros((0, 2))))
        self.DeclareAbstractInputPort("tracks", AbstractValue.Make(Tracks.empty()))
        self.DeclareVectorInputPort("goal", 2)
        state = self.DeclareDiscreteState(2)
        self.DeclarePeriodicDiscreteUpdateEvent(period, offset, self._update)
        self.DeclareStateOutputPort("command", state)

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        tracks: Tracks = self.GetInputPort("tracks").Eval(context)
        if context.get_time() - tracks.t > self._params.stale_after:  # no scans: stop
            discrete_state.set_value(np.zeros(2))
            return
        use = tracks.confirmed
        d = dwa_decide(
            self.GetInputPort("robot_pose").Eval(context),
            self.GetInputPort("robot_velocity").Eval(context),
            self.GetInputPort("goal").Eval(context),
            self.GetInputPort("static_points").Eval(context),
            tracks.means[use],
            tracks.radii[use],
            self._params,
            self._platform,
            self._period,
            self._tol,
        )
        discrete_state.set_value(d.command)
