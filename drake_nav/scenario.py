"""Scenario files: typed dataclasses, the loader and semantic validation.

A scenario is a YAML file loaded with ``pydrake.common.yaml.yaml_load_typed`` into
:class:`Scenario`. :func:`load_scenario` wraps Drake's loader so that every error reads
``FILE: field.path = value: what is wrong`` and raises :class:`ScenarioError`.

Example (every key but ``world.bounds``, ``robot.start``, ``robot.goal`` and a pedestrian's
``waypoints`` and ``speed`` is optional)::

    name: head_on
    time_limit: 40.0                  # s
    world:
      bounds: [0.0, 0.0, 10.0, 8.0]   # x_min, y_min, x_max, y_max (m)
      walls: true                     # walls whose inner faces lie on the bounds
      boxes:     [{center: [3.0, 2.0], size: [1.0, 0.5], yaw: 0.0}]
      cylinders: [{center: [5.0, 5.5], radius: 0.3}]
    robot:
      start: [1.0, 4.0, 0.0]          # x, y, yaw
      goal: [8.5, 4.0]
    pedestrians:
      - waypoints: [[9.5, 4.0], [0.5, 4.0]]
        speed: 1.0
        model: orca                   # this person only (default: crowd_model.kind)
    crowd_model: {kind: scripted, robot_visible: true}   # scripted | orca | social_force
    generator: {kind: none}           # or circle_crossing / square_crossing: people per seed
    params:
      platform: {v_max: 1.2}
"""

import dataclasses as dc
import itertools
import math
from pathlib import Path

import numpy as np
import yaml
from pydrake.common.yaml import yaml_load_typed

from drake_nav.params import Params
from drake_nav.resources import builtin_scenario_names, scenarios_dir
from drake_nav.validation import ConfigError, check_raw, check_values, num, seq

__all__ = [
    "CROWD_MODELS",
    "GENERATORS",
    "BoxSpec",
    "CrowdModelSpec",
    "CylinderSpec",
    "FaultsSpec",
    "GeneratorSpec",
    "PedestrianSpec",
    "RobotSpec",
    "Scenario",
    "ScenarioError",
    "StaticFootprints",
    "WorldSpec",
    "load_scenario",
    "scenario_from_string",
    "static_distance",
]

#: Largest scenario file accepted (bytes); larger files are refused before parsing.
MAX_FILE_BYTES = 1_000_000

#: Largest side (m) of a room: the occupancy grids cover the room at a few cm.
MAX_ROOM_SIZE = 200.0

#: Pedestrian behaviours known to this version (the `behavior` key).
BEHAVIORS = ("scripted", "stop", "reverse", "random")

#: How people move (the `crowd_model.kind` and a person's `model` keys): along their timed
#: route, blind (`scripted`), or toward their waypoints while avoiding each other, the static
#: world and (where `robot_visible`) the robot: ORCA (RVO2, the optional `pyrvo` package) or
#: Helbing & Molnar's social force.
CROWD_MODELS = ("scripted", "orca", "social_force")

#: People drawn per seed (the `generator.kind` key): none, or CrowdNav's two standard sets.
GENERATORS = ("none", "circle_crossing", "square_crossing")


class ScenarioError(ConfigError):
    """A scenario that cannot be loaded; the message names file, field and value."""


@dc.dataclass
class BoxSpec:
    """A box welded to the floor."""

    center: list[float] = seq(lambda: [0.0, 0.0], length=2)  # m, x, y
    size: list[float] = seq(lambda: [1.0, 1.0], length=2, gt=0.0)  # m, side lengths along x, y
    yaw: float = num(0.0)  # rad
    height: float = num(1.0, gt=0.0)  # m


@dc.dataclass
class CylinderSpec:
    """A vertical cylinder welded to the floor."""

    center: list[float] = seq(lambda: [0.0, 0.0], length=2)  # m, x, y
    radius: float = num(0.3, gt=0.0)  # m
    height: float = num(1.0, gt=0.0)  # m


@dc.dataclass
class WorldSpec:
    """The static world: a rectangular room with boxes and cylinders."""

    bounds: list[float] = seq(list, length=4, required=True)  # m, x_min, y_min, x_max, y_max
    walls: bool = True  # walls whose inner faces lie on the bounds
    boxes: list[BoxSpec] = dc.field(default_factory=list)
    cylinders: list[CylinderSpec] = dc.field(default_factory=list)

    def _relations(self):
        if len(self.bounds) != 4:
            return
        x0, y0, x1, y1 = self.bounds
        if x1 <= x0:
            yield ("bounds", self.bounds, "x_max must be greater than x_min")
        if y1 <= y0:
            yield ("bounds", self.bounds, "y_max must be greater than y_min")
        if max(x1 - x0, y1 - y0) > MAX_ROOM_SIZE:
            yield ("bounds", self.bounds, f"a side longer than {MAX_ROOM_SIZE:g} m")


@dc.dataclass
class RobotSpec:
    """The robot's task."""

    start: list[float] = seq(list, length=3, required=True)  # m, m, rad: x, y, yaw
    goal: list[float] = seq(list, length=2, required=True)  # m: x, y
    goal_tolerance: float = num(0.25, gt=0.0)  # m, the one tolerance of follower and episode


@dc.dataclass
class PedestrianSpec:
    """A scripted person who walks its waypoints in order, blind to the robot.

    Speed and start time are jittered per seed: speed + U(-speed_jitter, +speed_jitter) and
    start_time + U(0, start_time_jitter). While walking the body sways sideways like a
    walking person's (``sway`` m at ``sway_frequency`` Hz, phase from the seed; 0 turns it
    off). ``behavior``: ``scripted`` (the waypoints), ``stop`` / ``reverse`` (halt, or turn
    back, ``behavior_time`` s into the walk), ``random`` (start and goals drawn in free space
    from the seed, walked along grid paths around the static obstacles; no waypoints needed).
    """

    # m, the route (optional only with behavior: random, which draws its own)
    waypoints: list[list[float]] = seq(list, item_length=2)
    speed: float = num(1.0, gt=0.0, required=True)  # m/s, walking speed
    start_time: float = num(0.0, ge=0.0)  # s, when the person starts walking
    radius: float = num(0.3, gt=0.0)  # m, the person's cylinder radius
    speed_jitter: float = num(0.0, ge=0.0)  # m/s, half-width of the uniform speed jitter
    start_time_jitter: float = num(0.0, ge=0.0)  # s, width of the uniform start-time jitter
    sway: float = num(0.03, ge=0.0)  # m, amplitude of the lateral gait sway while walking
    sway_frequency: float = num(0.9, gt=0.0)  # Hz, of the sway (half the step frequency)
    behavior: str = "scripted"  # one of BEHAVIORS
    # s after the person starts walking: `stop` halts there, `reverse` turns back there
    behavior_time: float = num(2.0, gt=0.0)
    # s, how long a `stop` stands before walking on (default: for good)
    behavior_duration: float = num(1.0e4, gt=0.0)
    # how this person moves, one of CROWD_MODELS (default null: the crowd_model's kind)
    model: str | None = None

    def _relations(self):
        if self.model is not None and self.model not in CROWD_MODELS:
            yield ("model", self.model, f"unknown model (known: {', '.join(CROWD_MODELS)})")
        if self.behavior not in BEHAVIORS:
            yield ("behavior", self.behavior, f"unknown behavior (known: {', '.join(BEHAVIORS)})")
        if self.behavior != "random" and len(self.waypoints) < 1:
            yield ("waypoints", self.waypoints, "must have at least 1 point (or behavior: random)")
        if self.behavior in ("stop", "reverse") and len(self.waypoints) < 2:
            yield ("waypoints", self.waypoints, f"behavior {self.behavior} needs a route of 2+")
        if self.speed_jitter >= self.speed:
            yield ("speed_jitter", self.speed_jitter, f"must be < speed = {self.speed:g}")


@dc.dataclass
class LidarFaultsSpec:
    """Lidar faults (every draw seeded per scan from the episode seed)."""

    drop_windows: list[list[float]] = seq(list, item_length=2, ge=0.0)  # s, [from, to): no scan
    invalid_fraction: float = num(0.0, ge=0.0, le=1.0)  # share of beams reading NaN, inf or 0
    range_noise_std: float | None = num(None, ge=0.0, le=0.5)  # m, replaces params.lidar's
    blocked_sector_deg: list[float] = seq(list)  # [from, to] deg, sensor frame: no returns there

    def _relations(self):
        for i, (a, b) in enumerate(w for w in self.drop_windows if len(w) == 2):
            if b <= a:
                yield (f"drop_windows[{i}]", [a, b], "must be [from, to] with to > from")
        if len(self.blocked_sector_deg) not in (0, 2):
            yield ("blocked_sector_deg", self.blocked_sector_deg, "must be [from, to] (deg)")
        elif self.blocked_sector_deg:
            a, b = self.blocked_sector_deg
            if not (-180.0 <= a < b <= 180.0):
                yield (
                    "blocked_sector_deg",
                    self.blocked_sector_deg,
                    "need -180 <= from < to <= 180",
                )


@dc.dataclass
class PoseFaultsSpec:
    """Faults of the pose estimate (``robot_pose``); each set key replaces params.odometry's.
    Ground truth stays the judge."""

    position_noise_std: float | None = num(None, ge=0.0)  # m, white noise on x, y
    yaw_noise_std: float | None = num(None, ge=0.0)  # rad, white noise on yaw
    position_drift: float | None = num(None, ge=0.0)  # m per m travelled (random walk)
    yaw_drift: float | None = num(None, ge=0.0)  # rad per rad turned (random walk)


@dc.dataclass
class GoalChangeSpec:
    """The goal moves to ``goal`` at ``time``."""

    time: float = num(0.0, ge=0.0, required=True)  # s
    goal: list[float] = seq(list, length=2, required=True)  # m


@dc.dataclass
class AppearingBoxSpec:
    """A box that appears at ``time`` (e.g. a corridor blocked after the first plan). The
    lidar sees it and the EpisodeMonitor judges collisions with it from then on; it is not
    drawn in Meshcat and has no contact in the plant."""

    time: float = num(0.0, ge=0.0, required=True)  # s
    center: list[float] = seq(lambda: [0.0, 0.0], length=2, required=True)  # m
    size: list[float] = seq(lambda: [1.0, 1.0], length=2, gt=0.0)  # m
    yaw: float = num(0.0)  # rad
    height: float = num(1.0, gt=0.0)  # m


@dc.dataclass
class FaultsSpec:
    """Sensor, pose and world faults (all off by default)."""

    lidar: LidarFaultsSpec = dc.field(default_factory=LidarFaultsSpec)
    pose: PoseFaultsSpec = dc.field(default_factory=PoseFaultsSpec)
    goal_changes: list[GoalChangeSpec] = dc.field(default_factory=list)
    appearing_boxes: list[AppearingBoxSpec] = dc.field(default_factory=list)

    def _relations(self):
        times = [g.time for g in self.goal_changes]
        if any(b <= a for a, b in itertools.pairwise(times)):
            yield ("goal_changes", times, "times must increase")


@dc.dataclass
class CrowdModelSpec:
    """How the people move: ``kind`` one of CROWD_MODELS (a person's ``model`` overrides it).

    Reactive people (``orca``, ``social_force``) start, wait and pause as their route says and
    head for its waypoints in order, avoiding each other, the walls, boxes and cylinders and,
    where ``robot_visible``, the robot; they stand at the last waypoint."""

    kind: str = "scripted"
    robot_visible: bool = True  # reactive people see and avoid the robot
    rate_hz: float = num(20.0, ge=5.0, le=100.0)  # Hz, the crowd's update rate (chosen)

    def _relations(self):
        if self.kind not in CROWD_MODELS:
            yield ("kind", self.kind, f"unknown crowd model (known: {', '.join(CROWD_MODELS)})")


@dc.dataclass
class GeneratorSpec:
    """People drawn per seed, added to ``pedestrians`` (CrowdNav's standard sets, Chen et al.
    2019), around the room's centre c:

    - ``circle_crossing``: each person starts on the circle of ``radius`` at a uniform angle
      (plus a uniform offset of +-``noise`` / 2 per axis) and walks to the diametrically
      opposite point;
    - ``square_crossing``: each starts uniformly in one half of a ``width`` square (the side
      drawn per person) and walks to a uniform point of the other half.

    Starts (and goals) are redrawn until they are at least the two radii + ``discomfort`` from
    the robot's and every earlier person's starts (goals); the people walk at ``speed``.
    """

    kind: str = "none"  # one of GENERATORS
    people: int = num(5, ge=1, le=50)  # how many
    radius: float = num(4.0, gt=0.0)  # m, circle_crossing's circle (CrowdNav: 4)
    width: float = num(10.0, gt=0.0)  # m, square_crossing's square (CrowdNav: 10)
    speed: float = num(1.0, gt=0.0)  # m/s, the preferred speed (CrowdNav: 1)
    person_radius: float = num(0.3, gt=0.0)  # m (CrowdNav: 0.3)
    noise: float = num(1.0, ge=0.0)  # m, circle_crossing's start offset range (CrowdNav: v_pref)
    discomfort: float = num(0.2, ge=0.0)  # m, kept between starts (goals) (CrowdNav: 0.2)

    def _relations(self):
        if self.kind not in GENERATORS:
            yield ("kind", self.kind, f"unknown generator (known: {', '.join(GENERATORS)})")


@dc.dataclass
class Scenario:
    """A navigation scenario; see the module docstring for the file format."""

    name: str = ""  # defaults to the file's stem
    time_limit: float = num(40.0, gt=0.0, le=3600.0)  # s (at most an hour of simulated time)
    world: WorldSpec = dc.field(default_factory=WorldSpec, metadata={"required": True})
    robot: RobotSpec = dc.field(default_factory=RobotSpec, metadata={"required": True})
    pedestrians: list[PedestrianSpec] = dc.field(default_factory=list)
    faults: FaultsSpec = dc.field(default_factory=FaultsSpec)
    crowd_model: CrowdModelSpec = dc.field(default_factory=CrowdModelSpec)
    generator: GeneratorSpec = dc.field(default_factory=GeneratorSpec)
    params: Params = dc.field(default_factory=Params)
    source: str = dc.field(default="", metadata={"internal": True})  # file it was loaded from

    def person_model(self, index: int) -> str:
        """How pedestrian ``index`` moves: its own ``model``, else ``crowd_model.kind``."""
        return self.pedestrians[index].model or self.crowd_model.kind

    @property
    def start_goal_distance(self) -> float:
        """Straight-line distance from start to goal (m)."""
        (x0, y0, _), (x1, y1) = self.robot.start, self.robot.goal
        return math.hypot(x1 - x0, y1 - y0)

    def goal_at(self, t: float) -> list[float]:
        """The goal in force at time t (s): robot.goal, then each of faults.goal_changes."""
        goal = self.robot.goal
        for change in self.faults.goal_changes:
            if change.time <= t:
                goal = change.goal
        return goal


def _obstacle_distance(scenario: Scenario, x: float, y: float) -> list[tuple[str, float]]:
    """Signed distances (m) from (x, y) to every static obstacle, with their field paths."""
    out = []
    w = scenario.world
    if w.walls:
        x0, y0, x1, y1 = w.bounds
        out.append(("world.walls", min(x - x0, x1 - x, y - y0, y1 - y)))
    for i, b in enumerate(w.boxes):
        c, s = math.cos(b.yaw), math.sin(b.yaw)
        dx, dy = x - b.center[0], y - b.center[1]
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        qx, qy = abs(lx) - b.size[0] / 2, abs(ly) - b.size[1] / 2
        outside = math.hypot(max(qx, 0.0), max(qy, 0.0))
        out.append((f"world.boxes[{i}]", outside + min(max(qx, qy), 0.0)))
    for i, cyl in enumerate(w.cylinders):
        d = math.hypot(x - cyl.center[0], y - cyl.center[1]) - cyl.radius
        out.append((f"world.cylinders[{i}]", d))
    return out


class StaticFootprints:
    """The scenario's static obstacles as arrays, for :func:`static_distance` many times over
    (the EpisodeMonitor's every step): built once, the boxes (and the fault boxes with the
    time they appear) and cylinders as their 2D footprints."""

    def __init__(self, scenario: Scenario):
        w = scenario.world
        self.bounds = tuple(w.bounds) if w.walls else None
        boxes = [(b, -math.inf) for b in w.boxes]
        boxes += [(b, float(b.time)) for b in scenario.faults.appearing_boxes]
        self.box_centre = np.array([b.center for b, _ in boxes], float).reshape(-1, 2)
        self.box_cos = np.array([math.cos(b.yaw) for b, _ in boxes])
        self.box_sin = np.array([math.sin(b.yaw) for b, _ in boxes])
        self.box_half = np.array([b.size[:2] for b, _ in boxes], float).reshape(-1, 2) / 2
        self.box_time = np.array([t for _, t in boxes])
        self.cyl_centre = np.array([c.center for c in w.cylinders], float).reshape(-1, 2)
        self.cyl_radius = np.array([c.radius for c in w.cylinders], float)
        # The same footprints as Python floats, for distance_at (one point, no array).
        self._box_rows = [
            (
                float(b.center[0]),
                float(b.center[1]),
                math.cos(b.yaw),
                math.sin(b.yaw),
                float(b.size[0]) / 2,
                float(b.size[1]) / 2,
                t,
            )
            for b, t in boxes
        ]
        self._cyl_rows = [
            (float(c.center[0]), float(c.center[1]), float(c.radius)) for c in w.cylinders
        ]

    def distance_at(self, x: float, y: float, t: float | None = None) -> float:
        """:meth:`distance` of the one point (x, y), to the last bit, without arrays: the same
        operations in the same order on Python floats (``np.hypot`` where a box's corner is
        nearest, which ``math.hypot`` does not always round alike)."""
        best = math.inf
        if self.bounds is not None:
            x0, y0, x1, y1 = self.bounds
            best = min(x - x0, x1 - x, y - y0, y1 - y)
        boxes = math.inf
        for cx, cy, c, s_, hx, hy, appears in self._box_rows:
            if (appears != -math.inf) if t is None else (appears > t):
                continue
            dx, dy = x - cx, y - cy
            qx = abs(c * dx + s_ * dy) - hx
            qy = abs(-s_ * dx + c * dy) - hy
            if qx > 0.0 and qy > 0.0:
                d = float(np.hypot(qx, qy))
            else:
                d = (qx if qx > 0.0 else 0.0) + (qy if qy > 0.0 else 0.0)
                d += min(qx if qx > qy else qy, 0.0)
            if d < boxes:
                boxes = d
        best = min(best, boxes)
        for cx, cy, r in self._cyl_rows:
            dx, dy = x - cx, y - cy
            d = math.sqrt(dx * dx + dy * dy) - r
            if d < best:
                best = d
        return best

    def distance(self, points: np.ndarray, t: float | None = None) -> np.ndarray:
        """:func:`static_distance` of the scenario these footprints were built from."""
        p = np.atleast_2d(np.asarray(points, float))
        best = np.full(len(p), np.inf)
        if self.bounds is not None:
            x0, y0, x1, y1 = self.bounds
            best = np.minimum(
                best,
                np.min(
                    np.column_stack([p[:, 0] - x0, x1 - p[:, 0], p[:, 1] - y0, y1 - p[:, 1]]), 1
                ),
            )
        # Boxes present at t (without t, the fixed ones only), all at once: (N, B).
        present = self.box_time == -math.inf if t is None else self.box_time <= t
        if present.any():
            centre, half = self.box_centre[present], self.box_half[present]
            c, s_ = self.box_cos[present], self.box_sin[present]
            dx = p[:, None, 0] - centre[:, 0]
            dy = p[:, None, 1] - centre[:, 1]
            lx, ly = c * dx + s_ * dy, -s_ * dx + c * dy
            qx, qy = np.abs(lx) - half[:, 0], np.abs(ly) - half[:, 1]
            outside = np.hypot(np.maximum(qx, 0), np.maximum(qy, 0))
            inside = np.minimum(np.maximum(qx, qy), 0)
            best = np.minimum(best, np.min(outside + inside, axis=1))
        if len(self.cyl_radius):
            d = np.linalg.norm(p[:, None, :] - self.cyl_centre, axis=2) - self.cyl_radius
            best = np.minimum(best, np.min(d, axis=1))
        return best


def static_distance(scenario: Scenario, points: np.ndarray, t: float | None = None) -> np.ndarray:
    """(N,) signed distance (m) from world points (N, 2) to the nearest static obstacle.

    Negative inside an obstacle (or, with walls, outside the bounds). Boxes and cylinders are
    treated as their 2D footprints. With a time ``t``, the fault boxes that have appeared by
    then count too. Evaluation only: navigation never reads the scenario's geometry. (Many
    calls on one scenario: :class:`StaticFootprints`.)
    """
    return StaticFootprints(scenario).distance(points, t)


def _semantic_checks(s: Scenario):
    """Yield (field, value, reason) for every semantic problem, most basic first."""
    x0, y0, x1, y1 = s.world.bounds
    r = s.params.platform.robot_radius

    def inside(p):
        return x0 <= p[0] <= x1 and y0 <= p[1] <= y1

    points = [("robot.start", s.robot.start), ("robot.goal", s.robot.goal)]
    points += [
        (f"faults.goal_changes[{i}].goal", g.goal) for i, g in enumerate(s.faults.goal_changes)
    ]
    for key, point in points:
        if not inside(point):
            yield (key, point, f"outside world.bounds {s.world.bounds}")
            continue
        for where, d in _obstacle_distance(s, point[0], point[1]):
            if d < r:
                yield (
                    key,
                    point,
                    f"within the robot radius ({r:g} m) of {where} (distance {d:.3f} m)",
                )
                break
    for i, p in enumerate(s.pedestrians):
        for j, wp in enumerate(p.waypoints):
            if not inside(wp):
                yield (
                    f"pedestrians[{i}].waypoints[{j}]",
                    wp,
                    f"outside world.bounds {s.world.bounds}",
                )


def _load_text(text: str, source: str, name_default: str) -> Scenario:
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "?"
        problem = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise ScenarioError(
            source, "(root)", f"<YAML at {where}>", f"not valid YAML: {problem}"
        ) from None
    if raw is None:
        raise ScenarioError(source, "(root)", None, "the file is empty")
    try:
        check_raw(raw, Scenario, "")
    except ConfigError as e:
        raise ScenarioError(source, e.field, e.value, e.reason) from None
    try:
        scenario = yaml_load_typed(schema=Scenario, data=text)
    except ConfigError as e:  # a parameter dataclass's own check
        raise ScenarioError(source, e.field, e.value, e.reason) from None
    except Exception as e:  # anything check_raw did not foresee: still name the file
        raise ScenarioError(source, "(root)", "<file>", f"could not be loaded: {e}") from None
    scenario.source = source
    if not scenario.name:
        scenario.name = name_default
    try:
        check_values(scenario)
    except ConfigError as e:
        raise ScenarioError(source, e.field, e.value, e.reason) from None
    for field, value, reason in _semantic_checks(scenario):
        raise ScenarioError(source, field, value, reason)
    _apply_faults(scenario)
    return scenario


def _apply_faults(s: Scenario) -> None:
    """Fault keys that replace parameters: the lidar's noise and the odometry's."""
    noise = s.faults.lidar.range_noise_std
    if noise is not None:
        s.params.lidar = dc.replace(s.params.lidar, noise_std=noise)
    pose = {k: v for k, v in dc.asdict(s.faults.pose).items() if v is not None}
    if pose:
        s.params.odometry = dc.replace(s.params.odometry, **pose)


def scenario_from_string(text: str, name: str = "scenario") -> Scenario:
    """Load a scenario from YAML text; errors name ``<string>`` as the file."""
    return _load_text(text, "<string>", name)


def load_scenario(name_or_path: "str | Path") -> Scenario:
    """Load a scenario by built-in name (e.g. ``"head_on"``) or from a YAML file path.

    Raises:
        ScenarioError: the message reads ``FILE: field.path = value: what is wrong``.
    """
    text_arg = str(name_or_path)
    path = Path(text_arg)
    if not path.suffix and not path.exists():
        builtin = scenarios_dir() / f"{text_arg}.yaml"
        if builtin.exists():
            path = builtin
        else:
            names = ", ".join(builtin_scenario_names())
            raise ScenarioError(
                text_arg,
                "(root)",
                text_arg,
                f"no such file and no built-in scenario of that name (built-in: {names})",
            )
    source = str(path)
    if not path.is_file():
        raise ScenarioError(source, "(root)", source, "no such file")
    size = path.stat().st_size
    if size > MAX_FILE_BYTES:
        raise ScenarioError(
            source, "(root)", f"<{size} bytes>", f"file too large (limit {MAX_FILE_BYTES} bytes)"
        )
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as e:
        raise ScenarioError(
            source, "(root)", f"<byte {e.start}>", "not a UTF-8 text file"
        ) from None
    except OSError as e:
        raise ScenarioError(source, "(root)", source, f"cannot be read: {e.strerror}") from None
    if "\x00" in text:
        raise ScenarioError(source, "(root)", "<binary>", "not a text file (contains NUL)")
    return _load_text(text, source, path.stem)
