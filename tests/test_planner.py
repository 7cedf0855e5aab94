"""RRTStarPlanner, the system: replanning, the standing berth, turns in place, `drake-nav plan`."""

import dataclasses as dc
import json

import numpy as np
import pytest
from planning_cases import (
    DIS_TH,
    ENCLOSED,
    KAPPA,
    TWO_GAPS,
    P,
    _distance_to,
    _planner_on,
    _pocket,
    _with_person,
    check_bounds,
    map_of,
)
from pydrake.systems.analysis import Simulator

import drake_nav.systems.planner
from drake_nav import load_scenario
from drake_nav.algorithms.clearance import ClearanceMap, occupancy_clearance
from drake_nav.algorithms.kinematics import wrap_angle
from drake_nav.algorithms.rrt_star import plan_path
from drake_nav.cli import main
from drake_nav.messages import Path, StaticMap
from drake_nav.planning import plan_on_scenario
from drake_nav.scenario import static_distance
from drake_nav.seeding import rng_for
from drake_nav.systems.planner import RRTStarPlanner


def test_planner_system_plans_and_replans_when_blocked():
    s = load_scenario("empty_room")
    dut = RRTStarPlanner(P.planner, robot_radius=0.177, kappa_max=KAPPA, period=1 / 15, seed=0)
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


def _post_beside(s, path, x, gap):
    """The map of s with a post of radius 0.1 m whose centre is gap m beside the path at x."""

    def post(cmap):
        X, Y = np.meshgrid(
            cmap.origin[0] + (np.arange(cmap.distance.shape[1]) + 0.5) * 0.05,
            cmap.origin[1] + (np.arange(cmap.distance.shape[0]) + 0.5) * 0.05,
        )
        return np.hypot(X - x, Y - np.interp(x, path.x, path.y) - gap) < 0.1

    m = map_of(s, post)
    return StaticMap(m.origin, 0.05, m.log_odds, 0.5, t=0.5)


@pytest.mark.parametrize("lookahead", [2.0, None])
def test_a_far_cell_within_the_margin_waits_for_the_lookahead(lookahead):
    """A post mapped 6 m ahead, its clearance to the path between the robot radius and the
    replan limit (radius + half the margin): with the lookahead it is replanned only once the
    robot is within the lookahead of it; without, at once."""
    s = load_scenario("empty_room")
    params = dc.replace(P.planner, blocked_lookahead=lookahead)
    dut, context, sim = _planner_on(map_of(s), s.robot.start, s.robot.goal, params)
    path: Path = dut.GetOutputPort("path").Eval(context)
    assert path.status == "ok"
    limit = 0.177 + 0.5 * params.clearance_margin
    xy = np.column_stack([path.x, path.y])
    for gap in np.arange(0.25, 0.6, 0.01):  # the post nearest the path inside the band
        m = _post_beside(s, path, 7.0, gap)
        c = occupancy_clearance(m.occupied(), m.origin, m.resolution, xy)
        if 0.177 < np.min(c) < limit:
            break
    else:
        pytest.fail("no post clearance between the robot radius and the limit")
    assert np.min(c[path.x < 4.5]) >= limit  # (only the far part of the path is near it)
    dut.GetInputPort("static_map").FixValue(context, m)
    sim.AdvanceTo(0.2)
    stats = dut.GetOutputPort("planner_stats").Eval(context)
    if lookahead is None:
        assert stats.reasons == ("first", "blocked")
        return
    assert stats.reasons == ("first",)  # 6 m ahead: not yet
    pose = np.array([5.5, np.interp(5.5, path.x, path.y), 0.0])  # 1.5 m short of the post
    dut.GetInputPort("robot_pose").FixValue(context, pose)
    sim.AdvanceTo(0.3)
    assert dut.GetOutputPort("planner_stats").Eval(context).reasons == ("first", "blocked")


def test_a_far_cell_on_the_path_replans_at_once():
    """A post mapped on the path 6 m ahead (the path runs into it) replans at once, whatever
    the lookahead."""
    s = load_scenario("empty_room")
    params = dc.replace(P.planner, blocked_lookahead=2.0)
    dut, context, sim = _planner_on(map_of(s), s.robot.start, s.robot.goal, params)
    path: Path = dut.GetOutputPort("path").Eval(context)
    dut.GetInputPort("static_map").FixValue(context, _post_beside(s, path, 7.0, 0.0))
    sim.AdvanceTo(0.2)
    assert dut.GetOutputPort("planner_stats").Eval(context).reasons == ("first", "blocked")


def test_planner_waits_for_a_map_and_ignores_a_nan_pose():
    dut = RRTStarPlanner(P.planner, robot_radius=0.177, kappa_max=KAPPA, period=1 / 15)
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


def test_standing_floor_keeps_a_dropped_berth_s_floor_from_a_standing_person():
    """A person stands 0.6 m (centre) beside the straight way; with berth_detour 1.0 the
    berth is dropped. Without the floor the path passes within dis_th + 0.2 of their
    surface; with standing_floor 0.3 it keeps dis_th + 0.3 (less a cell) and says so."""
    s = load_scenario("empty_room")
    person, surface, floor = (5.0, 4.6), 0.25, 0.3

    def plan(**changes):
        params = dc.replace(P.planner, standing_berth=1.0, berth_detour=1.0, **changes)
        dut, context, _ = _planner_on(
            _with_person(s, person, 0.0), s.robot.start, s.robot.goal, params
        )
        path = dut.GetOutputPort("path").Eval(context)
        assert path.status == "ok", path.reason
        return path, dut.GetOutputPort("planner_stats").Eval(context)

    plain, stats = plan()
    assert stats.berths == (False,) and stats.floors == (False,)
    assert P.planner.standing_floor is None  # off by default
    assert _distance_to(plain, person) - surface < DIS_TH + 0.2
    floored, stats = plan(standing_floor=floor)
    assert stats.berths == (False,) and stats.floors == (True,)
    assert _distance_to(floored, person) - surface > DIS_TH + floor - 0.05
    np.testing.assert_allclose([floored.x[-1], floored.y[-1]], s.robot.goal, atol=1e-9)
    with pytest.raises(ValueError, match="standing_floor"):
        dc.replace(P.planner, standing_floor=0.0)


def test_standing_floor_lets_a_robot_standing_nearer_leave_no_nearer_than_it_stands():
    """The robot stands 0.42 m from a standing person's surface, short of dis_th + floor:
    the plan keeps the floor down to where the robot stands (never nearer than that), not
    the plain clearance; where it stands within dis_th, there is no floor left."""
    s = load_scenario("empty_room")
    person, surface = (5.0, 4.6), 0.25
    params = dc.replace(P.planner, standing_berth=1.0, berth_detour=1.0, standing_floor=0.3)
    start = np.array([4.7, 4.0, 0.0])
    gap = float(np.hypot(*(start[:2] - person))) - surface
    assert DIS_TH < gap < DIS_TH + 0.3
    dut, context, _ = _planner_on(_with_person(s, person, 0.0), start, s.robot.goal, params)
    path = dut.GetOutputPort("path").Eval(context)
    assert path.status == "ok", path.reason
    assert dut.GetOutputPort("planner_stats").Eval(context).floors == (True,)
    assert _distance_to(path, person) - surface > gap - 0.06
    near = np.array([4.8, 4.17, 0.0])  # within dis_th of the surface: no floor left
    assert 0.177 < np.hypot(*(near[:2] - person)) - surface < DIS_TH
    dut, context, _ = _planner_on(_with_person(s, person, 0.0), near, s.robot.goal, params)
    assert dut.GetOutputPort("path").Eval(context).status == "ok"
    assert dut.GetOutputPort("planner_stats").Eval(context).floors == (False,)


def test_the_berth_search_draws_its_share_of_the_replan_budget(monkeypatch):
    """A person on the straight way of an empty room, the berth kept (as above): the berth
    search is made with berth_share x sample_budget samples (3000 of 6000 by default, 1500
    with a quarter), and a share outside (0, 1] is refused by name."""
    s = load_scenario("empty_room")
    budgets = []
    real = drake_nav.systems.planner.plan_path

    def counted(*args, **kwargs):
        budgets.append(args[3].sample_budget)
        return real(*args, **kwargs)

    monkeypatch.setattr(drake_nav.systems.planner, "plan_path", counted)
    for share, expected in ((None, 3000), (0.25, 1500)):
        params = dc.replace(P.planner, standing_berth=1.0, berth_detour=1.2, sample_budget=6000)
        if share is not None:
            params = dc.replace(params, berth_share=share)
        budgets.clear()
        dut, context, _ = _planner_on(
            _with_person(s, (5.0, 4.0), 0.0), s.robot.start, s.robot.goal, params
        )
        stats = dut.GetOutputPort("planner_stats").Eval(context)
        assert stats.berths == (True,)
        assert budgets[0] == expected
    with pytest.raises(ValueError, match="berth_share"):
        dc.replace(P.planner, berth_share=0.0)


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


@pytest.mark.parametrize("own", [False, True])
def test_a_robot_nearer_a_wall_than_the_limit_is_not_blocked_by_itself(own):
    """The robot stands 0.20 m from the room's south wall (inside the replan limit, radius +
    half the margin = 0.227 m), the goal along the wall. Every path from there starts that
    near the wall (the start's threshold is the robot's own clearance): without
    ``blocked_own_clearance`` the planner replans "blocked" at every scan, the map unchanged;
    with it, not, and a post newly mapped on the path ahead still replans."""
    s = load_scenario("empty_room")
    m = map_of(s)
    column = np.column_stack([np.full(2001, 1.0), np.linspace(0.0, 1.0, 2001)])
    c = occupancy_clearance(m.occupied(), m.origin, m.resolution, column)
    pose, goal = np.array([*column[np.argmin(np.abs(c - 0.2))], 0.0]), np.array([9.0, 1.0])
    here = occupancy_clearance(m.occupied(), m.origin, m.resolution, pose[None, :2])[0]
    assert 0.177 < here < 0.227  # (the setup, on the map's cells)
    params = dc.replace(P.planner, blocked_own_clearance=own)
    dut, context, sim = _planner_on(m, pose, goal, params)
    path: Path = dut.GetOutputPort("path").Eval(context)
    assert path.status == "ok"
    sim.AdvanceTo(0.5)  # seven more scans, nothing changed
    reasons = dut.GetOutputPort("planner_stats").Eval(context).reasons
    if not own:
        assert reasons == ("first",) + ("blocked",) * 7
        return
    assert reasons == ("first",)
    dut.GetInputPort("static_map").FixValue(context, _post_beside(s, path, 5.0, 0.0))
    sim.AdvanceTo(0.6)
    assert dut.GetOutputPort("planner_stats").Eval(context).reasons == ("first", "blocked")
