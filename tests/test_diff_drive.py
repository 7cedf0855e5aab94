"""DiffDriveController: saturation and the wheel-speed map (FixValue -> Eval)."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from drake_nav.params import PlatformParams
from drake_nav.systems.diff_drive import DiffDriveController

R, L = 0.035, 0.23  # the wheel radius and separation (m)


def wheel_state(dut, v, w):
    context = dut.CreateDefaultContext()
    dut.GetInputPort("command").FixValue(context, [v, w])
    return dut.GetOutputPort("wheel_desired_state").Eval(context)


@pytest.mark.parametrize(
    "v,w,expected_v,expected_w",
    [
        (1.0, 0.0, 1.0, 0.0),
        (0.5, 1.0, 0.5, 1.0),
        (5.0, 0.0, 1.6, 0.0),  # v_max
        (-1.0, 0.0, 0.0, 0.0),  # v_min = 0
        (0.0, -10.0, 0.0, -np.pi),  # w_max
    ],
)
def test_saturated_wheel_speeds(v, w, expected_v, expected_w):
    dut = DiffDriveController(
        PlatformParams(), ["left_wheel_joint", "right_wheel_joint"], limit_acceleration=False
    )
    q_l, q_r, w_l, w_r = wheel_state(dut, v, w)
    assert (q_l, q_r) == (0.0, 0.0)
    assert w_l == pytest.approx((expected_v - expected_w * L / 2) / R)
    assert w_r == pytest.approx((expected_v + expected_w * L / 2) / R)


def test_actuator_order_is_respected():
    dut = DiffDriveController(
        PlatformParams(), ["right_wheel_joint", "left_wheel_joint"], limit_acceleration=False
    )
    _, _, first, second = wheel_state(dut, 0.0, 1.0)
    assert first == pytest.approx(L / 2 / R)  # right wheel forward when turning left
    assert second == pytest.approx(-L / 2 / R)


def test_bad_actuator_names_are_rejected():
    with pytest.raises(ValueError, match="neither a left nor a right wheel"):
        DiffDriveController(PlatformParams(), ["front_joint", "left_wheel_joint"])
    with pytest.raises(ValueError, match="need one left, one right"):
        DiffDriveController(PlatformParams(), ["left_a", "left_b"])


def limited_commands(command, duration=1.0, platform=None):
    builder = DiagramBuilder()
    dut = builder.AddSystem(
        DiffDriveController(platform or PlatformParams(), ["left_wheel", "right_wheel"])
    )
    src = builder.AddSystem(ConstantVectorSource(np.asarray(command, float)))
    builder.Connect(src.get_output_port(), dut.GetInputPort("command"))
    log = LogVectorOutput(dut.GetOutputPort("applied_command"), builder, 0.02)
    diagram = builder.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(duration)
    data = log.FindLog(sim.get_context())
    return data.sample_times(), data.data().T


def test_acceleration_limiter_ramps_at_the_limits():
    t, cmd = limited_commands([1.0, 2.0])
    # a_max 2 m/s^2 and alpha_max 6 rad/s^2 at 50 Hz: steps of 0.04 and 0.12 per tick.
    np.testing.assert_allclose(cmd[1], [0.04, 0.12])
    # The sample at t is the value held just before t: it reaches v = 1 after 1 / a_max.
    reach_v = t[np.argmax(cmd[:, 0] >= 1.0 - 1e-12)]
    reach_w = t[np.argmax(cmd[:, 1] >= 2.0 - 1e-12)]
    assert reach_v == pytest.approx(1.0 / 2.0, abs=1e-9)
    assert reach_w == pytest.approx(2.0 / 6.0, abs=0.021)
    np.testing.assert_allclose(cmd[-1], [1.0, 2.0])


def test_non_finite_command_stops_the_robot():
    _, cmd = limited_commands([np.nan, 1.0], duration=0.2)
    np.testing.assert_array_equal(cmd[-1], [0.0, 0.0])
