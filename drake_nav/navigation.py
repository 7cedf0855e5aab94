"""The navigation diagram: world + sensors + perception + planner/follower + GVO + controller.

``build_navigation_diagram(scenario, method="gvo_rrt", seed=0)`` wires (README, Architecture):

    world (MultibodyPlant + SceneGraph) -> Odometry (robot_pose, robot_velocity)
                                        -> Lidar2D (scan) -> LidarClusterer <-> KalmanTracker
    method "gvo_rrt": static_map -> RRTStarPlanner -> path -> KlancarFollower -> reference_action
    method "gvo":     GoalReference (straight at the goal)   -> reference_action
    reference_action, static_points, tracks -> GVOSelector -> command -> DiffDriveController
    method "dwa":     static_points, tracks, goal -> DWAPlanner -> command (no GVO)
    EpisodeMonitor (ground truth only) -> outcome

Navigation systems read only ``scan``, ``robot_pose``/``robot_velocity`` and each other's
outputs; ground truth (``scan_truth``, the plant's true state) reaches only the EpisodeMonitor
and loggers (a test walks the connections).
"""

import dataclasses as dc

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import (
    ConstantVectorSource,
    LogVectorOutput,
    TrajectorySource,
    VectorLogSink,
)
from pydrake.trajectories import PiecewisePolynomial

from drake_nav.scenario import Scenario
from drake_nav.stack import add_perception
from drake_nav.systems.diff_drive import DiffDriveController
from drake_nav.systems.dwa import DWAPlanner
from drake_nav.systems.follower import KlancarFollower
from drake_nav.systems.goal_reference import GoalReference
from drake_nav.systems.gvo import GVOSelector
from drake_nav.systems.lidar import Lidar2D
from drake_nav.systems.monitor import EpisodeMonitor
from drake_nav.systems.odometry import Odometry
from drake_nav.systems.perception import KalmanTracker, LidarClusterer
from drake_nav.systems.planner import RRTStarPlanner
from drake_nav.world import World, add_lidar, build_world

__all__ = ["METHODS", "NAVIGATION_SYSTEMS", "NavigationDiagram", "build_navigation_diagram"]

METHODS = ("gvo_rrt", "gvo", "dwa")

#: Names of the systems that make navigation decisions (they must not read ground truth).
NAVIGATION_SYSTEMS = (
    "lidar_clusterer",
    "kalman_tracker",
    "rrt_star_planner",
    "klancar_follower",
    "goal_reference",
    "gvo_selector",
    "dwa_planner",
    "diff_drive_controller",
)

#: Period (s) of the ground-truth trajectory log (the monitor's rate).
MONITOR_PERIOD = 0.01


@dc.dataclass
class NavigationDiagram:
    """The built diagram and the handles the episode runner needs."""

    diagram: Diagram
    world: World
    method: str
    lidar: Lidar2D
    odometry: Odometry
    clusterer: LidarClusterer
    tracker: KalmanTracker
    planner: RRTStarPlanner | None
    follower: KlancarFollower | None
    reference: GoalReference | None
    gvo: GVOSelector | None
    controller: DiffDriveController
    monitor: EpisodeMonitor
    robot_log: VectorLogSink
    pedestrian_log: VectorLogSink
    dwa: DWAPlanner | None = None


def build_navigation_diagram(
    scenario: Scenario, method: str = "gvo_rrt", seed: int = 0, meshcat=None
) -> NavigationDiagram:
    """Wire the whole stack for ``method`` (``gvo_rrt``: the paper's scheme; ``gvo``: the
    paper's baseline, GVO with the reference pointing at the goal)."""
    if method not in METHODS:
        raise ValueError(f"method = {method!r}: must be one of {', '.join(METHODS)}")
    if seed < 0:
        raise ValueError(f"seed = {seed!r}: must be >= 0")
    p = scenario.params
    period = p.lidar.period
    b = DiagramBuilder()
    world = build_world(b, scenario, seed=seed)
    controller = b.AddNamedSystem(
        "diff_drive_controller", DiffDriveController(p.platform, world.wheel_actuator_names)
    )
    odometry = b.AddNamedSystem(
        "odometry",
        Odometry(
            world.base_body.index(),
            p.odometry,
            initial_pose=np.array(scenario.robot.start),
            seed=seed,
        ),
    )
    b.Connect(world.plant.get_body_poses_output_port(), odometry.GetInputPort("body_poses"))
    b.Connect(
        world.plant.get_body_spatial_velocities_output_port(),
        odometry.GetInputPort("body_spatial_velocities"),
    )
    lidar = add_lidar(b, world, seed=seed)
    clusterer, tracker = add_perception(b, world, lidar, odometry)
    goal = _add_goal(b, scenario)
    planner = follower = reference = dwa = gvo = None
    if method == "dwa":
        dwa = _add_dwa(b, scenario, period, odometry, clusterer, tracker, goal)
        command_port = dwa.GetOutputPort("command")
    else:
        if method == "gvo_rrt":
            planner, follower = _add_planner_and_follower(
                b, scenario, period, seed, odometry, clusterer, tracker, goal
            )
            reference_port = follower.GetOutputPort("reference_action")
        else:
            reference = _add_goal_reference(b, scenario, period, odometry, goal)
            reference_port = reference.GetOutputPort("reference_action")
        gvo = _add_gvo(b, scenario, method, period, reference_port, odometry, clusterer, tracker)
        command_port = gvo.GetOutputPort("command")
    b.Connect(command_port, controller.GetInputPort("command"))
    b.Connect(controller.GetOutputPort("wheel_desired_state"), world.robot_desired_state_input)
    monitor = b.AddNamedSystem("episode_monitor", EpisodeMonitor(world.scenario, MONITOR_PERIOD))
    b.Connect(world.robot_truth, monitor.GetInputPort("robot_state"))
    b.Connect(world.pedestrian_truth, monitor.GetInputPort("pedestrian_states"))
    robot_log = LogVectorOutput(world.robot_truth, b, MONITOR_PERIOD)
    robot_log.set_name("robot_truth_log")
    ped_log = LogVectorOutput(world.pedestrian_truth, b, MONITOR_PERIOD)
    ped_log.set_name("pedestrian_truth_log")
    if meshcat is not None:
        _add_meshcat(
            b, world, meshcat, period, lidar, clusterer, tracker, odometry, planner, command_port
        )
    diagram = b.Build()
    diagram.set_name(f"navigation_{method}")
    return NavigationDiagram(
        diagram,
        world,
        method,
        lidar,
        odometry,
        clusterer,
        tracker,
        planner,
        follower,
        reference,
        gvo,
        controller,
        monitor,
        robot_log,
        ped_log,
    )


def _add_goal(b: DiagramBuilder, scenario: Scenario):
    """The goal: constant, or a zero-order hold over the scenario's goal changes."""
    changes = scenario.faults.goal_changes
    if changes:  # the goal moves during the run: a zero-order hold over the change times
        times = [0.0] + [c.time for c in changes]
        goals = np.array([scenario.robot.goal] + [c.goal for c in changes], float).T
        if times[1] <= 0.0:
            times, goals = times[1:], goals[:, 1:]
        if len(times) == 1:
            goal = b.AddNamedSystem("goal", ConstantVectorSource(goals[:, 0]))
        else:
            hold = PiecewisePolynomial.ZeroOrderHold(
                [*times, times[-1] + 1e6], np.column_stack([goals, goals[:, -1:]])
            )
            goal = b.AddNamedSystem("goal", TrajectorySource(hold))
    else:
        goal = b.AddNamedSystem("goal", ConstantVectorSource(np.array(scenario.robot.goal, float)))
    return goal


def _add_dwa(b, scenario, period, odometry, clusterer, tracker, goal):
    """The DWA baseline, in place of planner, follower and GVO."""
    p = scenario.params
    dwa = b.AddNamedSystem(
        "dwa_planner",
        DWAPlanner(p.dwa, p.platform, goal_tolerance=scenario.robot.goal_tolerance, period=period),
    )
    b.Connect(odometry.GetOutputPort("robot_pose"), dwa.GetInputPort("robot_pose"))
    b.Connect(odometry.GetOutputPort("robot_velocity"), dwa.GetInputPort("robot_velocity"))
    b.Connect(clusterer.GetOutputPort("static_points"), dwa.GetInputPort("static_points"))
    b.Connect(tracker.GetOutputPort("tracks"), dwa.GetInputPort("tracks"))
    b.Connect(goal.get_output_port(), dwa.GetInputPort("goal"))
    return dwa


def _add_planner_and_follower(b, scenario, period, seed, odometry, clusterer, tracker, goal):
    """The paper's scheme: RRTStarPlanner -> KlancarFollower (the GVO's reference)."""
    p = scenario.params
    kappa_max = p.platform.w_max / p.follower.v_cruise
    planner = b.AddNamedSystem(
        "rrt_star_planner",
        RRTStarPlanner(
            p.planner,
            robot_radius=p.platform.robot_radius,
            kappa_max=kappa_max,
            period=period,
            seed=seed,
            goal_tolerance=scenario.robot.goal_tolerance,
            cruise_speed=p.follower.v_cruise,
        ),
    )
    b.Connect(clusterer.GetOutputPort("static_map"), planner.GetInputPort("static_map"))
    b.Connect(tracker.GetOutputPort("tracks"), planner.GetInputPort("tracks"))
    b.Connect(odometry.GetOutputPort("robot_pose"), planner.GetInputPort("robot_pose"))
    b.Connect(goal.get_output_port(), planner.GetInputPort("goal"))
    follower = b.AddNamedSystem(
        "klancar_follower",
        KlancarFollower(
            p.follower,
            p.platform,
            goal_tolerance=scenario.robot.goal_tolerance,
            period=period,
        ),
    )
    b.Connect(planner.GetOutputPort("path"), follower.GetInputPort("path"))
    b.Connect(odometry.GetOutputPort("robot_pose"), follower.GetInputPort("robot_pose"))
    return planner, follower


def _add_goal_reference(b, scenario, period, odometry, goal):
    """The paper's GVO-only baseline: a reference straight at the goal."""
    p = scenario.params
    reference = b.AddNamedSystem(
        "goal_reference",
        GoalReference(
            p.follower,
            p.platform,
            goal_tolerance=scenario.robot.goal_tolerance,
            period=period,
        ),
    )
    b.Connect(odometry.GetOutputPort("robot_pose"), reference.GetInputPort("robot_pose"))
    b.Connect(goal.get_output_port(), reference.GetInputPort("goal"))
    return reference


def _add_gvo(b, scenario, method, period, reference_port, odometry, clusterer, tracker):
    """The GVOSelector on the reference (the follower's or the goal's)."""
    p = scenario.params
    gvo = b.AddNamedSystem(
        "gvo_selector",
        GVOSelector(
            p.gvo,
            p.platform,
            period=period,
            acceleration_window=p.gvo.acceleration_window,
            cruise_speed=p.follower.v_cruise if method == "gvo_rrt" else None,
        ),
    )
    b.Connect(reference_port, gvo.GetInputPort("reference_action"))
    b.Connect(odometry.GetOutputPort("robot_pose"), gvo.GetInputPort("robot_pose"))
    b.Connect(odometry.GetOutputPort("robot_velocity"), gvo.GetInputPort("robot_velocity"))
    b.Connect(clusterer.GetOutputPort("static_points"), gvo.GetInputPort("static_points"))
    b.Connect(tracker.GetOutputPort("tracks"), gvo.GetInputPort("tracks"))
    b.Connect(clusterer.GetOutputPort("static_map"), gvo.GetInputPort("static_map"))
    return gvo


def _add_meshcat(
    b, world, meshcat, period, lidar, clusterer, tracker, odometry, planner, command_port
):
    """Meshcat's layers: the world and scan, the path, the tracks, the commanded arc."""
    from drake_nav.visualization import NavigationOverlay, add_world_visualization

    add_world_visualization(
        b, world, meshcat, lidar=lidar, beam_classes=clusterer.GetOutputPort("beam_classes")
    )
    overlay = b.AddNamedSystem("navigation_overlay", NavigationOverlay(meshcat, period))
    if planner is not None:
        b.Connect(planner.GetOutputPort("path"), overlay.GetInputPort("path"))
    else:
        from pydrake.common.value import AbstractValue
        from pydrake.systems.primitives import ConstantValueSource

        from drake_nav.messages import Path

        none = b.AddSystem(ConstantValueSource(AbstractValue.Make(Path.failed("none"))))
        b.Connect(none.get_output_port(), overlay.GetInputPort("path"))
    b.Connect(tracker.GetOutputPort("tracks"), overlay.GetInputPort("tracks"))
    b.Connect(odometry.GetOutputPort("robot_pose"), overlay.GetInputPort("robot_pose"))
    b.Connect(command_port, overlay.GetInputPort("command"))
