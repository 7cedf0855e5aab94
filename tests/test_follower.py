"""KlancarFollower (paper eq. 1-6): closed loop with the unicycle model and in the plant."""

import dataclasses as dc

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from scipy import interpolate

from drake_nav import scenario_from_string
from drake_nav.algorithms.kinematics import arc_poses
from drake_nav.algorithms.klancar import STATUSES, follow_step, klancar_gains, tracking_errors
from drake_nav.messages import Path
from drake_nav.params import FollowerParams, PlatformParams
from drake_nav.systems.follower import KlancarFollower

DT = 1.0 / 15.0
FP, PL = FollowerParams(), PlatformParams()
TOL = 0.25


def spline_path(points, spacing=0.05):
    pts = np.asarray(points, float)
    tck, _ = interpolate.splprep([pts[:, 0], pts[:, 1]], s=0, k=min(3, len(pts) - 1))
    u = np.linspace(0, 1, 20000)
    x, y = interpolate.splev(u, tck)
    sd = np.concatenate([[0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    s = np.arange(0, sd[-1], spacing)
    uu = np.interp(s, sd, u)
    x, y = interpolate.splev(uu, tck)
    dx, dy = interpolate.splev(uu, tck, der=1)
    ddx, ddy = interpolate.splev(uu, tck, der=2)
    k = (dx * ddy - dy * ddx) / np.hypot(dx, dy) ** 3
    return Path(np.asarray(x), np.asarray(y), np.arctan2(dy, dx), k, s)


def straight(length=8.0):
    s = np.arange(0, length + 1e-9, 0.05)
    return Path(s, 0 * s, 0 * s, 0 * s, s)


def arc(radius=1.0, angle=1.5 * np.pi):
    s = np.arange(0, radius * angle + 1e-9, 0.05)
    a = s / radius
    return Path(radius * np.sin(a), radius * (1 - np.cos(a)), a, np.full_like(s, 1 / radius), s)


def s_shape():
    t = np.linspace(0, 1, 200)
    return spline_path(np.column_stack([8 * t, np.sin(2 * np.pi * t)]))


def closed_loop(path, pose0, params=FP, duration=40.0):
    """The unicycle (paper eq. 1, integrated exactly between 15 Hz control ticks)."""
    pose = np.array(pose0, float)
    v = w = 0.0
    rows = []
    for k in range(int(duration / DT)):
        out = follow_step(path, pose, v, w, params, PL, TOL, DT)
        v, w = out.v, out.w
        rows.append((k * DT, *pose, v, w, out.cross_track, out.status))
        pose = arc_poses(pose, v, w, DT)
        if out.status == "goal_reached":
            break
    t, x, y, yaw, vv, ww, ct = (np.array([r[i] for r in rows]) for i in range(7))
    return dict(t=t, x=x, y=y, yaw=yaw, v=vv, w=ww, ct=ct, status=rows[-1][-1])


def true_cross_track(path, x, y):
    """Distance to the path polyline, computed here (not by the code under test)."""
    px, py = path.x, path.y
    out = []
    for xi, yi in zip(x, y, strict=True):
        out.append(np.min(np.hypot(px - xi, py - yi)))
    return np.array(out)


@pytest.mark.parametrize("make", [straight, arc, s_shape], ids=["straight", "arc", "s"])
def test_follows_reaches_and_stops(make):
    path = make()
    r = closed_loop(path, [path.x[0], path.y[0], path.theta[0]])
    ct = true_cross_track(path, r["x"], r["y"])
    settled = r["t"] > 2.0
    assert np.sqrt(np.mean(ct[settled] ** 2)) <= 0.05
    assert r["status"] == "goal_reached"
    assert np.hypot(r["x"][-1] - path.x[-1], r["y"][-1] - path.y[-1]) <= TOL
    assert abs(r["v"][-1]) < 0.01
    assert np.max(np.abs(r["w"])) <= PL.w_max + 1e-9
    assert np.max(np.diff(r["v"])) <= PL.a_max * DT + 1e-9


def test_converges_from_an_offset_start():
    path = straight(10.0)
    r = closed_loop(path, [0.0, 0.3, np.deg2rad(30)])
    lateral = np.abs(r["y"])
    assert np.max(lateral) <= 0.6
    travel = np.concatenate([[0], np.cumsum(np.hypot(np.diff(r["x"]), np.diff(r["y"])))])
    within = travel[np.argmax(lateral < 0.05)]
    assert within <= 3.0
    assert np.all(lateral[travel > within + 0.5] < 0.05)


def test_default_gain_does_not_zigzag_but_a_large_one_does():
    path = straight(10.0)
    calm = closed_loop(path, [0.0, 0.3, np.deg2rad(30)])
    wild = closed_loop(path, [0.0, 0.3, np.deg2rad(30)], dc.replace(FP, g=200.0))
    after = lambda r: r["x"] > 4.0  # noqa: E731  (after convergence)
    rms = lambda r: np.sqrt(np.mean(r["w"][after(r)] ** 2))  # noqa: E731
    assert rms(calm) <= 0.05
    assert rms(wild) > 10 * rms(calm) and rms(wild) > 0.5  # the paper's zigzag
    # It keeps swinging from side to side of the path instead of settling on it.
    lateral = wild["y"][after(wild)]
    assert np.sum(np.diff(np.sign(lateral)) != 0) >= 2 and np.max(np.abs(lateral)) > 0.1
    assert np.max(np.abs(calm["y"][after(calm)])) < 0.05


def test_replaced_path_changes_the_command_smoothly():
    path_a, path_b = straight(10.0), spline_path([[0, 0], [3, 0], [6, 1.5], [9, 1.5]])
    pose, v, w = np.array([0.0, 0.0, 0.0]), 0.0, 0.0
    commands = []
    for k in range(60):
        out = follow_step(path_a if k < 30 else path_b, pose, v, w, FP, PL, TOL, DT)
        commands.append((out.v, out.w))
        v, w = out.v, out.w
        pose = arc_poses(pose, v, w, DT)
    c = np.array(commands)
    assert np.max(np.abs(np.diff(c[:, 0]))) <= PL.a_max * DT + 1e-9
    assert np.max(np.abs(np.diff(c[:, 1]))) <= PL.alpha_max * DT + 1e-9


def test_eq2_errors_and_eq5_6_gains():
    # A robot 0.2 m to the right of a reference heading +x, itself turned 0.1 rad left.
    e = tracking_errors(np.array([1.0, -0.2, 0.1]), np.array([1.0, 0.0, 0.0]))
    # The reference, seen from the robot: ahead by 0.2 sin(0.1), to the left by 0.2 cos(0.1).
    np.testing.assert_allclose(e, [0.2 * np.sin(0.1), 0.2 * np.cos(0.1), -0.1], atol=1e-12)
    k1, k2, k3 = klancar_gains(0.8, 0.3, xi=0.7, g=5.0)
    assert k1 == k3 == pytest.approx(2 * 0.7 * np.sqrt(0.3**2 + 5.0 * 0.8**2))
    assert k2 == pytest.approx(5.0 * 0.8)


@pytest.mark.parametrize(
    "path,pose,status",
    [
        (Path.failed("none"), [0.0, 0.0, 0.0], "no_path"),
        (Path.failed("no_path", "walled off"), [0.0, 0.0, 0.0], "no_path"),
        (straight(), [np.nan, 0.0, 0.0], "invalid_pose"),
    ],
)
def test_bad_input_gives_a_zero_command_and_a_status(path, pose, status):
    out = follow_step(path, np.array(pose), 0.5, 0.2, FP, PL, TOL, DT)
    assert (out.v, out.w, out.status) == (0.0, 0.0, status)


def test_system_fixvalue_eval():
    dut = KlancarFollower(FP, PL, goal_tolerance=TOL, period=DT)
    context = dut.CreateDefaultContext()
    dut.GetInputPort("path").FixValue(context, straight())
    dut.GetInputPort("robot_pose").FixValue(context, np.array([1.0, 0.1, 0.0]))
    context.SetDiscreteState(dut.EvalUniquePeriodicDiscreteUpdate(context))
    v, w = dut.GetOutputPort("reference_action").Eval(context)
    assert 0 < v <= PL.a_max * DT + 1e-9  # from rest, one period of acceleration
    assert w < 0  # turns back toward the path (the robot is to its left)
    assert dut.GetOutputPort("progress").Eval(context)[0] == pytest.approx(1.0)
    assert dut.GetOutputPort("progress").Eval(context)[1] == pytest.approx(0.1)
    assert STATUSES[int(dut.GetOutputPort("status").Eval(context)[0])] == "following"
    dut.GetInputPort("robot_pose").FixValue(context, np.array([7.9, 0.0, 0.0]))
    context.SetDiscreteState(dut.EvalUniquePeriodicDiscreteUpdate(context))
    assert dut.GetOutputPort("goal_reached").Eval(context)[0] == 1.0
    np.testing.assert_array_equal(dut.GetOutputPort("reference_action").Eval(context), [0, 0])


def test_follows_an_s_path_in_the_multibody_plant():
    """The follower drives the wheel-contact Turtlebot (odometry in, DiffDriveController out)."""
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantValueSource, LogVectorOutput

    from drake_nav.systems.diff_drive import DiffDriveController
    from drake_nav.systems.odometry import Odometry
    from drake_nav.world import build_world

    scenario = scenario_from_string(
        "world: {bounds: [-2, -3, 11, 3], walls: false}\nrobot: {start: [0, 0, 0], goal: [8, 0]}"
    )
    path = s_shape()
    builder = DiagramBuilder()
    world = build_world(builder, scenario)
    ctrl = builder.AddSystem(DiffDriveController(PL, world.wheel_actuator_names))
    odo = builder.AddSystem(
        Odometry(world.base_body.index(), scenario.params.odometry, initial_pose=np.zeros(3))
    )
    builder.Connect(world.plant.get_body_poses_output_port(), odo.GetInputPort("body_poses"))
    builder.Connect(
        world.plant.get_body_spatial_velocities_output_port(),
        odo.GetInputPort("body_spatial_velocities"),
    )
    from pydrake.common.value import AbstractValue

    source = builder.AddSystem(ConstantValueSource(AbstractValue.Make(path)))
    dut = builder.AddSystem(KlancarFollower(FP, PL, goal_tolerance=TOL, period=DT))
    builder.Connect(source.get_output_port(), dut.GetInputPort("path"))
    builder.Connect(odo.GetOutputPort("robot_pose"), dut.GetInputPort("robot_pose"))
    builder.Connect(dut.GetOutputPort("reference_action"), ctrl.GetInputPort("command"))
    builder.Connect(ctrl.GetOutputPort("wheel_desired_state"), world.robot_desired_state_input)
    log = LogVectorOutput(world.robot_truth, builder, 0.05)
    diagram = builder.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(16.0)
    data = log.FindLog(sim.get_context())
    t, truth = data.sample_times(), data.data().T
    ct = true_cross_track(path, truth[:, 0], truth[:, 1])
    assert np.sqrt(np.mean(ct[t > 2.0] ** 2)) <= 0.05
    assert np.hypot(truth[-1, 0] - path.x[-1], truth[-1, 1] - path.y[-1]) <= TOL
    assert abs(truth[-1, 3]) < 0.01  # stopped
