"""Algorithm 1's plan (rrt_star.plan_path): paths judged against the exact obstacles."""

import dataclasses as dc
import itertools

import numpy as np
import pytest
from planning_cases import (
    CLUTTER,
    DIS_TH,
    ENCLOSED,
    GAP,
    KAPPA,
    NARROW,
    TWO_GAPS,
    P,
    _boxes_map,
    _plan_boxes,
    _pocket,
    _tree_edges,
    _with_person,
    check_bounds,
)

from drake_nav import load_scenario, scenario_from_string
from drake_nav.algorithms.clearance import ClearanceMap, rasterize, sample_distance
from drake_nav.algorithms.kinematics import wrap_angle
from drake_nav.algorithms.rrt_problem import length_bound
from drake_nav.algorithms.rrt_star import grid_plan, plan_path, rrt_star
from drake_nav.algorithms.rrt_tree import STALL_ATTEMPTS
from drake_nav.planning import plan_on_scenario
from drake_nav.scenario import static_distance
from drake_nav.seeding import rng_for


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_empty_room_is_nearly_straight(seed):
    s = load_scenario("empty_room")
    report = plan_on_scenario(s, seed=seed)
    assert report.status == "ok"
    assert report.path_length <= 1.05 * s.start_goal_distance
    check_bounds(report, s)


@pytest.mark.parametrize("seed", [0, 3])
def test_wall_with_one_gap_goes_through_the_gap(seed):
    s = scenario_from_string(GAP)
    report = plan_on_scenario(s, seed=seed)
    assert report.status == "ok", report.result.reason
    sm = report.result.smooth
    crossing = np.argmin(np.abs(sm["x"] - 5.0))
    assert 4.5 + DIS_TH - 0.01 <= sm["y"][crossing] <= 6.0 - DIS_TH + 0.01
    check_bounds(report, s)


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
