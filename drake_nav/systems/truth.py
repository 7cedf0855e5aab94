"""Ground truth of the robot's planar state, for evaluation only."""

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import BasicVector, Context, LeafSystem

__all__ = ["RobotTruth", "planar_state"]


def planar_state(X_WB: RigidTransform, V_WB: SpatialVelocity) -> np.ndarray:
    """``[x, y, yaw, v, w]`` of a ground robot: position, heading, forward speed, yaw rate.

    v is the component of the body origin's velocity along the body's x axis (m/s), w the z
    component of its angular velocity in the world (rad/s).
    """
    R = X_WB.rotation().matrix()
    p = X_WB.translation()
    yaw = math.atan2(R[1, 0], R[0, 0])
    v = float(np.dot(V_WB.translational(), R[:, 0]))
    return np.array([p[0], p[1], yaw, v, V_WB.rotational()[2]])


class RobotTruth(LeafSystem):
    """The robot's true planar state from the plant's body poses and velocities.

    Evaluation only: navigation systems read ``robot_pose`` from Odometry instead. The output
    is computed only when evaluated (e.g. by a logger's publish event), never per plant step
    unless something asks for it then.

    .. pydrake_system::

        name: RobotTruth
        input_ports:
        - body_poses
        - body_spatial_velocities
        output_ports:
        - robot_state

    ``robot_state`` is ``[x (m), y (m), yaw (rad), v (m/s), w (rad/s)]``.

    Args:
        body_index: the index of the robot's base body in the plant.
    """

    def __init__(self, body_index: BodyIndex):
        super().__init__()
        self._index = int(body_index)
        self.DeclareAbstractInputPort("body_poses", AbstractValue.Make([RigidTransform()]))
        self.DeclareAbstractInputPort(
            "body_spatial_velocities", AbstractValue.Make([SpatialVelocity()])
        )
        self.DeclareVectorOutputPort("robot_state", 5, self._calc)

    def _calc(self, context: Context, output: BasicVector) -> None:
        X = self.GetInputPort("body_poses").Eval(context)[self._index]
        V = self.GetInputPort("body_spatial_velocities").Eval(context)[self._index]
        output.set_value(planar_state(X, V))
