"""GVOSelector: generalized velocity obstacles as a Drake system (paper Algorithm 3)."""

import dataclasses as dc

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import Context, LeafSystem, State

from drake_nav import schedule
from drake_nav.algorithms.gvo import gvo_decide
from drake_nav.algorithms.gvo_actions import derived_thresholds
from drake_nav.messages import Immutable, StaticMap, Tracks
from drake_nav.params import GVOParams, PlatformParams

__all__ = ["GVODiagnostics", "GVOSelector"]


@dc.dataclass(frozen=True)
class GVODiagnostics(Immutable):
    """What the last decision saw and chose (for logs and for drawing the fan of arcs).

    Attributes:
        mode: follow, avoid, stop or invalid.
        reason: why (for stop and invalid).
        accepted, rejected: numbers of actions.
        chosen_t_min: s, the chosen action's first violation time (the horizon if none).
        actions: (A, 2) the sampled actions; verdicts: (A,) bool accepted; t_min: (A,) s.
        t: s, the decision's time.
    """

    mode: str = "none"
    reason: str = ""
    accepted: int = 0
    rejected: int = 0
    chosen_t_min: float = 0.0
    actions: np.ndarray = dc.field(default_factory=lambda: np.zeros((0, 2)))
    verdicts: np.ndarray = dc.field(default_factory=lambda: np.zeros(0, bool))
    t_min: np.ndarray = dc.field(default_factory=lambda: np.zeros(0))
    t: float = -1.0

    def __post_init__(self) -> None:
        for name in ("actions", "verdicts", "t_min"):
            arr = np.array(getattr(self, name))
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)


class GVOSelector(LeafSystem):
    """Chooses the command among sampled (v, w) actions that avoid static points and people.

    Periodic at the control rate (offset ``schedule.GVO``, after the follower). Passes the
    follower's ``reference_action`` through when nothing is near (``follow``); otherwise picks
    the accepted action nearest it, or the one that stays free longest, or stops
    (see :mod:`drake_nav.algorithms.gvo`). Uses the confirmed tracks. A non-finite input stops
    the robot (mode ``invalid``, reason in the diagnostics); so do tracks older than
    ``stale_after`` (no scans: mode ``stop``, reason ``perception stale``) while
    ``params.stale_stop`` is on (beyond the paper; off, the last tracks are used).

    .. pydrake_system::

        name: GVOSelector
        input_ports:
        - reference_action
        - robot_pose
        - robot_velocity
        - static_points
        - tracks
        - static_map (optional)
        output_ports:
        - command
        - diagnostics

    ``command`` ``[v (m/s), w (rad/s)]``; ``diagnostics``: :class:`GVODiagnostics`.

    ``static_map`` (optional, the clusterer's): its occupied cells within ``dis_sta`` of the
    robot join this scan's static points, so that obstacles in the lidar's blind sector
    behind the robot (seen earlier, mapped) still reject the arcs that sweep into them, while
    ``params.static_map`` is on (beyond the paper, whose GVO uses the scan alone: a robot
    turning hard at speed hit a block it could no longer see).

    Args:
        params: GVOParams (thresholds in s and m; None derived from the platform).
        platform: PlatformParams.
        period: s, the control period.
        acceleration_window: s, limit the actions to what the acceleration limits reach in
            this time from the current velocity (None: the whole box, as the paper).
        cruise_speed: m/s, the follower's cruise speed where the reference action follows a
            planned path (None: no path); with ``params.path_static_range`` the static range
            shrinks to what it reaches in t_s_th.
        offset: s.
    """

    def __init__(
        self,
        params: GVOParams,
        platform: PlatformParams,
        *,
        period: float,
        acceleration_window: float | None = None,
        cruise_speed: float | None = None,
        offset: float = schedule.GVO,
    ):
        super().__init__()
        self._params, self._platform = params, platform
        self._window = acceleration_window
        self._cruise = cruise_speed
        self.DeclareVectorInputPort("reference_action", 2)
        self.DeclareVectorInputPort("robot_pose", 3)
        self.DeclareVectorInputPort("robot_velocity", 2)
        self.DeclareAbstractInputPort("static_points", AbstractValue.Make(np.zeros((0, 2))))
        self.DeclareAbstractInputPort("tracks", AbstractValue.Make(Tracks.empty()))
        empty_map = StaticMap(np.zeros(2), 1.0, np.zeros((1, 1)), t=-1.0)
        self.DeclareAbstractInputPort("static_map", AbstractValue.Make(empty_map))
        self._command = self.DeclareDiscreteState(2)
        self._diag = self.DeclareAbstractState(AbstractValue.Make(GVODiagnostics()))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, offset, self._update)
        self.DeclareStateOutputPort("command", self._command)
        self.DeclareStateOutputPort("diagnostics", self._diag)

    def _update(self, context: Context, state: State) -> None:
        u_star = self.GetInputPort("reference_action").Eval(context)
        pose = self.GetInputPort("robot_pose").Eval(context)
        vel = self.GetInputPort("robot_velocity").Eval(context)
        points = self.GetInputPort("static_points").Eval(context)
        tracks: Tracks = self.GetInputPort("tracks").Eval(context)
        age = context.get_time() - tracks.t
        if self._params.stale_stop and age > self._params.stale_after:  # blind: stop
            state.get_mutable_discrete_state(self._command).SetFromVector(np.zeros(2))
            state.get_mutable_abstract_state(int(self._diag)).set_value(
                GVODiagnostics(
                    "stop", f"perception stale: tracks {age:.2f} s old", t=context.get_time()
                )
            )
            return
        if (
            self._params.static_map
            and self.GetInputPort("static_map").HasValue(context)
            and np.all(np.isfinite(pose))
        ):
            static_map: StaticMap = self.GetInputPort("static_map").Eval(context)
            if static_map.t >= 0:
                cells = static_map.occupied_points()
                # (as far as any action may reach; the evaluation keeps what it needs)
                reach = derived_thresholds(
                    self._params, self._platform, self._cruise, self._platform.v_max
                ).dis_sta
                near = np.sum((cells - np.asarray(pose[:2])) ** 2, axis=1) <= reach**2
                points = np.vstack([np.asarray(points, float).reshape(-1, 2), cells[near]])
        use = tracks.confirmed
        d = gvo_decide(
            pose,
            u_star,
            points,
            tracks.means[use],
            tracks.covs[use],
            tracks.radii[use],
            self._params,
            self._platform,
            velocity=vel,
            acceleration_window=self._window,
            track_moving=tracks.moving[use],
            cruise_speed=self._cruise,
        )
        state.get_mutable_discrete_state(self._command).SetFromVector(d.command)
        state.get_mutable_abstract_state(int(self._diag)).set_value(
            GVODiagnostics(
                d.mode,
                d.reason,
                int(d.accepted.sum()),
                int((~d.accepted).sum()),
                float(d.chosen_t_min),
                d.actions,
                d.accepted,
                d.t_min,
                context.get_time(),
            )
        )
