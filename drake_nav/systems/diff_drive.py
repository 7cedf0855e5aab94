"""DiffDriveController: a `[v, w]` command to the Turtlebot's wheel servos' desired state."""

import numpy as np
from pydrake.systems.framework import (
    Context,
    Diagram,
    DiagramBuilder,
    DiscreteValues,
    LeafSystem,
)
from pydrake.systems.primitives import MatrixGain, Saturation

from drake_nav import schedule
from drake_nav.params import PlatformParams

__all__ = ["AccelerationLimiter", "DiffDriveController", "wheel_speed_matrix"]


def wheel_speed_matrix(platform: PlatformParams) -> np.ndarray:
    """(2, 2) map from ``[v, w]`` to wheel rates ``[w_left, w_right]`` (rad/s).

    w_left = (v - w L / 2) / r, w_right = (v + w L / 2) / r, with L the wheel separation and r
    the wheel radius (the inverse of the unicycle kinematics, paper eq. 1).
    """
    r, half = platform.wheel_radius, platform.wheel_separation / 2
    return np.array([[1.0 / r, -half / r], [1.0 / r, half / r]])


class AccelerationLimiter(LeafSystem):
    """Rate-limits ``[v, w]`` to the platform's acceleration limits, at a fixed rate.

    At each tick (period 1 / rate_hz) the output moves toward the input by at most
    ``a_max / rate_hz`` in v and ``alpha_max / rate_hz`` in w. A non-finite input is treated as
    a stop command (``[0, 0]``). The output is the state: no Python runs between ticks.

    .. pydrake_system::

        name: AccelerationLimiter
        input_ports:
        - command
        output_ports:
        - limited_command

    Args:
        platform: the limits a_max (m/s^2) and alpha_max (rad/s^2).
        rate_hz: Hz, tick rate (> 0).
    """

    def __init__(self, platform: PlatformParams, rate_hz: float = 50.0):
        super().__init__()
        if not (np.isfinite(rate_hz) and rate_hz > 0):
            raise ValueError(f"rate_hz = {rate_hz!r}: must be a finite number > 0")
        self._step = np.array([platform.a_max, platform.alpha_max]) / rate_hz
        self.DeclareVectorInputPort("command", 2)
        state = self.DeclareDiscreteState(2)
        self.DeclarePeriodicDiscreteUpdateEvent(1.0 / rate_hz, schedule.DIFF_DRIVE, self._update)
        self.DeclareStateOutputPort("limited_command", state)

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        target = self.GetInputPort("command").Eval(context)
        if not np.all(np.isfinite(target)):
            target = np.zeros(2)
        current = context.get_discrete_state_vector().value()
        step = np.clip(target - current, -self._step, self._step)
        discrete_state.set_value(current + step)


class DiffDriveController(Diagram):
    """Saturates a ``[v, w]`` command to the platform and turns it into wheel desired states.

    v is saturated to ``[v_min, v_max]`` (v_min = 0 by default: the lidar is blind behind) and
    w to ``[-w_max, w_max]``; optionally the result is rate-limited to the acceleration limits
    (:class:`AccelerationLimiter`, on by default: a step in wheel speed would spin the wheels on
    the floor); then a gain maps it to the wheel servos' desired state ``[q_d, v_d]`` in actuator
    order (``q_d`` = 0: the servos have p = 0). Saturation and gain are Drake's C++ primitives, so
    no Python runs per plant step; the limiter runs at its own rate.

    .. pydrake_system::

        name: DiffDriveController
        input_ports:
        - command
        output_ports:
        - wheel_desired_state
        - applied_command

    ``applied_command`` is the saturated (and limited) ``[v, w]`` the wheels are sent.

    Args:
        platform: limits (m/s, rad/s, m/s^2, rad/s^2) and wheel geometry (m).
        actuator_order: the wheel actuator names in actuator order, each "left..." or
            "right...".
        limit_acceleration: rate-limit to a_max and alpha_max.
        limiter_rate_hz: Hz, the limiter's tick rate.
    """

    def __init__(
        self,
        platform: PlatformParams,
        actuator_order: list[str],
        *,
        limit_acceleration: bool = True,
        limiter_rate_hz: float = 50.0,
    ):
        super().__init__()
        rows = []
        for name in actuator_order:
            side = name.split("_")[0]
            if side not in ("left", "right"):
                raise ValueError(f"actuator_order: {name!r} is neither a left nor a right wheel")
            rows.append(0 if side == "left" else 1)
        if sorted(rows) != [0, 1]:
            raise ValueError(f"actuator_order = {actuator_order!r}: need one left, one right")
        speeds = wheel_speed_matrix(platform)[rows]
        gain = np.vstack([np.zeros((2, 2)), speeds])

        builder = DiagramBuilder()
        sat = builder.AddNamedSystem(
            "saturation",
            Saturation(
                min_value=np.array([platform.v_min, -platform.w_max]),
                max_value=np.array([platform.v_max, platform.w_max]),
            ),
        )
        builder.ExportInput(sat.get_input_port(), "command")
        last = sat.get_output_port()
        if limit_acceleration:
            limiter = builder.AddNamedSystem(
                "acceleration_limiter", AccelerationLimiter(platform, limiter_rate_hz)
            )
            builder.Connect(last, limiter.get_input_port())
            last = limiter.get_output_port()
        to_wheels = builder.AddNamedSystem("wheel_gain", MatrixGain(gain))
        builder.Connect(last, to_wheels.get_input_port())
        builder.ExportOutput(to_wheels.get_output_port(), "wheel_desired_state")
        builder.ExportOutput(last, "applied_command")
        builder.BuildInto(self)
        self.set_name("diff_drive_controller")
