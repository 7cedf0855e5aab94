"""CrowdSimulator: reactive pedestrians (ORCA or social force) as a Drake system."""

import numpy as np
from pydrake.systems.framework import BasicVector, Context, DiscreteValues, LeafSystem

from drake_nav import schedule
from drake_nav.algorithms.crowd import (
    Agenda,
    OrcaCrowd,
    OrcaParams,
    SocialForceParams,
    advance_agenda,
    preferred_velocities,
    social_force_accelerations,
    social_force_step,
)

__all__ = ["CrowdSimulator"]


class CrowdSimulator(LeafSystem):
    """Each reactive person's desired state, from every person's and the robot's true state.

    Periodic at ``rate_hz``: the people's agenda (:func:`advance_agenda`: wait, head for the
    waypoints in order, pause where the route pauses, stand at the last), their preferred
    velocities toward the current waypoint, then the person's model: ``orca`` (RVO2 through
    ``pyrvo``, every person an agent, the robot one too where ``robot_visible``) or
    ``social_force`` (Helbing & Molnar 1995, integrated over the period). The scripted people
    are avoided, not moved (their rows are ignored). The output ``desired_velocities`` sets
    each reactive person's body's velocity servo (the world feeds the body's own position back
    as its desired position, so that only the velocity is tracked).

    .. pydrake_system::

        name: CrowdSimulator
        input_ports:
        - pedestrian_states
        - robot_state
        output_ports:
        - desired_velocities

    ``pedestrian_states``: ``[x, y, vx, vy]`` per person (m, m/s; the world's truth);
    ``robot_state``: ``[x, y, yaw, v, w]``; ``desired_velocities``: ``[vx, vy]`` per person
    (m/s; the scripted people's rows are zero and not connected).

    State (discrete): the desired velocities, each person's current waypoint index and the
    time their pause ends (-1e9: none).

    Args:
        agenda: the people's waypoints, pauses, speeds (m/s) and start times (s).
        radii: (P,) m, the people's radii.
        models: (P,) each person's model: ``scripted``, ``orca`` or ``social_force``.
        polygons: the static obstacles, counterclockwise polygons (m).
        robot_radius: m.
        robot_visible: the reactive people avoid the robot.
        rate_hz: Hz, the update rate.
        orca: OrcaParams; social_force: SocialForceParams.
    """

    def __init__(
        self,
        agenda: Agenda,
        *,
        radii: np.ndarray,
        models,
        polygons: list,
        robot_radius: float,
        robot_visible: bool,
        rate_hz: float,
        orca: OrcaParams | None = None,
        social_force: SocialForceParams | None = None,
    ):
        super().__init__()
        orca = orca or OrcaParams()
        social_force = social_force or SocialForceParams()
        n = len(radii)
        self._agenda, self._models = agenda, np.asarray(models)
        if self._models.shape != (n,):
            raise ValueError(f"models: {len(models)} entries for {n} people")
        self._radii = np.asarray(radii, float)
        self._polygons, self._visible = polygons, bool(robot_visible)
        self._robot_radius = float(robot_radius)
        self._period = 1.0 / float(rate_hz)
        self._sf = social_force
        self._sf_mask = self._models == "social_force"
        self._orca_mask = self._models == "orca"
        # RVO2 holds the obstacles; each step sets every agent from the inputs (no state).
        self._orca = None
        if self._orca_mask.any():
            self._orca = OrcaCrowd(
                self._radii,
                agenda.speeds,
                polygons,
                self._period,
                orca,
                robot_radius if robot_visible else None,
            )
        self._n = n
        self.DeclareVectorInputPort("pedestrian_states", 4 * n)
        self.DeclareVectorInputPort("robot_state", 5)
        self._desired = self.DeclareDiscreteState(BasicVector(np.zeros(2 * n)))
        self._target = self.DeclareDiscreteState(np.zeros(n))
        self._wait = self.DeclareDiscreteState(np.full(n, -1e9))
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, schedule.CROWD, self._update)
        self.DeclareStateOutputPort("desired_velocities", self._desired)

    def _update(self, context: Context, discrete: DiscreteValues) -> None:
        t = context.get_time()
        states = self.GetInputPort("pedestrian_states").Eval(context).reshape(self._n, 4)
        robot = self.GetInputPort("robot_state").Eval(context)
        pos, vel = states[:, :2], states[:, 2:]
        target = context.get_discrete_state(self._target).get_value().astype(int)
        wait = context.get_discrete_state(self._wait).get_value().copy()
        wait = np.where(wait <= -1e8, -np.inf, wait)
        target, wait = advance_agenda(self._agenda, t, pos, target, wait)
        preferred = preferred_velocities(self._agenda, t, pos, target, wait)
        new_v = vel.copy()
        robot_p = np.asarray(robot[:2], float)
        robot_v = float(robot[3]) * np.array([np.cos(robot[2]), np.sin(robot[2])])
        if self._orca is not None:
            # The people who are not ORCA's keep their own velocity as their preference.
            pref = np.where(self._orca_mask[:, None], preferred, vel)
            v_orca = self._orca.velocities(
                pos,
                vel,
                pref,
                robot_p if self._visible else None,
                robot_v if self._visible else None,
            )
            new_v[self._orca_mask] = v_orca[self._orca_mask]
        if self._sf_mask.any():
            others, other_v, other_r = pos, vel, self._radii
            if self._visible:
                others = np.vstack([pos, robot_p])
                other_v = np.vstack([vel, robot_v])
                other_r = np.append(self._radii, self._robot_radius)
            idx = np.flatnonzero(self._sf_mask)
            acc = social_force_accelerations(
                pos[idx],
                vel[idx],
                preferred[idx],
                self._radii[idx],
                others,
                other_v,
                other_r,
                self._polygons,
                self._sf,
                self_index=idx,
            )
            caps = self._sf.max_speed_factor * self._agenda.speeds[idx]
            _, v_sf = social_force_step(pos[idx], vel[idx], acc, self._period, caps)
            new_v[idx] = v_sf
        reactive = self._orca_mask | self._sf_mask
        desired = np.where(reactive[:, None], new_v, 0.0)
        discrete.get_mutable_vector(self._desired).SetFromVector(desired.ravel())
        discrete.get_mutable_vector(self._target).SetFromVector(target.astype(float))
        wait = np.where(np.isfinite(wait), wait, -1e9)
        discrete.get_mutable_vector(self._wait).SetFromVector(wait)
