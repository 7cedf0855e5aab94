"""One planning problem and its answer: the checks every edge must pass (``dis_th``,
``angle_th``), the ends' thresholds, the routes found and :class:`PlanResult`.
"""

import dataclasses as dc
import functools

import numpy as np

from drake_nav.algorithms.clearance import ClearanceMap, reachable
from drake_nav.algorithms.geodesic import GeodesicBound
from drake_nav.algorithms.kinematics import wrap_angle
from drake_nav.algorithms.rrt_tree import (
    ScalarClearance,
    Tree,
    connect_goal,
    grow,
)
from drake_nav.algorithms.smoothing import _length, shortcut_path
from drake_nav.messages import PATH_SOURCES

__all__ = ["SOURCES", "PlanResult", "length_bound", "start_turn", "travel_time"]


#: The kinds of path a plan returns (PlanResult.source; messages.PATH_SOURCES): the tree's
#: path after the first, low-density pass or after an informed pass (Algorithm 1), or a grid
#: route (``planner.grid_route``, beyond the paper, off by default).
SOURCES = PATH_SOURCES


@dc.dataclass(frozen=True)
class _Route:
    """A route found by a pass or on the grid: where it came from and its shortcut."""

    chain: np.ndarray  # (K, 2) the tree's path or the grid route's cell chain
    short: np.ndarray  # (J, 2) its shortcut under the tree's checks at threshold
    threshold: float  # m, dis_th, or more for a grid route that keeps more
    raw: np.ndarray  # (L, 2) the path reported as raw (a tree's path; a grid route's shortcut)
    source: str  # one of SOURCES

    @property
    def length(self) -> float:
        return _length(self.short)


@dc.dataclass
class PlanResult:
    """What :func:`plan_path` produced."""

    status: str  # ok, no_path, start_in_obstacle, goal_in_obstacle
    reason: str
    raw: np.ndarray  # (K, 2) the path the smoothed one was made from (empty unless ok)
    smooth: dict | None  # x, y, theta, curvature, s arrays (None unless ok)
    trees: list  # the first pass's tree, then each informed round's (for plots)
    c_best: float  # m, the first path's length after its shortcut (inf if none)
    ellipse: tuple | None  # (centre, a, b, angle) of the first round's informed ellipse
    nodes_used: int  # nodes of every tree
    first_path_time: float | None = None  # s of wall time until the first pass found a path
    source: str = ""  # where the smoothed path came from (SOURCES; "" unless ok)
    samples: int = 0  # samples drawn over every pass


def start_turn(smooth: dict, yaw: float, lead: float = 0.3) -> float:
    """rad, |the turn from heading ``yaw`` to the direction of a smoothed path's point ``lead``
    m along it (its last point if shorter)| (0 for a path with no length)."""
    x, y, s = smooth["x"], smooth["y"], smooth["s"]
    i = min(int(np.searchsorted(s, lead)), len(s) - 1)
    dx, dy = x[i] - x[0], y[i] - y[0]
    if dx == 0.0 and dy == 0.0:
        return 0.0
    return abs(float(wrap_angle(np.arctan2(dy, dx) - yaw)))


def travel_time(smooth: dict, yaw: float, speed: float, turn_rate: float) -> float:
    """s, a plain estimate of the time to take a smoothed path from heading ``yaw``: its
    length at ``speed`` (m/s) after turning toward it at ``turn_rate`` (rad/s)."""
    return float(smooth["s"][-1]) / speed + start_turn(smooth, yaw) / turn_rate


def length_bound(
    start_pose: np.ndarray, goal: np.ndarray, cmap: ClearanceMap, params, *, robot_radius: float
) -> float:
    """m: no path :func:`plan_path` returns on ``cmap`` (same arguments) is shorter; inf where
    the goal is cut off, 0 where the start or goal lies within the robot radius (no plan).

    Its smoothed path keeps clearance above dis_th, less near a start or goal that sits nearer
    (:func:`_end_thresholds`), so the geodesic bound at the smallest of them holds."""
    start = np.asarray(start_pose[:2], float)
    goal = np.asarray(goal, float)
    c_start, c_goal = (float(c) for c in cmap.clearance(np.vstack([start, goal])))
    if min(c_start, c_goal) < robot_radius:
        return 0.0
    dis_th = robot_radius + params.clearance_margin
    th = min(_end_thresholds(dis_th, c_start, c_goal))
    return GeodesicBound.build(cmap, start, goal, th).shortest


def _end_thresholds(th: float, c_start: float, c_goal: float) -> tuple[float, float]:
    """The clearance thresholds at start and goal: th, or less where the robot or goal sits
    nearer (c_start, c_goal m: a robot parked beside a wall must still leave it)."""
    return min(th, c_start - 1e-3), min(th, c_goal - 1e-3)


@dc.dataclass
class _Problem:
    """One plan's fixed inputs and the checks every edge keeps."""

    start: np.ndarray  # (2,) m
    goal: np.ndarray  # (2,) m
    start_pose: np.ndarray  # (3,) [x, y, yaw]
    yaw: float | None  # rad, the first edge's reference heading (None: free, turn in place)
    cmap: ClearanceMap
    look: ScalarClearance
    params: object  # PlannerParams
    dis_th: float  # m
    angle_th: float  # rad
    c_start: float  # m, clearance at the start
    c_goal: float  # m, clearance at the goal
    lo: np.ndarray  # (2,) m, sampling bounds
    hi: np.ndarray  # (2,) m
    kappa_max: float  # 1/m
    rng: np.random.Generator
    free_root: bool

    def ends_for(self, th: float) -> tuple[float, float]:
        return _end_thresholds(th, self.c_start, self.c_goal)

    @functools.cached_property
    def bound(self) -> "GeodesicBound":
        """The geodesic bound at the smallest of the plan's clearance thresholds."""
        return GeodesicBound.build(self.cmap, self.start, self.goal, min(self.ends))

    @property
    def ends(self) -> tuple[float, float]:
        return self.ends_for(self.dis_th)

    def checks(self) -> dict:
        return dict(
            max_edge=self.params.max_edge, angle_th=self.angle_th, free_root=self.free_root
        )

    def grow(self, tree: Tree, sampler, nodes: int, max_attempts: int | None = None) -> int:
        return grow(
            tree,
            self.look,
            sampler,
            nodes,
            self.goal,
            max_attempts=max_attempts,
            dis_th=self.dis_th,
            end_threshold=self.ends,
            steer_turn=self.params.steer_turn,
            reachable_nearest=self.params.reachable_nearest,
            **self.checks(),
        )

    def connect(self, tree: Tree) -> int:
        return connect_goal(tree, self.look, self.goal, th_goal=self.ends[1], **self.checks())

    def shortcut(self, path: np.ndarray, th: float | None = None, strict: bool = False):
        th = self.dis_th if th is None else th
        return shortcut_path(
            path, self.yaw, self.cmap, th, self.angle_th, self.ends_for(th), strict=strict
        )

    def tree(self) -> Tree:
        """A tree rooted at the robot's pose."""
        return Tree(self.start, float(self.start_pose[2]), self.c_start, self.params.max_edge)

    def route(self, tree_path: np.ndarray, source: str) -> _Route:
        return _Route(tree_path, self.shortcut(tree_path), self.dis_th, tree_path, source)


def _problem(start_pose, goal, cmap, params, robot_radius, kappa_max, rng, bounds, turned):
    """The plan's inputs checked (a start or goal inside an obstacle, a goal walled off: a
    PlanResult at once, never a search) and its fixed quantities."""
    start = np.asarray(start_pose[:2], float)
    goal = np.asarray(goal, float)
    dis_th = robot_radius + params.clearance_margin
    h, w = cmap.distance.shape
    if bounds is None:
        far = cmap.origin + np.array([w, h]) * cmap.resolution
        bounds = np.array([*cmap.origin, *far])
    c_start = float(cmap.clearance(start)[0])
    c_goal = float(cmap.clearance(goal)[0])
    empty = PlanResult("", "", np.zeros((0, 2)), None, [], np.inf, None, 0)
    if c_start < robot_radius:
        return dc.replace(
            empty,
            status="start_in_obstacle",
            reason=f"start clearance {c_start:.2f} m < robot radius {robot_radius} m",
        )
    if c_goal < robot_radius:
        return dc.replace(
            empty,
            status="goal_in_obstacle",
            reason=f"goal clearance {c_goal:.2f} m < robot radius {robot_radius} m",
        )
    if not reachable(cmap, start, goal, min(_end_thresholds(dis_th, c_start, c_goal))):
        return dc.replace(
            empty, status="no_path", reason="the goal is not connected to the start in free space"
        )
    return _Problem(
        start=start,
        goal=goal,
        start_pose=np.asarray(start_pose, float),
        yaw=None if turned else float(start_pose[2]),
        cmap=cmap,
        look=ScalarClearance(cmap),
        params=params,
        dis_th=dis_th,
        angle_th=float(np.deg2rad(params.angle_th_deg)),
        c_start=c_start,
        c_goal=c_goal,
        lo=np.asarray(bounds[:2], float),
        hi=np.asarray(bounds[2:], float),
        kappa_max=kappa_max,
        rng=rng,
        free_root=turned,
    )


def _no_path(tree: Tree, samples: int, reason: str) -> PlanResult:
    return PlanResult(
        "no_path", reason, np.zeros((0, 2)), None, [tree], np.inf, None, tree.n, samples=samples
    )
