"""Odometry: the robot's pose and velocity estimate, the only pose navigation sees."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import Context, DiscreteValues, LeafSystem

from drake_nav import schedule
from drake_nav.algorithms.kinematics import wrap_angle
from drake_nav.params import OdometryParams
from drake_nav.seeding import rng_for
from drake_nav.systems.truth import planar_state

__all__ = ["Odometry"]

# Layout of the internal discrete state group.
_DRIFT = slice(0, 3)  # accumulated drift [dx, dy, dyaw]
_LAST = slice(3, 5)  # true [x, y] at the previous tick (distance travelled)
_TICK = 5  # tick counter (seeds each tick's draws)
_SIZE = 6


class Odometry(LeafSystem):
    """Publishes ``robot_pose`` ``[x, y, yaw]`` and ``robot_velocity`` ``[v, w]`` periodically.

    At each tick (``rate_hz``, offset 0, so that perception at later offsets of the same instant
    reads the fresh value) it samples the plant's true state and adds, when enabled:

    - white Gaussian noise: ``position_noise_std`` (m) on x and y, ``yaw_noise_std`` (rad) on
      yaw, ``velocity_noise_std`` on v (m/s) and w (rad/s);
    - drift: a random walk whose standard deviation grows as ``position_drift * sqrt(d)`` on x
      and y and ``yaw_drift * sqrt(d)`` on yaw, d the distance travelled (m); so the units are
      m/sqrt(m) and rad/sqrt(m).

    Draws come from ``rng_for(seed, "odometry", tick)``: the same seed gives the same noise.
    The outputs are the state: computed once per tick, never per plant step.

    .. pydrake_system::

        name: Odometry
        input_ports:
        - body_poses
        - body_spatial_velocities
        output_ports:
        - robot_pose
        - robot_velocity

    Args:
        body_index: the robot base body's index in the plant.
        params: rate (Hz) and noise/drift settings (see above).
        initial_pose: ``[x, y, yaw]`` published before the first tick (m, m, rad).
        seed: episode seed (>= 0).
    """

    def __init__(
        self,
        body_index: BodyIndex,
        params: OdometryParams,
        *,
        initial_pose: np.ndarray,
        seed: int = 0,
    ):
        super().__init__()
        if seed < 0:
            raise ValueError(f"seed = {seed!r}: must be >= 0")
        self._index = int(body_index)
        self._params = params
        self._seed = int(seed)
        self._noisy = any(
            v > 0
            for v in (
                params.position_noise_std,
                params.yaw_noise_std,
                params.velocity_noise_std,
                params.position_drift,
                params.yaw_drift,
            )
        )
        self.DeclareAbstractInputPort("body_poses", AbstractValue.Make([RigidTransform()]))
        self.DeclareAbstractInputPort(
            "body_spatial_velocities", AbstractValue.Make([SpatialVelocity()])
        )
        initial_pose = np.asarray(initial_pose, float)
        internal = np.zeros(_SIZE)
        internal[_LAST] = initial_pose[:2]
        self._pose = self.DeclareDiscreteState(initial_pose)
        self._velocity = self.DeclareDiscreteState(2)
        self._internal = self.DeclareDiscreteState(internal)
        self.DeclarePeriodicDiscreteUpdateEvent(
            1.0 / params.rate_hz, schedule.ODOMETRY, self._update
        )
        self.DeclareStateOutputPort("robot_pose", self._pose)
        self.DeclareStateOutputPort("robot_velocity", self._velocity)

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        X = self.GetInputPort("body_poses").Eval(context)[self._index]
        V = self.GetInputPort("body_spatial_velocities").Eval(context)[self._index]
        true = planar_state(X, V)
        old = context.get_discrete_state(self._internal).value()
        new = old.copy()
        tick = int(old[_TICK])
        pose, vel = true[:3].copy(), true[3:].copy()
        if self._noisy:
            p = self._params
            rng = rng_for(self._seed, "odometry", tick)
            z = rng.standard_normal(8)
            d = float(np.hypot(*(true[:2] - old[_LAST])))
            drift = old[_DRIFT] + np.sqrt(d) * np.array(
                [p.position_drift * z[0], p.position_drift * z[1], p.yaw_drift * z[2]]
            )
            new[_DRIFT] = drift
            pose += drift
            pose += (
                np.array([p.position_noise_std, p.position_noise_std, p.yaw_noise_std]) * z[3:6]
            )
            vel += p.velocity_noise_std * z[6:8]
        pose[2] = wrap_angle(pose[2])
        new[_LAST] = true[:2]
        new[_TICK] = tick + 1
        discrete_state.set_value(self._pose, pose)
        discrete_state.set_value(self._velocity, vel)
        discrete_state.set_value(self._internal, new)
