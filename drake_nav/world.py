"""The world builder: a scenario to one discrete MultibodyPlant + SceneGraph.

``build_world(builder, scenario, seed=...)`` adds to a ``DiagramBuilder``:

- the plant (SAP solver, point contact, time step 2e-3 s by default) and its SceneGraph;
- the ground (a half space), the walls (inner faces on the bounds), boxes and cylinders, all
  welded to the world;
- the Turtlebot (``models/turtlebot.sdf``), which moves only through wheel-ground contact; its
  wheel actuators are PD velocity servos (p = 0, d = 1) fed through the plant's desired-state
  port;
- the pedestrians: each a chain world -> prismatic x -> light body -> prismatic y -> body carrying
  a 1.7 m cylinder, PD-tracked from a ``TrajectorySource`` of its route. Their contacts with
  anything are filtered: they walk their script, blind to the robot, and the episode monitor
  judges robot-person collisions from geometry;
- ground truth for evaluation: ``RobotTruth`` (true pose and velocity of the robot) and a
  multiplexer of every pedestrian's ``[x, y, vx, vy]``.

Nothing in Python runs per plant step: the trajectory sources, PD servos and multiplexers are
Drake's C++ systems, and the truth outputs are computed only when something evaluates them.
"""

import dataclasses as dc

import numpy as np
from pydrake.geometry import (
    Box,
    CollisionFilterDeclaration,
    Cylinder,
    GeometryId,
    GeometrySet,
    ProximityProperties,
    SceneGraph,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    CoulombFriction,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import (
    Body,
    Frame,
    ModelInstanceIndex,
    PdControllerGains,
    PrismaticJoint,
    SpatialInertia,
    UnitInertia,
)
from pydrake.systems.framework import DiagramBuilder, OutputPort
from pydrake.systems.primitives import (
    ConstantVectorSource,
    Demultiplexer,
    Multiplexer,
    TrajectorySource,
)
from pydrake.trajectories import PiecewisePolynomial

from drake_nav.pedestrians import Route, pedestrian_route, scenario_for_seed
from drake_nav.resources import models_dir
from drake_nav.scenario import Scenario
from drake_nav.systems.lidar import Lidar2D
from drake_nav.systems.truth import RobotTruth
from drake_nav.validation import ConfigError

__all__ = ["PEDESTRIAN_HEIGHT", "WALL_THICKNESS", "World", "add_lidar", "build_world"]

WALL_THICKNESS = 0.1  # m
WALL_HEIGHT = 1.0  # m
PEDESTRIAN_HEIGHT = 1.7  # m
PEDESTRIAN_MASS = 60.0  # kg, the body carried by the y joint
PEDESTRIAN_CARRIAGE_MASS = 1.0  # kg, the light body between the x and y joints
PEDESTRIAN_PD_OMEGA = 20.0  # rad/s, natural frequency of the pedestrians' PD tracking
WHEEL_DAMPING = 1.0  # N m s/rad, the wheel servos' d gain (p = 0: velocity control)
GROUND_FRICTION = 1.0
GROUND_DEPTH = 1.0  # m
GROUND_STIFFNESS = 1.0e8  # N/m
# SAP caps a contact's stiffness by the "near-rigid" regime (beta = 1 by default); at dt 2e-3
# that cap let the stiff wheels sink 0.8 mm, which shrank the rolling radius by 1.2%. beta 0.1
# lets the wheels' 1e6 N/m through (about 12 um of sink).
SAP_NEAR_RIGID_THRESHOLD = 0.1

_STATIC_RGBA = np.array([0.55, 0.5, 0.45, 1.0])
_WALL_RGBA = np.array([0.7, 0.7, 0.7, 0.35])
_PEDESTRIAN_RGBA = np.array([0.9, 0.55, 0.2, 1.0])


@dc.dataclass
class World:
    """What ``build_world`` added, for wiring and evaluation.

    Attributes:
        scenario: the scenario it was built from.
        seed: the seed of the pedestrians' jitter.
        plant, scene_graph: the MultibodyPlant and its SceneGraph.
        robot: the Turtlebot's model instance.
        base_body: the Turtlebot's base_link body.
        lidar_frame: the frame of the scan plane (0.30 m above the floor).
        wheel_actuator_names: actuator names in actuator order (the order of the robot's
            desired-state port).
        pedestrians: one model instance per pedestrian.
        routes: one timed route per pedestrian (with the seed's jitter).
        robot_geometry_ids, ground_geometry_id, static_geometry_ids, pedestrian_geometry_ids:
            the SceneGraph geometries by role in the world (the lidar skips the robot's own and
            the ground).
        robot_truth: output port ``[x, y, yaw, v, w]`` of the true robot state (evaluation only).
        pedestrian_truth: output port ``[x0, y0, vx0, vy0, x1, ...]`` of the true pedestrian
            states (evaluation only; size 0 without pedestrians).
    """

    scenario: Scenario
    seed: int
    plant: MultibodyPlant
    scene_graph: SceneGraph
    robot: ModelInstanceIndex
    base_body: Body
    lidar_frame: Frame
    wheel_actuator_names: list[str]
    pedestrians: list[ModelInstanceIndex]
    routes: list[Route]
    robot_geometry_ids: list[GeometryId]
    ground_geometry_id: GeometryId
    static_geometry_ids: list[GeometryId]
    pedestrian_geometry_ids: list[GeometryId]
    robot_truth: OutputPort
    pedestrian_truth: OutputPort

    @property
    def robot_desired_state_input(self):
        """The plant's desired-state input port of the robot's wheel servos."""
        return self.plant.get_desired_state_input_port(self.robot)


def _static_properties() -> ProximityProperties:
    props = ProximityProperties()
    props.AddProperty("material", "coulomb_friction", CoulombFriction(0.5, 0.5))
    return props


def _add_static(plant: MultibodyPlant, name: str, shape, X_WG: RigidTransform, rgba: np.ndarray):
    world = plant.world_body()
    gid = plant.RegisterCollisionGeometry(world, X_WG, shape, name, _static_properties())
    plant.RegisterVisualGeometry(world, X_WG, shape, name + "_visual", rgba)
    return gid


def _add_walls(plant: MultibodyPlant, bounds: list[float]) -> list[GeometryId]:
    x0, y0, x1, y1 = bounds
    t, h = WALL_THICKNESS, WALL_HEIGHT
    w, d = x1 - x0, y1 - y0
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    walls = {
        "wall_south": ((cx, y0 - t / 2), (w + 2 * t, t)),
        "wall_north": ((cx, y1 + t / 2), (w + 2 * t, t)),
        "wall_west": ((x0 - t / 2, cy), (t, d)),
        "wall_east": ((x1 + t / 2, cy), (t, d)),
    }
    ids = []
    for name, ((px, py), (sx, sy)) in walls.items():
        X = RigidTransform([px, py, h / 2])
        ids.append(_add_static(plant, name, Box(sx, sy, h), X, _WALL_RGBA))
    return ids


def _add_pedestrian(plant: MultibodyPlant, index: int, radius: float, start: np.ndarray):
    instance = plant.AddModelInstance(f"pedestrian_{index}")
    tiny = UnitInertia(1e-3, 1e-3, 1e-3)
    carriage = plant.AddRigidBody(
        f"pedestrian_{index}_carriage",
        instance,
        SpatialInertia(PEDESTRIAN_CARRIAGE_MASS, np.zeros(3), tiny),
    )
    body = plant.AddRigidBody(
        f"pedestrian_{index}_body",
        instance,
        SpatialInertia.SolidCylinderWithMass(
            PEDESTRIAN_MASS, radius, PEDESTRIAN_HEIGHT, [0.0, 0.0, 1.0]
        ),
    )
    jx = plant.AddJoint(
        PrismaticJoint(
            f"pedestrian_{index}_x", plant.world_frame(), carriage.body_frame(), [1.0, 0.0, 0.0]
        )
    )
    jy = plant.AddJoint(
        PrismaticJoint(
            f"pedestrian_{index}_y", carriage.body_frame(), body.body_frame(), [0.0, 1.0, 0.0]
        )
    )
    jx.set_default_translation(float(start[0]))
    jy.set_default_translation(float(start[1]))
    # PD tracking of the route: critically damped at PEDESTRIAN_PD_OMEGA for the mass each joint
    # moves (x carries both bodies). Effort is unlimited: the script is the truth.
    for joint, mass in ((jx, PEDESTRIAN_MASS + PEDESTRIAN_CARRIAGE_MASS), (jy, PEDESTRIAN_MASS)):
        actuator = plant.AddJointActuator(joint.name(), joint)
        w = PEDESTRIAN_PD_OMEGA
        actuator.set_controller_gains(PdControllerGains(p=mass * w * w, d=2.0 * mass * w))
    X_BG = RigidTransform([0.0, 0.0, PEDESTRIAN_HEIGHT / 2])
    shape = Cylinder(radius, PEDESTRIAN_HEIGHT)
    gid = plant.RegisterCollisionGeometry(
        body, X_BG, shape, f"pedestrian_{index}", ProximityProperties()
    )
    plant.RegisterVisualGeometry(body, X_BG, shape, f"pedestrian_{index}_visual", _PEDESTRIAN_RGBA)
    return instance, gid


def _route_source(route: Route) -> TrajectorySource:
    times, points = route.sampled()
    traj = PiecewisePolynomial.FirstOrderHold(times, points.T)
    return TrajectorySource(traj, output_derivative_order=1, zero_derivatives_beyond_limits=True)


def _add_crowd(builder, scenario, plant, pedestrians, routes, models, ped_truth, truth) -> None:
    """The CrowdSimulator driving the reactive people's bodies (the scripted keep their
    routes): every person's true state and the robot's in, a desired state per person out."""
    from drake_nav.algorithms.crowd import Agenda, obstacle_polygons
    from drake_nav.systems.crowd import CrowdSimulator

    radii = np.array([p.radius for p in scenario.pedestrians], float)
    try:
        crowd = CrowdSimulator(
            Agenda.from_routes(routes),
            radii=radii,
            models=models,
            polygons=obstacle_polygons(scenario.world, WALL_THICKNESS),
            robot_radius=scenario.params.platform.robot_radius,
            robot_visible=scenario.crowd_model.robot_visible,
            rate_hz=scenario.crowd_model.rate_hz,
        )
    except ImportError as e:
        raise ConfigError(scenario.source or None, "crowd_model.kind", "orca", str(e)) from None
    builder.AddNamedSystem("crowd_simulator", crowd)
    builder.Connect(ped_truth, crowd.GetInputPort("pedestrian_states"))
    builder.Connect(truth.GetOutputPort("robot_state"), crowd.GetInputPort("robot_state"))
    demux = builder.AddNamedSystem("crowd_demux", Demultiplexer([2] * len(pedestrians)))
    builder.Connect(crowd.GetOutputPort("desired_velocities"), demux.get_input_port(0))
    for i, instance in enumerate(pedestrians):
        if models[i] != "scripted":
            # Desired state [q, v]: the body's own position (no position error: only the
            # velocity is servoed) and the crowd's velocity.
            split = builder.AddNamedSystem(f"pedestrian_{i}_state_split", Demultiplexer([2, 2]))
            builder.Connect(plant.get_state_output_port(instance), split.get_input_port(0))
            join = builder.AddNamedSystem(f"pedestrian_{i}_desired", Multiplexer([2, 2]))
            builder.Connect(split.get_output_port(0), join.get_input_port(0))
            builder.Connect(demux.get_output_port(i), join.get_input_port(1))
            builder.Connect(join.get_output_port(0), plant.get_desired_state_input_port(instance))


def build_world(
    builder: DiagramBuilder,
    scenario: Scenario,
    *,
    seed: int = 0,
    time_step: float = 2e-3,
) -> World:
    """Add the scenario's plant, scene graph, robot, pedestrians and truth outputs to builder.

    Args:
        builder: the diagram builder to add to.
        scenario: a loaded scenario.
        seed: episode seed (>= 0); it jitters the pedestrians' speeds and start times.
        time_step: s, the plant's discrete step (> 0).

    Returns:
        A :class:`World`. The robot's desired-state input (``world.robot_desired_state_input``)
        is left for the caller to connect (e.g. to a DiffDriveController).
    """
    if not (np.isfinite(time_step) and time_step > 0):
        raise ValueError(f"time_step = {time_step!r}: must be a finite number > 0")
    if seed < 0:
        raise ValueError(f"seed = {seed!r}: must be >= 0")
    config = MultibodyPlantConfig(
        time_step=time_step,
        discrete_contact_approximation="sap",
        contact_model="point",
        sap_near_rigid_threshold=SAP_NEAR_RIGID_THRESHOLD,
    )
    plant, scene_graph = AddMultibodyPlant(config, builder)

    robot, base, actuators = _add_robot(plant, scenario)
    ground = _add_ground(plant, scenario.world.bounds)
    static_ids = _add_static_geometry(plant, scenario.world)

    scenario = scenario_for_seed(scenario, seed)  # a generator's people for this seed
    routes = [pedestrian_route(p, seed, i, scenario) for i, p in enumerate(scenario.pedestrians)]
    pedestrians, ped_ids = [], []
    for i, (spec, route) in enumerate(zip(scenario.pedestrians, routes, strict=True)):
        instance, gid = _add_pedestrian(plant, i, spec.radius, route.points[0])
        pedestrians.append(instance)
        ped_ids.append(gid)

    plant.Finalize()
    assert [plant.get_joint_actuator(i).name() for i in plant.GetJointActuatorIndices(robot)] == [
        a.name() for a in actuators
    ], "wheel actuator order changed"

    robot_ids = [
        gid
        for body_index in plant.GetBodyIndices(robot)
        for gid in plant.GetCollisionGeometriesForBody(plant.get_body(body_index))
    ]
    _filter_pedestrian_contacts(scene_graph, ped_ids)

    models = [scenario.person_model(i) for i in range(len(pedestrians))]
    for i, (instance, route) in enumerate(zip(pedestrians, routes, strict=True)):
        if models[i] != "scripted":
            continue  # the CrowdSimulator's, below
        source = builder.AddNamedSystem(f"pedestrian_{i}_route", _route_source(route))
        builder.Connect(source.get_output_port(), plant.get_desired_state_input_port(instance))

    truth, ped_truth = _add_truth(builder, plant, base, pedestrians)
    if any(m != "scripted" for m in models):
        _add_crowd(builder, scenario, plant, pedestrians, routes, models, ped_truth, truth)

    return World(
        scenario=scenario,
        seed=seed,
        plant=plant,
        scene_graph=scene_graph,
        robot=robot,
        base_body=base,
        lidar_frame=plant.GetFrameByName("lidar_frame", robot),
        wheel_actuator_names=[a.name() for a in actuators],
        pedestrians=pedestrians,
        routes=routes,
        robot_geometry_ids=robot_ids,
        ground_geometry_id=ground,
        static_geometry_ids=static_ids,
        pedestrian_geometry_ids=ped_ids,
        robot_truth=truth.GetOutputPort("robot_state"),
        pedestrian_truth=ped_truth,
    )


def add_lidar(builder: DiagramBuilder, world: World, *, seed: int = 0) -> Lidar2D:
    """Add a Lidar2D on the robot's lidar frame, casting at the world's obstacles and people.

    Uses the scenario's ``params.lidar``; the robot's own geometry and the floor are not
    targets. Returns the system (outputs ``scan`` and ``scan_truth``).
    """
    plant = world.plant
    frame = world.lidar_frame
    # The scan plane at params.lidar.mount_height above the floor: the model's lidar frame, raised
    # or lowered by the difference.
    context = plant.CreateDefaultContext()
    model_height = frame.CalcPose(context, world.base_body.body_frame()).translation()[2]
    lift = RigidTransform([0.0, 0.0, world.scenario.params.lidar.mount_height - model_height])
    targets = {gid: 0 for gid in world.static_geometry_ids}
    targets.update({gid: k + 1 for k, gid in enumerate(world.pedestrian_geometry_ids)})
    lidar = builder.AddNamedSystem(
        "lidar",
        Lidar2D(
            world.scene_graph.model_inspector(),
            plant.GetBodyFrameIdOrThrow(frame.body().index()),
            frame.GetFixedPoseInBodyFrame() @ lift,
            targets,
            world.scenario.params.lidar,
            seed=seed,
            faults=world.scenario.faults.lidar,
            appearing_boxes=world.scenario.faults.appearing_boxes,
        ),
    )
    builder.Connect(
        world.scene_graph.get_query_output_port(), lidar.GetInputPort("geometry_query")
    )
    return lidar


def _add_robot(plant, scenario: Scenario):
    """The Turtlebot at the scenario's start, its wheels' PD velocity servos set."""
    parser = Parser(plant)
    parser.package_map().Add("drake_nav", str(models_dir()))
    (robot,) = parser.AddModels(url="package://drake_nav/turtlebot.sdf")
    base = plant.GetBodyByName("base_link", robot)
    x, y, yaw = scenario.robot.start
    plant.SetDefaultFloatingBaseBodyPose(
        base, RigidTransform(RotationMatrix.MakeZRotation(yaw), [x, y, 0])
    )
    # Actuator order (the order of the desired-state port) is the order of declaration.
    actuators = [
        plant.GetJointActuatorByName(name, robot)
        for name in ("left_wheel_joint", "right_wheel_joint")
    ]
    for actuator in actuators:
        actuator.set_controller_gains(PdControllerGains(p=0.0, d=WHEEL_DAMPING))
    return robot, base, actuators


def _add_ground(plant, bounds):
    """The floor: a thick box, its top face at z = 0, reaching well past the room."""
    ground_props = ProximityProperties()
    ground_props.AddProperty(
        "material", "coulomb_friction", CoulombFriction(GROUND_FRICTION, GROUND_FRICTION)
    )
    # Point-contact stiffnesses combine in series: a stiff floor leaves each body's own
    # stiffness in charge (stiff wheels, so the rolling radius stays 0.035 m; soft casters).
    ground_props.AddProperty("material", "point_contact_stiffness", GROUND_STIFFNESS)
    # A thick box rather than a HalfSpace (which deformable contact warns about), its top face
    # at z = 0 and reaching well past the room.
    x0, y0, x1, y1 = bounds
    return plant.RegisterCollisionGeometry(
        plant.world_body(),
        RigidTransform([(x0 + x1) / 2, (y0 + y1) / 2, -GROUND_DEPTH / 2]),
        Box(x1 - x0 + 20.0, y1 - y0 + 20.0, GROUND_DEPTH),
        "ground",
        ground_props,
    )


def _add_static_geometry(plant, world) -> list:
    """Walls, boxes and cylinders, welded; their geometry ids."""
    static_ids = []
    if world.walls:
        static_ids += _add_walls(plant, world.bounds)
    for i, b in enumerate(world.boxes):
        X = RigidTransform(RotationMatrix.MakeZRotation(b.yaw), [*b.center, b.height / 2])
        static_ids.append(_add_static(plant, f"box_{i}", Box(*b.size, b.height), X, _STATIC_RGBA))
    for i, c in enumerate(world.cylinders):
        X = RigidTransform([*c.center, c.height / 2])
        shape = Cylinder(c.radius, c.height)
        static_ids.append(_add_static(plant, f"cylinder_{i}", shape, X, _STATIC_RGBA))
    return static_ids


def _filter_pedestrian_contacts(scene_graph, ped_ids) -> None:
    """People walk their script: no contact of theirs with anything is computed."""
    inspector = scene_graph.model_inspector()
    if ped_ids:
        everything = GeometrySet(list(inspector.GetAllGeometryIds()))
        scene_graph.collision_filter_manager().Apply(
            CollisionFilterDeclaration()
            .ExcludeBetween(GeometrySet(ped_ids), everything)
            .ExcludeWithin(GeometrySet(ped_ids))
        )


def _add_truth(builder, plant, base, pedestrians):
    """The evaluation-only truth outputs: the robot's [x, y, yaw, v, w] and every person's
    [x, y, vx, vy]."""
    truth = builder.AddNamedSystem("robot_truth", RobotTruth(base.index()))
    builder.Connect(plant.get_body_poses_output_port(), truth.GetInputPort("body_poses"))
    builder.Connect(
        plant.get_body_spatial_velocities_output_port(),
        truth.GetInputPort("body_spatial_velocities"),
    )
    if pedestrians:
        mux = builder.AddNamedSystem("pedestrian_truth", Multiplexer([4] * len(pedestrians)))
        for i, instance in enumerate(pedestrians):
            builder.Connect(plant.get_state_output_port(instance), mux.get_input_port(i))
        ped_truth = mux.get_output_port()
    else:
        ped_truth = builder.AddNamedSystem(
            "pedestrian_truth", ConstantVectorSource(np.zeros(0))
        ).get_output_port()
    return truth, ped_truth
