"""Drive the robot open loop with a constant command: the world on its own.

``drive_open_loop`` builds world + DiffDriveController + Odometry, drives the robot from rest
with a constant ``[v, w]`` and returns the ground-truth logs and the real-time factor. It backs
``drake-nav world`` and ``diagrams/world.py``, and is how the world is tested.
"""

import dataclasses as dc
import math
import time

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, VectorLogSink

from drake_nav.algorithms.kinematics import wrap_angle
from drake_nav.scenario import Scenario
from drake_nav.stack import add_perception
from drake_nav.systems.diff_drive import DiffDriveController
from drake_nav.systems.lidar import Lidar2D
from drake_nav.systems.odometry import Odometry
from drake_nav.systems.perception import KalmanTracker, LidarClusterer
from drake_nav.world import World, add_lidar, build_world

__all__ = ["OpenLoopResult", "build_open_loop_diagram", "drive_open_loop"]

#: Period (s) of the ground-truth logs.
TRUTH_LOG_PERIOD = 0.01


@dc.dataclass
class OpenLoopResult:
    """What an open-loop drive produced.

    Attributes:
        final_pose: true ``[x, y, yaw]`` at the end (m, m, rad; yaw wrapped to [-pi, pi)).
        times: (K,) s, ground-truth sample times (every TRUTH_LOG_PERIOD).
        robot: (K, 5) true ``[x, y, yaw, v, w]``.
        pedestrians: (K, 4 P) true ``[x, y, vx, vy]`` of each pedestrian.
        command_times: (J,) s, times of the applied-command samples.
        commands: (J, 2) applied ``[v, w]``; sample j is what the wheels were sent during
            [command_times[j - 1], command_times[j]).
        odometry: (J, 3) published ``robot_pose`` at command_times.
        sim_time_s, wall_time_s, real_time_factor: simulated and wall-clock time, their ratio.
    """

    final_pose: list[float]
    times: np.ndarray
    robot: np.ndarray
    pedestrians: np.ndarray
    command_times: np.ndarray
    commands: np.ndarray
    odometry: np.ndarray
    sim_time_s: float
    wall_time_s: float
    real_time_factor: float

    def summary(self) -> dict:
        """The JSON-able summary ``drake-nav world --json`` prints."""
        return {
            "final_pose": [float(v) for v in self.final_pose],
            "sim_time_s": self.sim_time_s,
            "wall_time_s": self.wall_time_s,
            "real_time_factor": self.real_time_factor,
        }


@dc.dataclass
class OpenLoopDiagram:
    """The built diagram and the handles a caller needs."""

    diagram: Diagram
    world: World
    controller: DiffDriveController
    odometry: Odometry
    truth_log: VectorLogSink
    pedestrian_log: VectorLogSink
    command_log: VectorLogSink
    odometry_log: VectorLogSink
    lidar: Lidar2D | None
    clusterer: LidarClusterer | None = None
    tracker: KalmanTracker | None = None


def build_open_loop_diagram(
    scenario: Scenario,
    v: float,
    w: float,
    *,
    seed: int = 0,
    limit_acceleration: bool = True,
    lidar: bool = True,
    perception: bool = False,
    meshcat=None,
) -> OpenLoopDiagram:
    """World + DiffDriveController fed a constant ``[v, w]`` + Odometry (+ Lidar2D) + loggers."""
    for name, value in (("v", v), ("w", w)):
        if not math.isfinite(value):
            raise ValueError(f"{name} = {value!r}: must be a finite number")
    platform = scenario.params.platform
    builder = DiagramBuilder()
    world = build_world(builder, scenario, seed=seed)
    controller = builder.AddSystem(
        DiffDriveController(
            platform, world.wheel_actuator_names, limit_acceleration=limit_acceleration
        )
    )
    command = builder.AddNamedSystem("command", ConstantVectorSource(np.array([v, w])))
    builder.Connect(command.get_output_port(), controller.GetInputPort("command"))
    builder.Connect(
        controller.GetOutputPort("wheel_desired_state"), world.robot_desired_state_input
    )
    odometry = builder.AddNamedSystem(
        "odometry",
        Odometry(
            world.base_body.index(),
            scenario.params.odometry,
            initial_pose=np.array(scenario.robot.start),
            seed=seed,
        ),
    )
    builder.Connect(world.plant.get_body_poses_output_port(), odometry.GetInputPort("body_poses"))
    builder.Connect(
        world.plant.get_body_spatial_velocities_output_port(),
        odometry.GetInputPort("body_spatial_velocities"),
    )
    truth_log = LogVectorOutput(world.robot_truth, builder, TRUTH_LOG_PERIOD)
    truth_log.set_name("robot_truth_log")
    ped_log = LogVectorOutput(world.pedestrian_truth, builder, TRUTH_LOG_PERIOD)
    ped_log.set_name("pedestrian_truth_log")
    period = 1.0 / 50.0
    command_log = LogVectorOutput(controller.GetOutputPort("applied_command"), builder, period)
    command_log.set_name("applied_command_log")
    odo_log = LogVectorOutput(odometry.GetOutputPort("robot_pose"), builder, period)
    odo_log.set_name("odometry_log")
    lidar_system = add_lidar(builder, world, seed=seed) if lidar or perception else None
    clusterer = tracker = None
    if perception:
        clusterer, tracker = add_perception(builder, world, lidar_system, odometry)
    if meshcat is not None:
        from drake_nav.visualization import add_world_visualization

        add_world_visualization(builder, world, meshcat, lidar=lidar_system)
    diagram = builder.Build()
    diagram.set_name("open_loop")
    return OpenLoopDiagram(
        diagram,
        world,
        controller,
        odometry,
        truth_log,
        ped_log,
        command_log,
        odo_log,
        lidar_system,
        clusterer,
        tracker,
    )


def drive_open_loop(
    scenario: Scenario,
    v: float,
    w: float,
    duration: float,
    *,
    seed: int = 0,
    limit_acceleration: bool = True,
    lidar: bool = True,
    meshcat=None,
    record: "str | None" = None,
    realtime_rate: float = 0.0,
) -> OpenLoopResult:
    """Drive from rest with a constant command for ``duration`` seconds of simulated time.

    Args:
        scenario: where (the robot starts at ``scenario.robot.start``).
        v: m/s, commanded forward speed (saturated to the platform's limits).
        w: rad/s, commanded yaw rate (saturated likewise).
        duration: s of simulated time (> 0).
        seed: episode seed (pedestrian jitter, odometry noise).
        limit_acceleration: rate-limit the command to the platform's acceleration limits.
        lidar: include the Lidar2D (its scan points are drawn in Meshcat).
        meshcat: a ``pydrake.geometry.Meshcat`` to draw in, or None.
        record: path of a self-contained HTML replay to write (needs ``meshcat``; one is made
            on localhost if None).
        realtime_rate: pace the simulation (1.0 = real time); 0 runs as fast as possible.
    """
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration = {duration!r}: must be a finite number > 0")
    if record is not None and meshcat is None:
        from drake_nav.visualization import make_meshcat

        meshcat = make_meshcat()
    built = build_open_loop_diagram(
        scenario,
        v,
        w,
        seed=seed,
        limit_acceleration=limit_acceleration,
        lidar=lidar,
        meshcat=meshcat,
    )
    if record is not None:
        from drake_nav.visualization import start_recording

        start_recording(meshcat)
    simulator = Simulator(built.diagram)
    simulator.set_target_realtime_rate(realtime_rate)
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(duration)
    wall = time.perf_counter() - start
    if record is not None:
        from drake_nav.visualization import save_recording

        save_recording(meshcat, record)
    context = simulator.get_context()
    truth = built.truth_log.FindLog(context)
    peds = built.pedestrian_log.FindLog(context)
    cmds = built.command_log.FindLog(context)
    odo = built.odometry_log.FindLog(context)
    robot = truth.data().T
    port = built.world.robot_truth
    final = port.Eval(port.get_system().GetMyContextFromRoot(context))
    final_pose = [float(final[0]), float(final[1]), float(wrap_angle(final[2]))]
    return OpenLoopResult(
        final_pose=final_pose,
        times=truth.sample_times().copy(),
        robot=robot.copy(),
        pedestrians=peds.data().T.copy(),
        command_times=cmds.sample_times().copy(),
        commands=cmds.data().T.copy(),
        odometry=odo.data().T.copy(),
        sim_time_s=float(context.get_time()),
        wall_time_s=wall,
        real_time_factor=float(context.get_time()) / wall if wall > 0 else math.inf,
    )
