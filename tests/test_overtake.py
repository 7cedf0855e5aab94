"""Passing a slower walker ahead (planner.overtake_lookahead): which walker, their ground, and
the planner's pass (FixValue -> the planner's update)."""

import dataclasses as dc

import numpy as np
import pytest
from planning_cases import KAPPA, P, map_of
from pydrake.systems.analysis import Simulator

from drake_nav import load_scenario, scenario_from_string
from drake_nav.algorithms.overtake import PASS_SPEED_RATIO, swept_cells, walker_to_pass
from drake_nav.messages import Path, Tracks
from drake_nav.systems.planner import RRTStarPlanner

RADIUS = 0.177
CRUISE = 0.5
LINE = np.column_stack([np.linspace(1.0, 9.0, 161), np.full(161, 4.0)])
S = np.linspace(0.0, 8.0, 161)


def _walker(x, y, vx, vy=0.0):
    return np.array([x, y, vx, vy])


@pytest.mark.parametrize(
    ("walker", "expected"),
    [
        (_walker(4.0, 4.1, 0.3), 0),  # ahead, on the path, slower, going its way
        (_walker(4.0, 4.1, -0.3), None),  # coming the other way
        (_walker(4.0, 4.1, PASS_SPEED_RATIO * CRUISE + 0.01), None),  # not slower enough
        (_walker(8.5, 4.0, 0.3), None),  # beyond the lookahead
        (_walker(4.0, 5.2, 0.3), None),  # beside the path, out of its way
        (_walker(0.5, 4.0, 0.3), None),  # behind the robot
    ],
)
def test_the_walker_to_pass_is_ahead_on_the_path_slower_and_going_its_way(walker, expected):
    got = walker_to_pass(
        LINE,
        S,
        np.array([1.5, 4.0]),
        walker[None],
        np.array([0.3]),
        lookahead=4.0,
        reach=RADIUS + 0.1,
        cruise=CRUISE,
    )
    assert got == expected


def test_the_nearest_of_two_walkers_ahead_is_passed_first():
    means = np.array([_walker(4.5, 4.0, 0.3), _walker(3.0, 3.9, 0.2)])
    got = walker_to_pass(
        LINE,
        S,
        np.array([1.5, 4.0]),
        means,
        np.array([0.3, 0.3]),
        lookahead=4.0,
        reach=RADIUS + 0.1,
        cruise=CRUISE,
    )
    assert got == 1


def test_swept_cells_are_the_capsule_round_the_walkers_way():
    origin, res = np.zeros(2), 0.05
    cells = swept_cells((80, 200), origin, res, [2.0, 2.0], [0.5, 0.0], 0.3, 4.0)
    xs = origin[0] + (np.arange(200) + 0.5) * res
    ys = origin[1] + (np.arange(80) + 0.5) * res
    X, Y = np.meshgrid(xs, ys)
    # The segment (2, 2) -> (4, 2), radius 0.3: by hand.
    d = np.where(
        X < 2.0,
        np.hypot(X - 2.0, Y - 2.0),
        np.where(X > 4.0, np.hypot(X - 4.0, Y - 2.0), np.abs(Y - 2.0)),
    )
    np.testing.assert_array_equal(cells, d <= 0.3)


def _planner(scenario, params, tracks, pose):
    dut = RRTStarPlanner(
        params, robot_radius=RADIUS, kappa_max=KAPPA, period=1 / 15, seed=0, cruise_speed=CRUISE
    )
    context = dut.CreateDefaultContext()
    dut.GetInputPort("robot_pose").FixValue(context, np.asarray(pose, float))
    dut.GetInputPort("goal").FixValue(context, np.asarray(scenario.robot.goal, float))
    dut.GetInputPort("static_map").FixValue(context, map_of(scenario))
    dut.GetInputPort("tracks").FixValue(context, Tracks.empty())
    sim = Simulator(dut, context)
    sim.AdvanceTo(0.01)
    dut.GetInputPort("tracks").FixValue(context, tracks)
    return dut, context, sim


def _tracks(mean):
    return Tracks(
        ids=[4],
        means=[mean],
        covs=[np.eye(4) * 0.01],
        ages=[3.0],
        hits=[30],
        misses=[0],
        moving=[True],
        confirmed=[True],
        radii=[0.3],
        t=0.0,
    )


def test_the_planner_plans_round_a_slower_walker_ahead_and_only_once():
    s = load_scenario("empty_room")  # (1, 4) -> (9, 4), 8 x 10 m
    params = dc.replace(P.planner, overtake_lookahead=4.0)
    walker = _walker(3.5, 4.0, 0.3)
    dut, context, sim = _planner(s, params, _tracks(walker), s.robot.start)
    sim.AdvanceTo(0.2)
    stats = dut.GetOutputPort("planner_stats").Eval(context)
    assert stats.reasons == ("first", "overtake")
    path: Path = dut.GetOutputPort("path").Eval(context)
    # Clear of the walker's ground while the robot passes (their capsule from 3.5 along x):
    # dis_th + the berth from its surface, the map's slack aside.
    beside = (path.x > 3.5) & (path.x < 5.0)
    assert np.all(np.abs(path.y[beside] - 4.0) > 0.3 + RADIUS + 0.1 + params.overtake_berth - 0.08)
    sim.AdvanceTo(1.0)  # the new path leaves them aside: no pass again
    assert dut.GetOutputPort("planner_stats").Eval(context).plans == 2


def test_in_a_passage_too_narrow_the_path_stays_and_the_robot_trails():
    s = scenario_from_string(
        "world: {bounds: [0, 0, 10, 1.4], walls: true}\n"
        "robot: {start: [1, 0.7, 0], goal: [9, 0.7]}\n"
    )
    params = dc.replace(P.planner, overtake_lookahead=4.0)
    dut, context, sim = _planner(s, params, _tracks(_walker(3.0, 0.7, 0.4)), s.robot.start)
    first = dut.GetOutputPort("path").Eval(context)
    assert first.status == "ok"
    sim.AdvanceTo(3.0)
    stats = dut.GetOutputPort("planner_stats").Eval(context)
    assert stats.reasons == ("first",)  # no pass round them: none exists
    assert dut.GetOutputPort("path").Eval(context) is first


def test_with_the_switch_off_the_tracks_are_not_read():
    s = load_scenario("empty_room")
    dut, context, sim = _planner(s, P.planner, _tracks(_walker(3.5, 4.0, 0.3)), s.robot.start)
    assert P.planner.overtake_lookahead is None
    sim.AdvanceTo(0.5)
    assert dut.GetOutputPort("planner_stats").Eval(context).reasons == ("first",)
