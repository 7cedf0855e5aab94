"""The world: wheel-contact Turtlebot, DiffDriveController, Odometry, scripted pedestrians.

Judged against independent expectations: the unicycle model (paper eq. 1) integrated from the
command the wheels were sent, route length / speed for the pedestrians, the issue's robot
dimensions, and call counts against the systems' declared rates.
"""

import numpy as np
import pytest
from pydrake.geometry import Cylinder, Role, Sphere
from pydrake.multibody.plant import DiscreteContactSolver
from pydrake.systems.framework import DiagramBuilder

from drake_nav import scenario_from_string
from drake_nav.algorithms.kinematics import integrate_unicycle, wrap_angle
from drake_nav.open_loop import build_open_loop_diagram, drive_open_loop
from drake_nav.systems import diff_drive, odometry, truth
from drake_nav.world import build_world

OPEN_FIELD = """
world: {bounds: [-20, -20, 20, 20], walls: false}
robot: {start: [0, 0, 0], goal: [5, 5]}
"""

WALKER = """
world: {bounds: [0, 0, 12, 10], walls: true}
robot: {start: [1, 1, 0], goal: [2, 1]}
pedestrians:
  - {waypoints: [[2, 5], [9, 5], [9, 8]], speed: 1.2, start_time: 1.5}
"""

JITTERED = """
world: {bounds: [0, 0, 12, 10], walls: true}
robot: {start: [1, 1, 0], goal: [2, 1]}
pedestrians:
  - {waypoints: [[2, 5], [9, 5]], speed: 1.0, speed_jitter: 0.3, start_time: 0.5,
     start_time_jitter: 1.0}
"""


def test_plant_is_discrete_sap_with_the_default_step():
    builder = DiagramBuilder()
    world = build_world(builder, scenario_from_string(OPEN_FIELD))
    # TAMSI silently ignores the PD gains that drive the wheels and the people.
    assert world.plant.get_discrete_contact_solver() == DiscreteContactSolver.kSap
    assert world.plant.time_step() == 2e-3


def test_turtlebot_dimensions():
    builder = DiagramBuilder()
    world = build_world(builder, scenario_from_string(OPEN_FIELD))
    plant, inspector = world.plant, world.scene_graph.model_inspector()
    context = plant.CreateDefaultContext()
    base = world.base_body
    assert base.default_mass() == pytest.approx(2.4, rel=0.01)
    radii = {}
    for gid in world.robot_geometry_ids:
        shape = inspector.GetShape(gid)
        frame_body = plant.GetBodyFromFrameId(inspector.GetFrameId(gid))
        if isinstance(shape, Cylinder):
            radii["base"] = shape.radius()
        elif isinstance(shape, Sphere) and "wheel" in frame_body.name():
            radii[frame_body.name()] = shape.radius()
    assert radii == {"base": 0.177, "left_wheel": 0.035, "right_wheel": 0.035}
    p_left = plant.GetBodyByName("left_wheel").EvalPoseInWorld(context).translation()
    p_right = plant.GetBodyByName("right_wheel").EvalPoseInWorld(context).translation()
    assert np.linalg.norm(p_left - p_right) == pytest.approx(0.23)
    assert world.lidar_frame.CalcPoseInWorld(context).translation()[2] == pytest.approx(0.30)
    assert world.wheel_actuator_names == ["left_wheel_joint", "right_wheel_joint"]
    # The robot has no illustration geometry in the lidar's way below... but has proximity.
    assert all(inspector.GetProximityProperties(g) is not None for g in world.robot_geometry_ids)
    assert inspector.GetGeometries(
        inspector.GetFrameId(world.robot_geometry_ids[0]), Role.kIllustration
    )


@pytest.mark.parametrize("v,w", [(0.5, 0.5), (1.6, np.pi)])
def test_realised_motion_matches_command_and_unicycle(v, w):
    r = drive_open_loop(scenario_from_string(OPEN_FIELD), v, w, 10.0)
    settled = r.times > 1.0
    realised_v, realised_w = r.robot[settled, 3], r.robot[settled, 4]
    assert np.max(np.abs(realised_v - v)) <= 0.02 * v
    assert np.max(np.abs(realised_w - w)) <= 0.02 * w
    # The unicycle (eq. 1) under the command history the wheels were sent: sample j of the
    # applied-command log held during [t_{j-1}, t_j).
    times = np.append(r.command_times, r.sim_time_s)
    held = np.vstack([r.commands[1:], r.commands[-1]])
    model = integrate_unicycle([0.0, 0.0, 0.0], times, np.vstack([held, held[-1]]))[-1]
    assert np.hypot(*(np.array(r.final_pose[:2]) - model[:2])) <= 0.05
    assert abs(wrap_angle(r.final_pose[2] - model[2])) <= 0.05


def test_command_saturates_to_platform_limits():
    r = drive_open_loop(scenario_from_string(OPEN_FIELD), 5.0, -10.0, 3.0)
    np.testing.assert_allclose(r.commands[-1], [1.6, -np.pi])
    assert r.robot[-1, 3] == pytest.approx(1.6, rel=0.02)
    r = drive_open_loop(scenario_from_string(OPEN_FIELD), -1.0, 0.0, 1.0)
    np.testing.assert_allclose(r.commands[-1], [0.0, 0.0])  # v_min = 0: no reversing
    assert np.max(np.abs(r.robot[:, :2])) < 1e-3


def test_acceleration_is_limited():
    r = drive_open_loop(scenario_from_string(OPEN_FIELD), 1.6, 0.0, 1.5)
    dv = np.diff(r.commands[:, 0]) / np.diff(r.command_times)
    assert np.max(dv) <= 2.0 + 1e-9  # PlatformParams.a_max
    # The limiter steps at 50 Hz; over 0.1 s the true acceleration keeps the limit.
    k = 10  # samples of 10 ms
    accel = (r.robot[k:, 3] - r.robot[:-k, 3]) / (r.times[k:] - r.times[:-k])
    assert np.max(accel) <= 2.0 * 1.05
    assert r.robot[-1, 3] == pytest.approx(1.6, rel=0.01)  # reached after 0.8 s


def test_pedestrian_walks_its_route_on_time():
    scenario = scenario_from_string(WALKER)
    r = drive_open_loop(scenario, 0.0, 0.0, 12.0)
    x, y, vx, vy = r.pedestrians.T
    length, speed, start = 7.0 + 3.0, 1.2, 1.5
    arrival = r.times[np.argmax(np.hypot(x - 9.0, y - 8.0) < 0.01)]
    assert abs(arrival - (start + length / speed)) <= 0.2
    assert np.hypot(x[0] - 2.0, y[0] - 5.0) < 1e-6  # starts at the first waypoint
    corner = start + 7.0 / speed
    walking = ((r.times > start + 0.3) & (r.times < corner - 0.3)) | (
        (r.times > corner + 0.3) & (r.times < arrival - 0.3)
    )
    np.testing.assert_allclose(np.hypot(vx, vy)[walking], speed, rtol=0.02)
    still = r.times < start - 0.05
    assert np.max(np.hypot(vx, vy)[still]) < 1e-6


def test_pedestrian_contacts_are_filtered():
    """A person walks through the robot's spot: the robot is not pushed (the script rules)."""
    text = """
world: {bounds: [0, 0, 10, 6], walls: true}
robot: {start: [5, 3, 0], goal: [8, 3]}
pedestrians:
  - {waypoints: [[1, 3], [9, 3]], speed: 1.0}
"""
    r = drive_open_loop(scenario_from_string(text), 0.0, 0.0, 8.0)
    assert np.max(np.hypot(r.robot[:, 0] - 5, r.robot[:, 1] - 3)) < 1e-3
    assert r.pedestrians[-1, 0] == pytest.approx(9.0, abs=0.01)


def test_same_seed_same_trajectories_different_seed_differs():
    scenario = scenario_from_string(JITTERED)
    a = drive_open_loop(scenario, 0.4, 0.2, 5.0, seed=3)
    b = drive_open_loop(scenario, 0.4, 0.2, 5.0, seed=3)
    c = drive_open_loop(scenario, 0.4, 0.2, 5.0, seed=4)
    np.testing.assert_array_equal(a.robot, b.robot)
    np.testing.assert_array_equal(a.pedestrians, b.pedestrians)
    assert np.max(np.abs(a.pedestrians[:, :2] - c.pedestrians[:, :2])) > 0.05


def test_odometry_lags_truth_by_at_most_one_period():
    v = 0.8
    r = drive_open_loop(scenario_from_string(OPEN_FIELD), v, 0.4, 4.0)
    idx = np.searchsorted(r.times, r.command_times - 1e-9)
    err = np.hypot(*(r.odometry[:, :2] - r.robot[idx, :2]).T)
    assert np.max(err) <= v / 15.0 * 1.05  # one 15 Hz period of travel at most
    assert np.max(err) > 0  # ... and it does hold the last tick's value, not the live state


def test_odometry_system_samples_the_body_pose():
    """System test (FixValue -> periodic update -> output): noise off gives the exact pose."""
    from pydrake.math import RigidTransform, RollPitchYaw
    from pydrake.multibody.math import SpatialVelocity

    from drake_nav.params import OdometryParams

    dut = odometry.Odometry(2, OdometryParams(), initial_pose=np.array([0.0, 0.0, 0.0]))
    context = dut.CreateDefaultContext()
    np.testing.assert_array_equal(dut.GetOutputPort("robot_pose").Eval(context), [0, 0, 0])
    X = RigidTransform(RollPitchYaw(0, 0, 2.5), [1.0, -2.0, 0.0])
    V = SpatialVelocity(w=[0, 0, 0.3], v=[0.5 * np.cos(2.5), 0.5 * np.sin(2.5), 0])
    dut.GetInputPort("body_poses").FixValue(context, [RigidTransform()] * 2 + [X])
    dut.GetInputPort("body_spatial_velocities").FixValue(context, [SpatialVelocity()] * 2 + [V])
    context.SetDiscreteState(dut.EvalUniquePeriodicDiscreteUpdate(context))
    np.testing.assert_allclose(dut.GetOutputPort("robot_pose").Eval(context), [1.0, -2.0, 2.5])
    np.testing.assert_allclose(dut.GetOutputPort("robot_velocity").Eval(context), [0.5, 0.3])


def test_odometry_noise_is_seeded():
    text = OPEN_FIELD + "params:\n  odometry: {position_noise_std: 0.05, yaw_noise_std: 0.02}\n"
    scenario = scenario_from_string(text)
    a = drive_open_loop(scenario, 0.0, 0.0, 3.0, seed=1)
    b = drive_open_loop(scenario, 0.0, 0.0, 3.0, seed=1)
    c = drive_open_loop(scenario, 0.0, 0.0, 3.0, seed=2)
    np.testing.assert_array_equal(a.odometry, b.odometry)
    assert not np.array_equal(a.odometry, c.odometry)
    # The robot stands at the origin: the samples are pure noise with the set deviations.
    ticks = np.unique(a.odometry[5:], axis=0)
    assert np.std(ticks[:, 0]) == pytest.approx(0.05, rel=0.35)
    assert np.std(ticks[:, 2]) == pytest.approx(0.02, rel=0.35)


def test_no_python_runs_per_plant_step(monkeypatch):
    """Count every Python callback of drake_nav's systems per simulated second."""
    counts: dict[str, int] = {}

    def counting(cls, name):
        original = getattr(cls, name)

        def wrapper(self, *args):
            key = f"{cls.__name__}.{name}"
            counts[key] = counts.get(key, 0) + 1
            return original(self, *args)

        monkeypatch.setattr(cls, name, wrapper)

    counting(diff_drive.AccelerationLimiter, "_update")
    counting(odometry.Odometry, "_update")
    counting(truth.RobotTruth, "_calc")
    built = build_open_loop_diagram(scenario_from_string(WALKER), 0.5, 0.2)
    from pydrake.systems.analysis import Simulator

    simulator = Simulator(built.diagram)
    simulator.Initialize()
    duration = 4.0
    simulator.AdvanceTo(duration)
    steps_per_second = 1.0 / built.world.plant.time_step()
    rates = {k: v / duration for k, v in counts.items()}
    assert rates["Odometry._update"] == pytest.approx(15.0, abs=0.5)
    assert rates["AccelerationLimiter._update"] == pytest.approx(50.0, abs=0.5)
    assert rates["RobotTruth._calc"] <= 100.0 + 1.0  # only the 100 Hz truth logger reads it
    assert sum(rates.values()) < 0.5 * steps_per_second
