"""Shared planner test cases: scenario texts, maps and helpers (imported by the planner tests)."""

import dataclasses as dc

import numpy as np
from pydrake.systems.analysis import Simulator

from drake_nav import scenario_from_string
from drake_nav.algorithms.clearance import rasterize, sample_distance
from drake_nav.algorithms.kinematics import wrap_angle
from drake_nav.algorithms.rrt_star import plan_path
from drake_nav.messages import Path, StaticMap
from drake_nav.params import Params
from drake_nav.scenario import static_distance
from drake_nav.seeding import rng_for
from drake_nav.systems.planner import RRTStarPlanner

P = Params()
DIS_TH = P.platform.robot_radius + P.planner.clearance_margin
KAPPA = P.platform.w_max / P.follower.v_cruise


def check_bounds(report, scenario):
    """Every returned path: clearance, turn and curvature bounds, from start to goal."""
    r = report.result
    sm = r.smooth
    s = np.arange(0.0, sm["s"][-1], 0.01)
    fine = np.column_stack([np.interp(s, sm["s"], sm["x"]), np.interp(s, sm["s"], sm["y"])])
    clearance = static_distance(scenario, fine)
    away = (s > 0.3) & (s < s[-1] - 0.3)  # the ends may sit nearer than dis_th (start, goal)
    assert np.min(clearance[away]) > DIS_TH
    assert np.min(clearance) > P.platform.robot_radius
    assert np.max(np.abs(sm["curvature"])) <= KAPPA
    headings = np.arctan2(*np.diff(r.raw, axis=0).T[::-1])
    turns = wrap_angle(np.diff(np.concatenate([[scenario.robot.start[2]], headings])))
    assert np.max(np.abs(turns)) < np.deg2rad(P.planner.angle_th_deg)
    np.testing.assert_allclose([sm["x"][0], sm["y"][0]], scenario.robot.start[:2], atol=1e-9)
    np.testing.assert_allclose([sm["x"][-1], sm["y"][-1]], scenario.robot.goal, atol=1e-9)
    assert np.all(np.diff(sm["s"]) > 0)
    assert np.allclose(np.diff(sm["s"]), P.planner.path_spacing, rtol=0.2)


GAP = """
world:
  bounds: [0, 0, 10, 8]
  walls: true
  boxes:
    - {center: [5.0, 2.25], size: [0.3, 4.5]}   # a wall from y = 0 to 4.5
    - {center: [5.0, 7.0], size: [0.3, 2.0]}    # and from 6.0 to 8: the gap is y in [4.5, 6]
robot: {start: [1.0, 2.0, 0.0], goal: [9.0, 2.0]}
"""


ENCLOSED = """
world:
  bounds: [0, 0, 10, 8]
  walls: true
  boxes:
    - {center: [8.0, 5.2], size: [2.0, 0.2]}
    - {center: [8.0, 2.8], size: [2.0, 0.2]}
    - {center: [6.9, 4.0], size: [0.2, 2.6]}
    - {center: [9.1, 4.0], size: [0.2, 2.6]}
robot: {start: [1.0, 4.0, 0.0], goal: [8.0, 4.0]}
"""


CLUTTER = """
world:
  bounds: [0, 0, 10, 8]
  walls: true
  boxes:
    - {center: [3.0, 3.0], size: [1.0, 1.6], yaw: 0.3}
    - {center: [3.2, 6.2], size: [0.8, 0.8]}
    - {center: [6.0, 4.6], size: [1.4, 0.6], yaw: -0.5}
    - {center: [7.4, 1.8], size: [0.6, 1.2]}
  cylinders: [{center: [5.0, 2.0], radius: 0.4}, {center: [8.0, 6.0], radius: 0.3}]
robot: {start: [1.0, 1.0, 0.5], goal: [9.0, 7.0]}
"""


# --- system --------------------------------------------------------------------------------


def map_of(scenario, extra=None) -> StaticMap:
    cmap = rasterize(lambda p: static_distance(scenario, p), scenario.world.bounds, 0.05, 1.0)
    occ = cmap.distance == 0
    if extra is not None:
        occ |= extra(cmap)
    return StaticMap(cmap.origin, 0.05, np.where(occ, 3.0, -1.0), 0.5, t=0.0)


def _boxes_map(seed: int):
    """benchmarks/planner_vs_ompl.py's random map: 10 x 10 m, 15 boxes, no walls."""
    rng = np.random.default_rng(seed)
    boxes = []
    while len(boxes) < 15:
        c, size = rng.uniform(1.0, 9.0, 2), rng.uniform(0.4, 1.6, 2)
        if min(np.linalg.norm(c - [0.5, 0.5]), np.linalg.norm(c - [9.5, 9.5])) < 1.5:
            continue
        boxes.append(
            f"{{center: {c.tolist()}, size: {size.tolist()}, yaw: {rng.uniform(0, 3.14159)}}}"
        )
    return scenario_from_string(
        f"world: {{bounds: [0, 0, 10, 10], walls: false, boxes: [{', '.join(boxes)}]}}\n"
        "robot: {start: [0.5, 0.5, 0.785], goal: [9.5, 9.5]}\n"
    )


def _person_cells(cmap, centre, radius=0.25):
    X, Y = np.meshgrid(
        cmap.origin[0] + (np.arange(cmap.distance.shape[1]) + 0.5) * 0.05,
        cmap.origin[1] + (np.arange(cmap.distance.shape[0]) + 0.5) * 0.05,
    )
    return np.hypot(X - centre[0], Y - centre[1]) < radius


def _with_person(scenario, centre, t, owned=True) -> StaticMap:
    base = map_of(scenario, lambda cmap: _person_cells(cmap, centre))
    cmap = rasterize(lambda p: static_distance(scenario, p), scenario.world.bounds, 0.05, 1.0)
    owners = np.where(_person_cells(cmap, centre), 5, -1) if owned else None
    return StaticMap(base.origin, 0.05, base.log_odds, 0.5, t=t, owners=owners)


def _distance_to(path: Path, centre) -> float:
    return float(np.min(np.hypot(np.asarray(path.x) - centre[0], np.asarray(path.y) - centre[1])))


def _planner_on(static_map, pose, goal, params=P.planner, seed=0):
    """A planner with fixed inputs, advanced past its first update: (dut, context, simulator)."""
    dut = RRTStarPlanner(params, robot_radius=0.177, kappa_max=KAPPA, period=1 / 15, seed=seed)
    context = dut.CreateDefaultContext()
    dut.GetInputPort("robot_pose").FixValue(context, np.asarray(pose, float))
    dut.GetInputPort("goal").FixValue(context, np.asarray(goal, float))
    dut.GetInputPort("static_map").FixValue(context, static_map)
    sim = Simulator(dut, context)
    sim.AdvanceTo(0.01)
    return dut, context, sim


TWO_GAPS = scenario_from_string(
    "world: {bounds: [0, 0, 10, 8], walls: true, boxes: ["
    "{center: [5.0, 1.4], size: [0.2, 2.8]}, {center: [5.0, 6.0], size: [0.2, 1.2]}]}\n"
    "robot: {start: [1.0, 4.0, 0.0], goal: [9.0, 4.0]}\n"
)  # a wall across the room with a gap on the straight way (y 2.8-5.4) and one far off (6.6-8)


def _pocket():
    """A dead-end pocket 0.8 m wide, its end wall at x = 3.6; the robot at its end facing
    that wall 0.4 m ahead, the goal behind: (scenario, clearance map)."""
    s = scenario_from_string(
        "world: {bounds: [0, 0, 6, 4], walls: true, boxes: ["
        "{center: [3.7, 2.0], size: [0.2, 1.2]},"
        " {center: [2.8, 1.55], size: [1.6, 0.1]}, {center: [2.8, 2.45], size: [1.6, 0.1]}]}\n"
        "robot: {start: [3.2, 2.0, 0.0], goal: [1.0, 2.0]}\n"
    )
    return s, rasterize(lambda p: static_distance(s, p), s.world.bounds, 0.05, 0.5)


# --- geodesic bound, grid routes, stall ------------------------------------------------------

#: GAP's shortest way keeping dis_th, bounded above by one such path: to a point dis_th above
#: the wall's near top corner, along the wall's top, and down to the goal.
GAP_FEASIBLE = 2 * np.hypot(3.85, 2.5 + DIS_TH) + 0.3


def _gap_map():
    s = scenario_from_string(GAP)
    return s, rasterize(lambda p: static_distance(s, p), s.world.bounds, 0.05, 0.5)


NARROW = """
world:
  bounds: [0, 0, 10, 8]
  walls: true
  boxes:
    - {center: [5.0, 2.6], size: [0.3, 5.2]}    # a wall from y = 0 to 5.2
    - {center: [5.0, 7.0], size: [0.3, 2.0]}    # and from 6.0 to 8: a 0.8 m gap
robot: {start: [1.0, 2.0, 0.0], goal: [9.0, 2.0]}
"""


def _interior_clearance(report, scenario) -> float:
    """m, the exact clearance of a smoothed path beyond 0.5 m of its ends."""
    sm = report.result.smooth
    s = np.arange(0.5, sm["s"][-1] - 0.5, 0.01)
    pts = np.column_stack([np.interp(s, sm["s"], sm["x"]), np.interp(s, sm["s"], sm["y"])])
    return float(np.min(static_distance(scenario, pts)))


# --- where the path comes from, the informed rounds and their budget -------------------------


def _tree_edges(trees) -> set:
    """Every parent -> child edge of the trees, as rounded point pairs."""
    edges = set()
    for tree in trees:
        xy = np.round(tree.nodes, 9)
        for k in range(1, tree.n):
            edges.add((tuple(xy[tree.parent[k]]), tuple(xy[k])))
    return edges


def _plan_boxes(seed, map_seed=0, **overrides):
    s = _boxes_map(map_seed)
    cmap = sample_distance(lambda p: static_distance(s, p), [0, 0, 10, 10], 0.05, 0.5)
    params = dc.replace(P.planner, clearance_margin=0.1, **overrides)
    return plan_path(
        np.array([0.5, 0.5, np.pi / 4]), np.array([9.5, 9.5]), cmap, params, robot_radius=0.2,
        kappa_max=np.pi / 0.8, rng=rng_for(seed, "planner", 0), bounds=np.array([0, 0, 10, 10.0]),
    )  # fmt: skip


def _record_informed(monkeypatch):
    """Each informed draw as (c_best of the set, points drawn, the set)."""
    import drake_nav.algorithms.rrt_star as rrt

    draws = []
    original = rrt._InformedSet.__call__

    def call(self, n):
        pts = original(self, n)
        draws.append((self.c_best, pts, self))
        return pts

    monkeypatch.setattr(rrt._InformedSet, "__call__", call)
    return draws
