"""EpisodeMonitor: outcome and metrics of an episode, from ground truth only."""

import math

import numpy as np
from pydrake.systems.framework import Context, DiscreteValues, EventStatus, LeafSystem

from drake_nav import schedule
from drake_nav.metrics import EPISODE_OUTCOMES
from drake_nav.scenario import Scenario, StaticFootprints

__all__ = ["OUTCOMES", "EpisodeMonitor"]

#: Outcome codes (index) of the monitor's state.
OUTCOMES = ("running", *EPISODE_OUTCOMES)

PERSONAL_SPACE = 0.45  # m, surface to surface
DANGER_DISTANCE = 0.2  # m, surface to surface (as CrowdNav counts it)

# State layout.
(
    _OUT,
    _T_OUT,
    _MIN_PED,
    _MIN_STATIC,
    _PERSONAL,
    _DANGER,
    _STEPS,
    _LENGTH,
    _LX,
    _LY,
    _IMPACT,
    _T_GOAL,
    _SUM_DW,
    _LAST_W,
    _SIZE,
) = range(15)
_BIG = 1e9


class EpisodeMonitor(LeafSystem):
    """Judges an episode from the true robot and pedestrian states (periodic, ~100 Hz).

    Distances are analytic (the scenario's walls, boxes and cylinders; pedestrians as
    cylinders), so filtered contacts do not hide anything. Outcome: ``success`` when the robot
    centre is within ``goal_tolerance`` of the goal before ``time_limit`` without a collision,
    ``collision`` when the robot's footprint (radius ``robot_radius``) touches a static obstacle
    or a person, ``timeout`` at ``time_limit``; the goal is the one in force (the scenario's
    ``faults.goal_changes``) and fault boxes count from their time. Once decided the outcome
    is frozen and the update returns ``EventStatus.ReachedTermination``, which ends
    ``Simulator.AdvanceTo`` there.

    .. pydrake_system::

        name: EpisodeMonitor
        input_ports:
        - robot_state
        - pedestrian_states
        output_ports:
        - metrics

    ``metrics``: the state vector (see ``metrics_from_state``).

    Args:
        scenario: the scenario (geometry, goal, tolerance, time limit, radii).
        period: s, the monitor's period.
    """

    def __init__(self, scenario: Scenario, period: float):
        super().__init__()
        self._scenario = scenario
        self._footprints = StaticFootprints(scenario)
        self._period = period
        self._radius = scenario.params.platform.robot_radius
        self._goal_tolerance = scenario.robot.goal_tolerance
        self._ped_radii = [float(p.radius) for p in scenario.pedestrians]
        self._robot_port = self.DeclareVectorInputPort("robot_state", 5)
        self._peds_port = self.DeclareVectorInputPort(
            "pedestrian_states", 4 * len(scenario.pedestrians)
        )
        x0 = np.zeros(_SIZE)
        x0[_MIN_PED] = x0[_MIN_STATIC] = _BIG
        x0[_LX], x0[_LY] = scenario.robot.start[:2]
        x0[_IMPACT] = x0[_T_GOAL] = -1.0
        self._state = self.DeclareDiscreteState(x0)
        self.DeclarePeriodicDiscreteUpdateEvent(period, schedule.MONITOR, self._update)
        self.DeclareStateOutputPort("metrics", self._state)

    def _update(self, context: Context, discrete_state: DiscreteValues) -> EventStatus:
        # Python floats throughout (a few dozen scalar operations at 100 Hz, where numpy's
        # per-call overhead on arrays of two numbers would cost more than the arithmetic).
        x = context.get_discrete_state_vector().value().tolist()
        if x[_OUT] != 0:
            return EventStatus.ReachedTermination(self, OUTCOMES[int(x[_OUT])])
        t = context.get_time()
        robot = self._robot_port.Eval(context).tolist()
        px, py = robot[0], robot[1]
        static = self._footprints.distance_at(px, py, t) - self._radius
        x[_MIN_STATIC] = min(x[_MIN_STATIC], static)
        gap = math.inf
        if self._ped_radii:
            peds = self._peds_port.Eval(context).tolist()
            for k, r in enumerate(self._ped_radii):
                dx, dy = peds[4 * k] - px, peds[4 * k + 1] - py
                gap = min(gap, math.sqrt(dx * dx + dy * dy) - self._radius - r)
            x[_MIN_PED] = min(x[_MIN_PED], gap)
            if gap < PERSONAL_SPACE:
                x[_PERSONAL] += self._period
            if gap < DANGER_DISTANCE:
                x[_DANGER] += 1
        x[_STEPS] += 1
        x[_LENGTH] += float(np.hypot(px - x[_LX], py - x[_LY]))
        x[_LX], x[_LY] = px, py
        if x[_STEPS] > 1:
            x[_SUM_DW] += abs(robot[4] - x[_LAST_W]) / self._period
        x[_LAST_W] = robot[4]
        goal = self._scenario.goal_at(t)
        if static <= 0.0 or gap <= 0.0:
            x[_OUT], x[_T_OUT] = OUTCOMES.index("collision"), t
            x[_IMPACT] = abs(robot[3])
        elif np.linalg.norm([px - goal[0], py - goal[1]]) <= self._goal_tolerance:
            x[_OUT], x[_T_OUT], x[_T_GOAL] = OUTCOMES.index("success"), t, t
        elif t >= self._scenario.time_limit:
            x[_OUT], x[_T_OUT] = OUTCOMES.index("timeout"), t
        discrete_state.set_value(x)
        if x[_OUT] != 0:  # decided: the simulation stops here
            return EventStatus.ReachedTermination(self, OUTCOMES[int(x[_OUT])])
        return EventStatus.Succeeded()


def metrics_from_state(x: np.ndarray) -> dict:
    """The monitor's state as named metrics (surface-to-surface distances in m)."""
    steps = max(x[_STEPS], 1.0)
    return {
        "outcome": OUTCOMES[int(x[_OUT])],
        "outcome_time": float(x[_T_OUT]),
        "time_to_goal": float(x[_T_GOAL]) if x[_T_GOAL] >= 0 else None,
        "path_length": float(x[_LENGTH]),
        "min_pedestrian_distance": float(x[_MIN_PED]) if x[_MIN_PED] < _BIG / 2 else None,
        "min_static_clearance": float(x[_MIN_STATIC]) if x[_MIN_STATIC] < _BIG / 2 else None,
        "personal_space_time": float(x[_PERSONAL]),
        "danger_rate": float(x[_DANGER] / steps),
        "impact_speed": float(x[_IMPACT]) if x[_IMPACT] >= 0 else None,
        "mean_abs_dw_dt": float(x[_SUM_DW] / max(steps - 1, 1.0)),
    }
