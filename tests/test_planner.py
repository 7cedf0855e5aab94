"""RRTStarPlanner (paper Algorithm 1): geometry judged against the exact obstacles."""

import dataclasses as dc
import itertools
import json

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

import drake_nav.systems.planner
from drake_nav import load_scenario, scenario_from_string
from drake_nav.algorithms.kinematics import wrap_angle
from drake_nav.algorithms.rrt_star import (
    STALL_ATTEMPTS,
    ClearanceMap,
    GeodesicBound,
    fillet_path,
    grid_plan,
    grid_routes,
    length_bound,
    plan_path,
    rasterize,
    rrt_star,
    sample_distance,
    sample_ellipse,
)
from drake_nav.cli import main
from drake_nav.messages import Path, StaticMap
from drake_nav.params import Params
from drake_nav.planning import plan_on_scenario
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


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_empty_room_is_nearly_straight(seed):
    s = load_scenario("empty_room")
    report = plan_on_scenario(s, seed=seed)
    assert report.status == "ok"
    assert report.path_length <= 1.05 * s.start_goal_distance
    check_bounds(report, s)


GAP = """
world:
  bounds: [0, 0, 10, 8]
  walls: true
  boxes:
    - {center: [5.0, 2.25], size: [0.3, 4.5]}   # a wall from y = 0 to 4.5
    - {center: [5.0, 7.0], size: [0.3, 2.0]}    # and from 6.0 to 8: the gap is y in [4.5, 6]
robot: {start: [1.0, 2.0, 0.0], goal: [9.0, 2.0]}
"""


@pytest.mark.parametrize("seed", [0, 3])
def test_wall_with_one_gap_goes_through_the_gap(seed):
    s = scenario_from_string(GAP)
    report = plan_on_scenario(s, seed=seed)
    assert report.status == "ok", report.result.reason
    sm = report.result.smooth
    crossing = np.argmin(np.abs(sm["x"] - 5.0))
    assert 4.5 + DIS_TH - 0.01 <= sm["y"][crossing] <= 6.0 - DIS_TH + 0.01
    check_bounds(report, s)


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


def test_walled_off_goal_is_no_path_without_sampling():
    """The connectivity check answers before any tree grows (no samples, no nodes)."""
    report = plan_on_scenario(scenario_from_string(ENCLOSED))
    assert report.status == "no_path"
    assert "not connected" in report.result.reason
    assert report.result.samples == 0 and report.result.nodes_used == 0


def test_start_or_goal_inside_an_obstacle():
    s = load_scenario("empty_room")
    cmap = rasterize(lambda p: static_distance(s, p), s.world.bounds, 0.05)
    # A post under the goal and one under the start (drawn into the map only: a scenario
    # file with these would not load).
    occ = cmap.distance == 0
    for xy in ([9.0, 4.0], [1.0, 4.0]):
        ij = np.floor((np.array(xy) - cmap.origin) / cmap.resolution).astype(int)
        occ[ij[1] - 2 : ij[1] + 3, ij[0] - 2 : ij[0] + 3] = True
    blocked = ClearanceMap.from_occupancy(occ, cmap.origin, cmap.resolution)
    kwargs = dict(robot_radius=0.177, kappa_max=KAPPA, rng=rng_for(0, "planner", 0))
    r = plan_path(np.array([1.0, 4.0, 0.0]), np.array([5.0, 4.0]), blocked, P.planner, **kwargs)
    assert r.status == "start_in_obstacle" and r.samples == 0
    r = plan_path(np.array([5.0, 4.0, 0.0]), np.array([9.0, 4.0]), blocked, P.planner, **kwargs)
    assert r.status == "goal_in_obstacle" and r.samples == 0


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


@pytest.mark.parametrize("seed", range(5))
def test_every_path_holds_its_bounds_in_clutter(seed):
    s = scenario_from_string(CLUTTER)
    report = plan_on_scenario(s, seed=seed)
    assert report.status == "ok", report.result.reason
    check_bounds(report, s)
    assert report.planning_time_s < 1.0


def test_same_seed_same_path():
    s = scenario_from_string(CLUTTER)
    a, b, c = (plan_on_scenario(s, seed=k) for k in (4, 4, 5))
    np.testing.assert_array_equal(a.result.raw, b.result.raw)
    np.testing.assert_array_equal(a.result.smooth["x"], b.result.smooth["x"])
    for tree_a, tree_b in zip(a.result.trees, b.result.trees, strict=True):
        np.testing.assert_array_equal(tree_a.nodes[: tree_a.n], tree_b.nodes[: tree_b.n])
    # Another seed grows other trees (the path may still be the same: here the grid route,
    # which no seed changes, is the shortest candidate).
    assert not np.array_equal(a.result.trees[-1].nodes[:20], c.result.trees[-1].nodes[:20])


def test_ellipse_samples_are_inside_and_fill_it():
    rng = np.random.default_rng(0)
    start, goal, c_best = np.array([1.0, 1.0]), np.array([5.0, 4.0]), 6.0
    pts = sample_ellipse(rng, start, goal, c_best, 20000)
    foci = np.linalg.norm(pts - start, axis=1) + np.linalg.norm(pts - goal, axis=1)
    assert np.all(foci <= c_best + 1e-9)  # inside: the sum of distances to the foci <= c_best
    # Uniform in area: the inner ellipse of half the area holds about half the samples.
    c_min = 5.0
    a, b = c_best / 2, np.sqrt(c_best**2 - c_min**2) / 2
    centre = (start + goal) / 2
    u = (goal - start) / c_min
    local = np.column_stack([(pts - centre) @ u, (pts - centre) @ np.array([-u[1], u[0]])])
    inner = (local[:, 0] / a) ** 2 + (local[:, 1] / b) ** 2 <= 0.5
    assert np.mean(inner) == pytest.approx(0.5, abs=0.02)


# --- system --------------------------------------------------------------------------------


def map_of(scenario, extra=None) -> StaticMap:
    cmap = rasterize(lambda p: static_distance(scenario, p), scenario.world.bounds, 0.05, 1.0)
    occ = cmap.distance == 0
    if extra is not None:
        occ |= extra(cmap)
    return StaticMap(cmap.origin, 0.05, np.where(occ, 3.0, -1.0), 0.5, t=0.0)


def test_planner_system_plans_and_replans_when_blocked():
    s = load_scenario("empty_room")
    dut = RRTStarPlanner(P.planner, 0.177, KAPPA, 1 / 15, seed=0)
    context = dut.CreateDefaultContext()
    dut.GetInputPort("robot_pose").FixValue(context, np.array(s.robot.start))
    dut.GetInputPort("goal").FixValue(context, np.array(s.robot.goal))
    dut.GetInputPort("static_map").FixValue(context, map_of(s))
    sim = Simulator(dut, context)
    sim.AdvanceTo(0.01)
    path: Path = dut.GetOutputPort("path").Eval(context)
    assert path.status == "ok" and path.length <= 1.05 * 8.0
    np.testing.assert_allclose([path.x[-1], path.y[-1]], s.robot.goal, atol=1e-9)
    sim.AdvanceTo(0.5)  # nothing changed: no new plan
    assert dut.GetOutputPort("planner_stats").Eval(context).plans == 1

    def post(cmap):  # a newly mapped post right on the path at x = 5
        X, Y = np.meshgrid(
            cmap.origin[0] + (np.arange(cmap.distance.shape[1]) + 0.5) * 0.05,
            cmap.origin[1] + (np.arange(cmap.distance.shape[0]) + 0.5) * 0.05,
        )
        return np.hypot(X - 5.0, Y - np.interp(5.0, path.x, path.y)) < 0.3

    blocked = map_of(s, post)
    blocked = StaticMap(blocked.origin, 0.05, blocked.log_odds, 0.5, t=0.5)
    dut.GetInputPort("static_map").FixValue(context, blocked)
    sim.AdvanceTo(0.6)
    stats = dut.GetOutputPort("planner_stats").Eval(context)
    new: Path = dut.GetOutputPort("path").Eval(context)
    assert stats.plans == 2 and stats.reasons == ("first", "blocked")
    assert new.status == "ok", new.reason
    y_at_post = np.interp(5.0, new.x, new.y)
    old_y = np.interp(5.0, path.x, path.y)
    assert abs(y_at_post - old_y) > 0.3 + DIS_TH - 0.05  # around the post
    assert stats.last_ms > 0


def test_planner_waits_for_a_map_and_ignores_a_nan_pose():
    dut = RRTStarPlanner(P.planner, 0.177, KAPPA, 1 / 15)
    context = dut.CreateDefaultContext()
    dut.GetInputPort("robot_pose").FixValue(context, np.array([np.nan, 1.0, 0.0]))
    dut.GetInputPort("goal").FixValue(context, np.array([5.0, 5.0]))
    dut.GetInputPort("static_map").FixValue(context, map_of(load_scenario("empty_room")))
    Simulator(dut, context).AdvanceTo(0.2)
    assert dut.GetOutputPort("path").Eval(context).status == "none"


def test_planner_in_the_navigation_diagram():
    """Diagram: the full stack on head_on; the first plan clears the true geometry."""
    from drake_nav.navigation import build_navigation_diagram

    s = load_scenario("head_on")
    nav = build_navigation_diagram(s, "gvo_rrt")
    sim = Simulator(nav.diagram)
    sim.AdvanceTo(0.5)
    planner = nav.planner
    path = planner.GetOutputPort("path").Eval(planner.GetMyContextFromRoot(sim.get_context()))
    assert path.status == "ok", path.reason
    xy = np.column_stack([path.x, path.y])
    assert np.min(static_distance(s, xy)) > 0.177
    assert path.t == pytest.approx(0.003, abs=1e-6)  # planned on the first scan's map


# --- CLI -------------------------------------------------------------------------------------


def test_cli_plan_json_and_plot(tmp_path, capsys):
    plot = tmp_path / "plan.png"
    assert main(["plan", "head_on", "--seed", "2", "--json", "--plot", str(plot)]) == 0
    info = json.loads(capsys.readouterr().out)
    for key in (
        "status",
        "planning_time_s",
        "first_path_time_s",
        "path_length",
        "raw_path_length",
        "min_clearance",
        "max_curvature",
    ):
        assert key in info
    assert info["status"] == "ok" and info["path_length"] <= info["raw_path_length"] + 1e-9
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    "args,message",
    [
        (["--seed", "-3"], "--seed = -3: must be >= 0"),
        (["--plot", "x.jpg"], "--plot = 'x.jpg': must end in .png"),
    ],
)
def test_cli_plan_bad_arguments(args, message, capsys):
    assert main(["plan", "head_on", *args]) == 2
    assert message in capsys.readouterr().err


def test_cli_plan_reports_no_path(tmp_path, capsys):
    f = tmp_path / "enclosed.yaml"
    f.write_text(ENCLOSED)
    assert main(["plan", str(f), "--json"]) == 0  # no path is an answer, not an error
    info = json.loads(capsys.readouterr().out)
    assert info["status"] == "no_path" and info["path_length"] is None


@pytest.mark.parametrize("name", ["scene1", "scene2", "scene3", "scene4"])
def test_paper_scenes_load_and_plan(name):
    s = load_scenario(name)
    assert len(s.pedestrians) >= 1
    report = plan_on_scenario(s)
    assert report.status == "ok", report.result.reason
    check_bounds(report, s)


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


def test_a_route_too_tight_to_smooth_falls_back_to_the_first_pass():
    """Benchmark map 7 (clearance 0.3 m): the informed pass's route through narrow gaps left no
    spline or fillet within the bounds (it ended ``no_path``); the first pass's route does."""
    import dataclasses as dc

    s = _boxes_map(7)
    cmap = rasterize(lambda p: static_distance(s, p), [0, 0, 10, 10], 0.05, 0.5)
    params = dc.replace(P.planner, clearance_margin=0.1)
    r = plan_path(
        np.array([0.5, 0.5, np.pi / 4]),
        np.array([9.5, 9.5]),
        cmap,
        params,
        robot_radius=0.2,
        kappa_max=np.pi / 0.8,
        rng=rng_for(0, "planner", 0),
        bounds=np.array([0, 0, 10, 10.0]),
    )
    assert r.status == "ok", r.reason
    sm = r.smooth
    fine_s = np.arange(0.0, sm["s"][-1], 0.01)
    fine = np.column_stack(
        [np.interp(fine_s, sm["s"], sm["x"]), np.interp(fine_s, sm["s"], sm["y"])]
    )
    assert np.min(static_distance(s, fine)) > 0.3
    assert np.max(np.abs(sm["curvature"])) <= np.pi / 0.8


def test_goal_samples_land_on_the_goal_instead_of_circling_it():
    """A tree whose nodes near the goal point elsewhere must still reach it.

    Empty room, a goal 0.5 m to the robot's left (90 degrees off its yaw: beyond the 60 degree
    turn limit of a direct edge), a tenth of the samples at the goal (the first pass's bias).
    Steering every goal sample by the turn limit spirals nodes in around the goal, each
    pointing elsewhere (36 nodes within 5 cm of it in one of these trees before the fix); the
    tree must instead reach the goal, by a path whose every turn is under the limit.
    """
    from drake_nav.algorithms.rrt_star import rrt_star

    cmap = ClearanceMap.from_occupancy(np.zeros((80, 80), bool), np.array([-2.0, -2.0]), 0.05)
    goal = np.array([0.0, 0.5])
    angle_th = np.deg2rad(60.0)
    reached = 0
    for seed in range(10):
        rng = np.random.default_rng(seed)

        def sampler(n, rng=rng):
            pts = rng.uniform(-1.5, 1.5, (n, 2))
            pts[rng.uniform(size=n) < 0.1] = goal
            return pts

        tree, g = rrt_star(
            np.array([0.0, 0.0, 0.0]),
            goal,
            cmap,
            sampler,
            400,
            max_edge=0.6,
            dis_th=0.3,
            angle_th=angle_th,
        )
        if g < 0:
            continue
        reached += 1
        path = tree.path_to(g)
        np.testing.assert_allclose(path[-1], goal)
        headings = np.arctan2(*np.diff(path, axis=0).T[::-1])
        turns = wrap_angle(np.diff(np.concatenate([[0.0], headings])))
        assert np.max(np.abs(turns)) < angle_th
        # No pile of nodes on top of one another around the goal.
        near_goal = np.linalg.norm(tree.nodes[: tree.n] - goal, axis=1) < 0.05
        assert np.sum(near_goal) <= 3
    assert reached == 10


# --- the standing berth ----------------------------------------------------------------------


def test_berth_keeps_movable_cells_farther_by_exactly_the_berth():
    """min(d_fixed, d_person - berth), against the distances to the two discs' centres."""
    res, origin = 0.05, np.array([-1.0, -2.0])
    xs = origin[0] + (np.arange(120) + 0.5) * res
    ys = origin[1] + (np.arange(80) + 0.5) * res
    X, Y = np.meshgrid(xs, ys)
    fixed = np.hypot(X - 0.0, Y) <= 0.2
    person = np.hypot(X - 3.0, Y) <= 0.2
    plain = ClearanceMap.from_occupancy(fixed | person, origin, res)
    dut = plain.with_berth(person, 0.7)
    p = np.column_stack([np.linspace(0.5, 2.6, 30), np.full(30, 1.0)])
    to_fixed = np.hypot(p[:, 0], p[:, 1]) - 0.2
    to_person = np.hypot(p[:, 0] - 3.0, p[:, 1]) - 0.2
    expected = np.maximum(np.minimum(to_fixed, to_person - 0.7), 0.0)
    # Conservative by the grid: never more than the truth, at most ~2 cells less.
    got = dut.clearance(p)
    assert np.all(got <= expected + 1e-9)
    assert np.all(got >= expected - 2.5 * res)
    # No movable cell, or no berth: the map itself.
    assert plain.with_berth(np.zeros_like(person), 0.7) is plain
    assert plain.with_berth(person, 0.0) is plain
    with pytest.raises(ValueError, match=r"movable: shape \(80, 119\) differs"):
        plain.with_berth(person[:, :-1], 0.7)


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
    dut = RRTStarPlanner(params, 0.177, KAPPA, 1 / 15, seed=seed)
    context = dut.CreateDefaultContext()
    dut.GetInputPort("robot_pose").FixValue(context, np.asarray(pose, float))
    dut.GetInputPort("goal").FixValue(context, np.asarray(goal, float))
    dut.GetInputPort("static_map").FixValue(context, static_map)
    sim = Simulator(dut, context)
    sim.AdvanceTo(0.01)
    return dut, context, sim


def test_planner_keeps_the_berth_from_a_standing_person_and_replans_for_one():
    """A person stands 0.8 m (centre) beside the straight way. Mapped as a fixed obstacle
    (no owner), the path passes it by ~dis_th; mapped by a standing person's returns, the
    path keeps dis_th + standing_berth from its surface; a person mapped beside a path
    already planned makes a replan (reason "berth")."""
    s = load_scenario("empty_room")
    person = (5.0, 4.8)
    berth = 1.0
    params = dc.replace(P.planner, standing_berth=berth)
    surface = 0.25

    def plan(static_map):
        return _planner_on(static_map, s.robot.start, s.robot.goal, params)

    dut, context, _ = plan(_with_person(s, person, 0.0, owned=False))
    fixed = dut.GetOutputPort("path").Eval(context)
    assert fixed.status == "ok"
    assert _distance_to(fixed, person) - surface < DIS_TH + 0.5  # no berth for a fixed post

    dut, context, _ = plan(_with_person(s, person, 0.0))
    kept = dut.GetOutputPort("path").Eval(context)
    assert P.planner.standing_berth == berth  # the default
    off, off_context, _ = _planner_on(
        _with_person(s, person, 0.0),
        s.robot.start,
        s.robot.goal,
        dc.replace(P.planner, standing_berth=0.0),
    )
    unkept = off.GetOutputPort("path").Eval(off_context)
    assert _distance_to(unkept, person) - surface < DIS_TH + 0.5
    assert kept.status == "ok"
    assert _distance_to(kept, person) - surface > DIS_TH + berth - 0.1
    assert dut.GetOutputPort("planner_stats").Eval(context).berths == (True,)

    dut, context, sim = plan(map_of(s))  # nobody there yet: straight
    straight = dut.GetOutputPort("path").Eval(context)
    assert abs(np.interp(5.0, straight.x, straight.y) - 4.0) < 0.1
    dut.GetInputPort("static_map").FixValue(context, _with_person(s, person, 0.5))
    sim.AdvanceTo(0.6)
    stats = dut.GetOutputPort("planner_stats").Eval(context)
    assert stats.reasons == ("first", "berth")
    replanned = dut.GetOutputPort("path").Eval(context)
    assert _distance_to(replanned, person) - surface > DIS_TH + berth - 0.1


def test_planner_drops_the_berth_where_no_path_keeps_it():
    """A goal 0.7 m from a standing person lies inside the berth: the plan is made without
    it (and said so in the stats), never a failure; its replan checks do not keep asking."""
    s = load_scenario("empty_room")
    person = (9.0, 4.7)
    params = dc.replace(P.planner, standing_berth=1.0)
    dut, context, sim = _planner_on(
        _with_person(s, person, 0.0), s.robot.start, s.robot.goal, params
    )
    path = dut.GetOutputPort("path").Eval(context)
    assert path.status == "ok", path.reason
    np.testing.assert_allclose([path.x[-1], path.y[-1]], s.robot.goal, atol=1e-9)
    assert _distance_to(path, person) - 0.25 > 0.177  # the plain clearance still holds
    sim.AdvanceTo(0.5)
    stats = dut.GetOutputPort("planner_stats").Eval(context)
    assert stats.berths == (False,) and stats.plans == 1


def test_planner_keeps_the_berth_only_within_its_detour_budget():
    """A person stands on the straight way. Around them the shortest way that keeps
    dis_th + berth (tangent, arc, tangent round a disc of radius R = 0.25 + dis_th + 1.0 from
    4 m either side) is 6.5% longer than the one that keeps dis_th: with a budget of 20% the
    plan keeps the berth, with none (berth_detour 1.0) it is made without it."""
    s = load_scenario("empty_room")
    person = (5.0, 4.0)

    def shortest_round(r, h=4.0):
        return 2 * np.sqrt(h * h - r * r) + r * (np.pi - 2 * np.arccos(r / h))

    def plan(detour):
        params = dc.replace(P.planner, standing_berth=1.0, berth_detour=detour)
        dut, context, _ = _planner_on(
            _with_person(s, person, 0.0), s.robot.start, s.robot.goal, params
        )
        path = dut.GetOutputPort("path").Eval(context)
        assert path.status == "ok", path.reason
        length = float(np.sum(np.hypot(np.diff(path.x), np.diff(path.y))))
        return path, length, dut.GetOutputPort("planner_stats").Eval(context).berths

    wide = shortest_round(0.25 + DIS_TH + 1.0)
    assert wide / shortest_round(0.25 + DIS_TH) < 1.07
    kept, kept_length, berths = plan(1.2)
    assert berths == (True,)
    assert _distance_to(kept, person) - 0.25 > DIS_TH + 1.0 - 0.1
    assert kept_length >= wide - 0.05  # no shorter than the shortest way that keeps it
    dropped, dropped_length, berths = plan(1.0)
    assert berths == (False,)
    assert DIS_TH - 0.05 < _distance_to(dropped, person) - 0.25 < DIS_TH + 0.5
    assert dropped_length < kept_length
    with pytest.raises(ValueError, match="berth_detour"):
        dc.replace(P.planner, berth_detour=0.9)


TWO_GAPS = scenario_from_string(
    "world: {bounds: [0, 0, 10, 8], walls: true, boxes: ["
    "{center: [5.0, 1.4], size: [0.2, 2.8]}, {center: [5.0, 6.0], size: [0.2, 1.2]}]}\n"
    "robot: {start: [1.0, 4.0, 0.0], goal: [9.0, 4.0]}\n"
)  # a wall across the room with a gap on the straight way (y 2.8-5.4) and one far off (6.6-8)


def test_no_path_is_shorter_than_its_length_bound():
    """length_bound errs low: on the two-gap room and an empty room, each with a person
    standing by the straight way, with and without the person's berth, every path plan_path
    returns (three seeds) is at least as long; and the bound is more than the straight line
    where the berth closes the near gap (the way round is through the far one)."""
    person = (5.0, 3.6)
    bounds = {}
    for s in (TWO_GAPS, load_scenario("empty_room")):
        sm = _with_person(s, person, 0.0)
        plain = ClearanceMap.from_occupancy(sm.occupied(), sm.origin, sm.resolution)
        berth = plain.with_berth(sm.free_person_occupied(0.2), 1.0)
        start, goal = np.asarray(s.robot.start, float), np.asarray(s.robot.goal, float)
        for name, cmap in (("plain", plain), ("berth", berth)):
            bound = length_bound(start, goal, cmap, P.planner, robot_radius=0.177)
            bounds[s is TWO_GAPS, name] = bound
            for seed in range(3):
                r = plan_path(
                    start, goal, cmap, P.planner, robot_radius=0.177, kappa_max=KAPPA,
                    rng=np.random.default_rng(seed),
                )  # fmt: skip
                assert r.status == "ok", r.reason
                assert float(r.smooth["s"][-1]) >= bound
    straight = float(np.hypot(*(np.asarray(TWO_GAPS.robot.goal) - TWO_GAPS.robot.start[:2])))
    assert bounds[True, "berth"] > 1.1 * straight
    assert bounds[True, "plain"] <= straight + 1e-9


def test_planner_skips_a_berth_search_that_could_not_be_within_its_budget(monkeypatch):
    """A person stands in the gap on the straight way; kept 1 m off, the only way is the far
    gap (about 10.2 m against 8.0). length_bound says so before the search: the planner makes
    the plain plan only (one search, not two) and takes it, the decision the two searches make
    (the berth plan, searched here with the same draws, is more than berth_detour times the
    plain one)."""
    person = (5.0, 3.6)
    sm = _with_person(TWO_GAPS, person, 0.0)
    params = dc.replace(P.planner, standing_berth=1.0)
    calls = []
    real = drake_nav.systems.planner.plan_path

    def counted(*args, **kwargs):
        calls.append(args[2])
        return real(*args, **kwargs)

    monkeypatch.setattr(drake_nav.systems.planner, "plan_path", counted)
    dut, context, _ = _planner_on(sm, TWO_GAPS.robot.start, TWO_GAPS.robot.goal, params)
    path = dut.GetOutputPort("path").Eval(context)
    stats = dut.GetOutputPort("planner_stats").Eval(context)
    assert path.status == "ok" and stats.berths == (False,)
    assert len(calls) == 1
    plain = ClearanceMap.from_occupancy(sm.occupied(), sm.origin, sm.resolution)
    berth = plain.with_berth(sm.free_person_occupied(0.2), 1.0)

    def search(cmap):
        return real(
            np.asarray(TWO_GAPS.robot.start, float), np.asarray(TWO_GAPS.robot.goal, float),
            cmap, params, robot_radius=0.177, kappa_max=KAPPA, rng=rng_for(0, "planner", 0),
        )  # fmt: skip

    p, b = search(plain), search(berth)
    assert b.status == "ok" and p.status == "ok"
    assert b.smooth["s"][-1] > params.berth_detour * p.smooth["s"][-1]
    np.testing.assert_allclose(path.x, p.smooth["x"])
    assert _distance_to(path, person) - 0.25 < 1.0  # through the near gap, past the person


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


def test_a_tree_that_cannot_grow_stops_drawing_samples():
    """The pocket, the robot facing its end wall 0.4 m ahead: within the turn limit no
    edge leaves the root. Every sample then fails and changes nothing, so the growth ends
    after max(2 x budget, STALL_ATTEMPTS) of them in a row, not after 20 x budget (which took
    7 s in a replan of the paper's scene3)."""
    _, cmap = _pocket()
    rng = np.random.default_rng(3)
    drawn = []

    def sampler(n):
        drawn.append(n)
        return rng.uniform([0.0, 0.0], [6.0, 4.0], (n, 2))

    budget = 1500
    tree, goal = rrt_star(
        np.array([3.2, 2.0, 0.0]),
        np.array([1.0, 2.0]),
        cmap,
        sampler,
        budget,
        max_edge=0.6,
        dis_th=DIS_TH,
        angle_th=np.deg2rad(60.0),
    )
    assert goal < 0 and tree.n < 20  # boxed in: a few nodes of a few cm at most
    stall = max(2 * budget, STALL_ATTEMPTS)
    assert stall <= sum(drawn) <= stall + 20 * 256  # the last growth within the first batches
    assert sum(drawn) < 20 * budget / 4


def test_a_robot_facing_a_wall_turns_in_place_where_no_path_leaves_ahead():
    """At rest at the end of a dead-end pocket 0.8 m wide, facing its end wall 0.4 m ahead,
    the goal behind. Within the 60 degree turn limit of its heading no edge leaves (no room
    to turn), so the plan fails as the paper's would; with the first edge free the robot
    turns in place and every later turn keeps the limit. The system does so on its own and
    says so in its stats."""
    s, cmap = _pocket()
    pose = np.array([3.2, 2.0, 0.0])
    kwargs = dict(robot_radius=0.177, kappa_max=KAPPA, bounds=np.array(s.world.bounds))
    angle_th = np.deg2rad(P.planner.angle_th_deg)
    plain = [
        plan_path(pose, s.robot.goal, cmap, P.planner, rng=rng_for(k, "planner", 0), **kwargs)
        for k in range(8)
    ]
    # (A tree may still turn round on edges of a few cm, each under the limit: rarely.)
    assert sum(r.status == "ok" for r in plain) <= 2
    for k in range(8):
        r = plan_path(
            pose,
            s.robot.goal,
            cmap,
            P.planner,
            rng=rng_for(k, "planner", 0),
            turn_in_place=True,
            **kwargs,
        )
        assert r.status == "ok", r.reason
        headings = np.arctan2(*np.diff(r.raw, axis=0).T[::-1])
        assert np.all(np.abs(wrap_angle(np.diff(headings))) < angle_th)
        sm = r.smooth
        xy = np.column_stack([sm["x"], sm["y"]])
        assert np.min(static_distance(s, xy)) > 0.177
        np.testing.assert_allclose(xy[-1], s.robot.goal, atol=1e-9)

    # The system, with a seed whose plain plan on its map fails.
    static_map = map_of(s)
    grid = ClearanceMap.from_occupancy(static_map.occupied(), static_map.origin, 0.05)
    first = plan_path(
        pose,
        s.robot.goal,
        grid,
        P.planner,
        robot_radius=0.177,
        kappa_max=KAPPA,
        rng=rng_for(1, "planner", 0),
    )
    assert first.status == "no_path"
    dut, context, _ = _planner_on(static_map, pose, s.robot.goal, seed=1)
    assert dut.GetOutputPort("path").Eval(context).status == "ok"
    assert dut.GetOutputPort("planner_stats").Eval(context).turns == (True,)


# --- geodesic bound, grid routes, stall ------------------------------------------------------

#: GAP's shortest way keeping dis_th, bounded above by one such path: to a point dis_th above
#: the wall's near top corner, along the wall's top, and down to the goal.
GAP_FEASIBLE = 2 * np.hypot(3.85, 2.5 + DIS_TH) + 0.3


def _gap_map():
    s = scenario_from_string(GAP)
    return s, rasterize(lambda p: static_distance(s, p), s.world.bounds, 0.05, 0.5)


def test_geodesic_bound_is_admissible_and_sees_the_wall():
    s, cmap = _gap_map()
    start, goal = np.array(s.robot.start[:2]), np.array(s.robot.goal)
    geo = GeodesicBound.build(cmap, start, goal, DIS_TH)
    # Never above a path that exists; far above the straight line (8 m, the ellipse's bound).
    assert 8.8 < geo.shortest <= GAP_FEASIBLE
    in_gap = np.array([5.0, 5.25])  # a straight path through it keeps > dis_th
    assert geo.bound(in_gap)[0] <= np.linalg.norm(in_gap - start) + np.linalg.norm(goal - in_gap)
    behind = np.array([4.0, 1.0])  # below the gap, on the start's side: a path there turns back
    euclid = np.linalg.norm(behind - start) + np.linalg.norm(goal - behind)
    assert geo.bound(behind)[0] > euclid + 1.0
    assert np.isinf(geo.bound(np.array([5.0, 2.0]))[0])  # inside the wall
    assert np.isinf(geo.bound(np.array([50.0, 2.0]))[0])  # off the map


def test_grid_routes_go_through_the_gap_and_keep_their_threshold():
    s, cmap = _gap_map()
    start, goal = np.array(s.robot.start[:2]), np.array(s.robot.goal)
    tight, roomy, shut = grid_routes(cmap, start, goal, [(DIS_TH, 0.0), (DIS_TH, 0.3), (0.8, 0.0)])
    for route in (tight, roomy):
        np.testing.assert_allclose(route[0], start)
        np.testing.assert_allclose(route[-1], goal)
        assert np.all(cmap.clearance(route[1:-1]) > DIS_TH)
        crossing = route[np.argmin(np.abs(route[:, 0] - 5.0))]
        assert 4.5 < crossing[1] < 6.0
    lengths = [np.sum(np.linalg.norm(np.diff(r, axis=0), axis=1)) for r in (tight, roomy)]
    assert lengths[0] <= 1.1 * GAP_FEASIBLE
    # Inflation keeps the roomy route away from the wall's corners where it can.
    assert np.min(static_distance(s, roomy)) > np.min(static_distance(s, tight))
    assert shut is None  # a 1.5 m gap cannot keep 0.8 m from both sides
    enclosed = scenario_from_string(ENCLOSED)
    e_map = rasterize(lambda p: static_distance(enclosed, p), enclosed.world.bounds, 0.05, 0.5)
    assert grid_routes(e_map, np.array([1.0, 4.0]), np.array([8.0, 4.0]), [(DIS_TH, 0)]) == [None]


NARROW = """
world:
  bounds: [0, 0, 10, 8]
  walls: true
  boxes:
    - {center: [5.0, 2.6], size: [0.3, 5.2]}    # a wall from y = 0 to 5.2
    - {center: [5.0, 7.0], size: [0.3, 2.0]}    # and from 6.0 to 8: a 0.8 m gap
robot: {start: [1.0, 2.0, 0.0], goal: [9.0, 2.0]}
"""


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_narrow_gap_is_found_and_the_path_is_near_the_shortest(seed):
    """A 0.8 m gap (2 dis_th + 0.25 m) at the far end of a wall: the plan goes through it and
    stays within 5% of the shortest way (bounded above by a path along the wall's top, as
    GAP_FEASIBLE). (The RRT* alone: 10.82-11.23 m over 10 seeds; the earlier tree, before the
    informed rounds and reachable steering, 10.86-12.6 m.)"""
    s = scenario_from_string(NARROW)
    report = plan_on_scenario(s, seed=seed)
    assert report.status == "ok", report.result.reason
    check_bounds(report, s)
    sm = report.result.smooth
    crossing = np.argmin(np.abs(sm["x"] - 5.0))
    assert 5.2 + DIS_TH - 0.01 <= sm["y"][crossing] <= 6.0 - DIS_TH + 0.01
    shortest_above = 2 * np.hypot(3.85, 3.2 + DIS_TH) + 0.3
    assert report.path_length <= 1.05 * shortest_above
    assert report.planning_time_s < 1.0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_without_the_additions_the_planner_is_the_papers(seed):
    """Every addition off: one first pass and one informed pass, both RRT* trees, the informed
    ellipse that of c_best (the first path after its shortcut: Algorithm 1's matrix), edges
    within max_edge; the same bounds hold."""
    s = scenario_from_string(CLUTTER)
    params = P.planner.as_paper()
    s = dc.replace(s, params=dc.replace(s.params, planner=params))
    report = plan_on_scenario(s, seed=seed)
    assert report.status == "ok", report.result.reason
    assert report.source in ("rrt_first", "rrt_informed")
    check_bounds(report, s)
    first, informed = report.result.trees
    centre, a, b, angle = report.result.ellipse
    start, goal = np.array(s.robot.start[:2]), np.array(s.robot.goal)
    c_best = report.result.c_best
    assert a == pytest.approx(c_best / 2)
    assert b == pytest.approx(np.sqrt(c_best**2 - np.sum((goal - start) ** 2)) / 2)
    np.testing.assert_allclose(centre, (start + goal) / 2)
    for tree in (first, informed):
        child = np.arange(1, tree.n)
        edges = np.linalg.norm(tree.nodes[child] - tree.nodes[tree.parent[child]], axis=1)
        assert np.all(edges <= P.planner.max_edge + 1e-9)
    # Informed nodes are samples inside the ellipse, or samples moved toward a node inside it
    # (in distance only, the paper's "adjust"): inside it too (it is convex); the goal node
    # sits on its boundary.
    u = np.array([np.cos(angle), np.sin(angle)])
    rel = informed.nodes[1:] - centre
    inside = (rel @ u / a) ** 2 + (rel @ np.array([-u[1], u[0]]) / b) ** 2
    assert np.all(inside <= 1.0 + 1e-6)


def test_a_stalled_robot_replans_from_where_it_stands():
    s = load_scenario("empty_room")
    params = dc.replace(P.planner, stall_time=1.0)
    dut, context, sim = _planner_on(map_of(s), s.robot.start, s.robot.goal, params)
    sim.AdvanceTo(0.8)
    moved = np.array(s.robot.start, float)
    moved[0] += 0.3  # it moves on 0.3 m
    dut.GetInputPort("robot_pose").FixValue(context, moved)
    sim.AdvanceTo(1.7)  # moved at 0.8 s: not stalled yet
    assert dut.GetOutputPort("planner_stats").Eval(context).reasons == ("first",)
    sim.AdvanceTo(2.0)  # then still for more than 1 s
    stats = dut.GetOutputPort("planner_stats").Eval(context)
    assert stats.reasons == ("first", "stalled")
    path = dut.GetOutputPort("path").Eval(context)
    np.testing.assert_allclose([path.x[0], path.y[0]], moved[:2], atol=1e-9)
    sim.AdvanceTo(2.6)  # the stall clock restarted with the plan
    assert dut.GetOutputPort("planner_stats").Eval(context).plans == 2


def _interior_clearance(report, scenario) -> float:
    """m, the exact clearance of a smoothed path beyond 0.5 m of its ends."""
    sm = report.result.smooth
    s = np.arange(0.5, sm["s"][-1] - 0.5, 0.01)
    pts = np.column_stack([np.interp(s, sm["s"], sm["x"]), np.interp(s, sm["s"], sm["y"])])
    return float(np.min(static_distance(scenario, pts)))


def test_a_roomier_route_within_two_percent_is_preferred(monkeypatch):
    """GAP (a wall at x = 5 with a gap for y in [4.5, 6]): two routes through the gap, level
    from x = 4 to 6, one 2 cm above dis_th over the gap's lower edge, one 0.42 m above it, 1.6%
    longer (by hand: 2 hypot(3, y - 2) + 2). The roomier one is smoothed and returned; with no
    tolerance (0), the shorter. Judged by the exact geometry."""
    import drake_nav.algorithms.rrt_star as rrt

    s = scenario_from_string(GAP)
    cmap = sample_distance(lambda p: static_distance(s, p), s.world.bounds, 0.05)
    start, goal = np.array([1.0, 2.0]), np.array([9.0, 2.0])

    def route(y):
        chain = np.array([start, [4.0, y], [6.0, y], goal])
        return rrt._Route(chain, chain, DIS_TH, chain, "rrt_informed")

    tight, roomy = route(4.5 + DIS_TH + 0.02), route(4.92)
    assert roomy.length == pytest.approx(1.016 * tight.length, abs=0.002 * tight.length)
    problem = rrt._problem(
        np.array([*start, 0.0]), goal, cmap, P.planner, P.platform.robot_radius, KAPPA,
        rng_for(0, "planner", 0), None, False,
    )  # fmt: skip
    picks = {}
    for tolerance in (0.02, 0.0):
        monkeypatch.setattr(rrt, "ROOM_TOLERANCE", tolerance)
        smooth, picked = rrt._smooth_routes(problem, [tight, roomy])
        fine = np.column_stack([smooth["x"], smooth["y"]])
        inner = (smooth["s"] > 0.5) & (smooth["s"] < smooth["s"][-1] - 0.5)
        picks[tolerance] = (picked, float(np.min(static_distance(s, fine[inner]))))
    assert picks[0.02][0] is roomy and picks[0.0][0] is tight
    assert picks[0.02][1] >= picks[0.0][1] + 0.05


def test_a_map_of_known_geometry_is_a_tighter_lower_bound():
    """`sample_distance` (the exact distance at each cell centre, slack 0.71 cells) and the
    occupancy map (`rasterize`, slack 1.42 cells) never say more than the exact clearance
    (20,000 random points); the first is at most 1.42 cells (0.71 to the centre, 0.71 of
    slack) below it, and on average more than a cell above the occupancy map."""
    s = scenario_from_string(CLUTTER)
    exact = lambda p: static_distance(s, p)  # noqa: E731
    known = sample_distance(exact, s.world.bounds, 0.05)
    occupancy = rasterize(exact, s.world.bounds, 0.05)
    pts = np.random.default_rng(0).uniform([0.0, 0.0], [10.0, 8.0], (20000, 2))
    truth = np.maximum(exact(pts), 0.0)
    got, occ = known.clearance(pts), occupancy.clearance(pts)
    assert np.all(got <= truth) and np.all(occ <= truth)
    away = truth > 0.2
    assert np.max(truth[away] - got[away]) <= 1.4143 * 0.05
    assert np.mean(got[away] - occ[away]) > 0.05
    assert known.clearance_at(*pts[7]) == got[7]
    with pytest.raises(ValueError, match="distance: must be a 2-D array of finite"):
        ClearanceMap.from_distance(np.full((3, 3), np.nan), [0.0, 0.0], 0.05)


@pytest.mark.parametrize("text", [GAP, CLUTTER])
def test_every_step_of_a_grid_route_keeps_its_threshold(text):
    """A route's steps, not only its cells, keep the threshold on the map: a knight's move
    (1, 2) crosses two cells between its ends, and those count (checked every 5 mm, off the
    cell corners a diagonal touches)."""
    s = scenario_from_string(text)
    cmap = rasterize(lambda p: static_distance(s, p), s.world.bounds, 0.05, 0.5)
    start, goal = np.array(s.robot.start[:2]), np.array(s.robot.goal)
    variants = [(DIS_TH, 0.0), (DIS_TH, 0.1), (DIS_TH + 0.05, 0.1)]
    for (threshold, _), route in zip(
        variants, grid_routes(cmap, start, goal, variants), strict=True
    ):
        inner = route[1:-1]  # the ends are the start and goal, not cell centres
        a, b = inner[:-1], inner[1:]
        t = (np.arange(20) + 0.5) / 20
        pts = a[:, None, :] + (b - a)[:, None, :] * t[None, :, None]
        assert np.all(cmap.clearance(pts.reshape(-1, 2)) > threshold)


def test_a_fillet_keeps_corners_closer_than_its_merge_distance():
    """Two corners 0.3 m apart (a 20 degree turn each): with the merge distance of 2 cm the
    fillet keeps both and stays within radius (1 / cos(turn / 2) - 1) of the polyline; with
    the default (0.385 m at this radius) one corner is dropped and the path leaves it by
    more."""
    radius = 0.267
    turn = np.deg2rad(20.0)
    c1 = np.array([2.0, 0.0])
    c2 = c1 + 0.3 * np.array([np.cos(turn), np.sin(turn)])
    end = c2 + 2.0 * np.array([np.cos(2 * turn), np.sin(2 * turn)])
    poly = np.array([[0.0, 0.0], c1, c2, end])

    def off(path):  # largest distance from the fillet's points to the polyline
        p = np.column_stack([path["x"], path["y"]])
        d = np.full(len(p), np.inf)
        for a, b in itertools.pairwise(poly):
            t = np.clip((p - a) @ (b - a) / np.dot(b - a, b - a), 0.0, 1.0)
            d = np.minimum(d, np.linalg.norm(p - (a + t[:, None] * (b - a)), axis=1))
        return float(np.max(d))

    kept = fillet_path(poly, radius, 0.05, merge=0.02)
    merged = fillet_path(poly, radius, 0.05)
    assert off(kept) <= radius * (1.0 / np.cos(turn / 2) - 1.0) + 1e-3
    assert off(merged) > 2 * off(kept)
    assert np.max(np.abs(kept["curvature"])) <= 1.0 / radius + 1e-9


# --- where the path comes from, the informed rounds and their budget -------------------------


def _tree_edges(trees) -> set:
    """Every parent -> child edge of the trees, as rounded point pairs."""
    edges = set()
    for tree in trees:
        xy = np.round(tree.nodes, 9)
        for k in range(1, tree.n):
            edges.add((tuple(xy[tree.parent[k]]), tuple(xy[k])))
    return edges


@pytest.mark.parametrize("text", [GAP, NARROW, CLUTTER])
@pytest.mark.parametrize("seed", [0, 1])
def test_the_path_is_a_branch_of_an_rrt_star_tree(text, seed):
    """By default the path is the RRT*'s: its raw path runs from the root along parent ->
    child edges of one of the plan's trees to the goal node, and its source says which pass
    grew that tree (the first tree is the first pass's)."""
    s = scenario_from_string(text)
    report = plan_on_scenario(s, seed=seed)
    assert report.status == "ok"
    r = report.result
    assert r.source in ("rrt_first", "rrt_informed")
    raw = np.round(r.raw, 9)
    steps = {(tuple(a), tuple(b)) for a, b in itertools.pairwise(raw)}
    owners = [i for i, tree in enumerate(r.trees) if steps <= _tree_edges([tree])]
    assert owners, "the raw path is not a branch of any tree"
    assert (owners[0] == 0) == (r.source == "rrt_first")
    np.testing.assert_allclose(raw[0], s.robot.start[:2], atol=1e-9)
    np.testing.assert_allclose(raw[-1], s.robot.goal, atol=1e-9)


def test_grid_routes_are_a_switch_for_comparison():
    """planner.grid_route on: the shortest grid routes compete with the tree's paths (a grid
    route wins somewhere); grid_plan alone returns one, through NARROW's gap, shortcut and
    smoothed like the tree's paths, no shorter than the geodesic bound."""
    s = scenario_from_string(NARROW)
    with_grid = dc.replace(s, params=dc.replace(s.params, planner=dc.replace(
        P.planner, grid_route=True)))  # fmt: skip
    sources = {plan_on_scenario(with_grid, seed=k).source for k in range(3)}
    assert "grid" in sources
    cmap = sample_distance(lambda p: static_distance(s, p), s.world.bounds, 0.05)
    r = grid_plan(np.array(s.robot.start), np.array(s.robot.goal), cmap, P.planner,
                  robot_radius=P.platform.robot_radius, kappa_max=KAPPA)  # fmt: skip
    assert r.status == "ok" and r.source == "grid"
    sm = r.smooth
    crossing = np.argmin(np.abs(sm["x"] - 5.0))
    assert 5.2 + DIS_TH - 0.01 <= sm["y"][crossing] <= 6.0 - DIS_TH + 0.01
    bound = length_bound(np.array(s.robot.start), np.array(s.robot.goal), cmap, P.planner,
                         robot_radius=P.platform.robot_radius)  # fmt: skip
    assert sm["s"][-1] >= bound


def _plan_boxes(seed, map_seed=0, **overrides):
    s = _boxes_map(map_seed)
    cmap = sample_distance(lambda p: static_distance(s, p), [0, 0, 10, 10], 0.05, 0.5)
    params = dc.replace(P.planner, clearance_margin=0.1, **overrides)
    return plan_path(
        np.array([0.5, 0.5, np.pi / 4]), np.array([9.5, 9.5]), cmap, params, robot_radius=0.2,
        kappa_max=np.pi / 0.8, rng=rng_for(seed, "planner", 0), bounds=np.array([0, 0, 10, 10.0]),
    )  # fmt: skip


def test_more_informed_rounds_only_add_candidates():
    """The rounds share the first pass and the first round's draws: four rounds keep every
    candidate of one (their path is at most the roomy preference's tolerance longer, twice)
    and, over seeds on a cluttered map, make shorter paths."""
    one = [_plan_boxes(seed, informed_rounds=1) for seed in range(5)]
    four = [_plan_boxes(seed, informed_rounds=4) for seed in range(5)]
    for a, b in zip(one, four, strict=True):
        assert a.status == b.status == "ok"
        assert len(a.trees) == 2 and len(b.trees) == 5
        np.testing.assert_array_equal(a.trees[1].nodes, b.trees[1].nodes)
        assert b.smooth["s"][-1] <= 1.0404 * a.smooth["s"][-1]
    assert np.mean([b.smooth["s"][-1] for b in four]) < np.mean([a.smooth["s"][-1] for a in one])


def test_a_plan_draws_no_more_than_its_sample_budget():
    for budget in (600, 2000):
        for seed in range(3):
            r = _plan_boxes(seed, sample_budget=budget)
            assert r.samples <= budget
            assert r.status == "ok" or "sample_budget" in r.reason
    # Too few to find a path at all: said so.
    r = _plan_boxes(0, map_seed=7, sample_budget=100)
    assert r.status == "no_path" and "sample_budget (100 samples)" in r.reason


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


def test_the_informed_set_shrinks_with_the_trees_path(monkeypatch):
    """shrink_informed (levels off): within a round, the set's c_best never grows, and where
    the tree finds a way shorter than the first path (benchmark map 8: 16.3 m, then 14.6 m)
    it ends below the round's first; each draw lies in the ellipse of its c_best. Off, it
    stays."""
    draws = _record_informed(monkeypatch)
    _plan_boxes(0, map_seed=8, informed_rounds=1, geodesic_levels=False, shrink_informed=True)
    levels = [c for c, _, _ in draws]
    assert np.all(np.diff(levels) <= 0) and levels[-1] < 0.97 * levels[0]
    for c_best, pts, informed in draws:
        rel = pts - informed.centre
        u = informed.u
        a, b = c_best / 2, np.sqrt(c_best**2 - informed.c_min**2) / 2
        along, across = rel @ u, rel @ np.array([-u[1], u[0]])
        slack = informed.slack
        assert np.all((along / (a + slack)) ** 2 + (across / (b + slack)) ** 2 <= 1.0 + 1e-9)
    draws.clear()
    _plan_boxes(0, map_seed=8, informed_rounds=1, geodesic_levels=False, shrink_informed=False)
    assert len({c for c, _, _ in draws}) == 1


def test_the_informed_set_grows_from_the_shortest_corridor(monkeypatch):
    """geodesic_levels: a round's first draws come from where the geodesic bound is within
    LEVEL_START of its shortest path, then the level rises toward c_best; every draw lies
    where the bound admits a path no longer than its level."""
    import drake_nav.algorithms.rrt_star as rrt

    draws = _record_informed(monkeypatch)
    r = _plan_boxes(1, informed_rounds=1, shrink_informed=False)
    geo = draws[0][2].geo
    levels = np.array([c for c, _, _ in draws])
    assert levels[0] == pytest.approx(rrt.LEVEL_START * geo.shortest, rel=0.011)
    assert np.all(np.diff(levels) >= 0) and levels[-1] > levels[0] + 0.5 * (r.c_best - levels[0])
    for level, pts, _ in draws:
        assert np.all(geo.bound(pts) <= level)
