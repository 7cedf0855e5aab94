"""A goal a standing person takes: the safe pose nearest it within the tolerance, or a place to
wait until it clears (planner.standing_goal), from the algorithm to the episode."""

import dataclasses as dc

import numpy as np
import pytest
from planning_cases import KAPPA, P, _planner_on, _with_person, map_of

from drake_nav import load_scenario, run_episode, scenario_from_string
from drake_nav.algorithms.clearance import ClearanceMap
from drake_nav.algorithms.goal_pose import nearest_safe_point
from drake_nav.algorithms.klancar import follow_step
from drake_nav.messages import MessageError, Path, StaticMap
from drake_nav.params import Params
from drake_nav.systems.planner import RRTStarPlanner

RADIUS = 0.177
DIS_TH = RADIUS + P.planner.clearance_margin
TOL = 0.25
ON = dc.replace(P.planner, standing_goal=True)

# --- the algorithm ---------------------------------------------------------------------------


def _disc_map(centre, r, shape=(120, 160), res=0.05):
    """A map with one occupied disc (radius r m) and its true clearance function."""
    origin = np.zeros(2)
    X, Y = np.meshgrid((np.arange(shape[1]) + 0.5) * res, (np.arange(shape[0]) + 0.5) * res)
    occ = np.hypot(X - centre[0], Y - centre[1]) <= r
    return ClearanceMap.from_occupancy(occ, origin, res)


@pytest.mark.parametrize("offset", [(0.2, 0.0), (0.0, -0.15), (0.1, 0.1)])
def test_the_nearest_safe_point_lies_on_the_ray_from_the_obstacle_through_the_goal(offset):
    """A disc of radius 0.3 m beside the goal: the nearest point clearing th lies on the ray
    from the disc's centre through the goal, th + 0.3 m (plus the map's slack, at most two
    cells) from the centre."""
    centre = np.array([4.0, 3.0])
    goal = centre + offset
    cmap = _disc_map(centre, 0.3)
    p = nearest_safe_point(cmap, [1.0, 1.0], goal, DIS_TH)
    assert p is not None
    assert cmap.clearance(p)[0] > DIS_TH
    along = (p - centre) / np.linalg.norm(p - centre)
    ray = (goal - centre) / np.linalg.norm(goal - centre)
    assert along @ ray > np.cos(np.deg2rad(12))
    expected = 0.3 + DIS_TH + cmap.slack
    assert expected - 0.05 <= np.linalg.norm(p - centre) <= expected + 0.1


def test_no_safe_point_within_a_tolerance_too_small_or_walled_off():
    centre = np.array([4.0, 3.0])
    cmap = _disc_map(centre, 0.3)
    assert nearest_safe_point(cmap, [1.0, 1.0], centre, DIS_TH, within=TOL) is None
    # The goal inside a ring wall (radii 1.3-1.5 m): nothing inside is joined to the start;
    # the nearest joined point is outside the ring.
    ring = (_disc_map(centre, 1.5).distance == 0) & ~(_disc_map(centre, 1.3).distance == 0)
    walled = ClearanceMap.from_occupancy(ring, [0, 0], 0.05)
    assert nearest_safe_point(walled, [1.0, 1.0], centre, DIS_TH, within=1.2) is None
    outside = nearest_safe_point(walled, [1.0, 1.0], centre, DIS_TH)
    assert np.linalg.norm(outside - centre) > 1.5 + DIS_TH


# --- the message and the follower ------------------------------------------------------------


def _line(x0, x1, y=0.0, **kw) -> Path:
    x = np.linspace(x0, x1, 41)
    z = np.zeros_like(x)
    return Path(x, np.full_like(x, y), z, z, x - x0, **kw)


def test_a_path_near_the_goal_carries_the_goal_and_checks_it():
    p = _line(0.0, 3.8, target="near_goal", goal=[4.0, 0.0])
    np.testing.assert_array_equal(p.serves, [4.0, 0.0])
    np.testing.assert_array_equal(_line(0.0, 4.0).serves, [4.0, 0.0])
    with pytest.raises(MessageError, match="target: 'home' is not one of"):
        _line(0.0, 1.0, target="home", goal=[1.0, 0.0])
    with pytest.raises(MessageError, match="`wait` path needs points and its goal"):
        _line(0.0, 1.0, target="wait")
    with pytest.raises(MessageError, match="`goal` path carries none"):
        _line(0.0, 1.0, goal=[1.0, 0.0])


def test_the_follower_stops_within_the_tolerance_of_the_goal_the_path_serves():
    p = Params()
    near = _line(0.0, 3.9, target="near_goal", goal=[4.0, 0.0])
    pose = np.array([3.7, 0.0, 0.0])  # 0.2 m from the end and 0.3 m from the goal: go on
    out = follow_step(near, pose, 0.3, 0.0, p.follower, p.platform, TOL, 1 / 15)
    assert out.status == "following" and out.v > 0
    pose = np.array([3.76, 0.0, 0.0])  # within 0.25 m of the goal
    out = follow_step(near, pose, 0.3, 0.0, p.follower, p.platform, TOL, 1 / 15)
    assert out.status == "goal_reached" and out.v == 0.0
    wait = _line(0.0, 2.0, target="wait", goal=[4.0, 0.0])
    out = follow_step(wait, np.array([2.0, 0.0, 0.0]), 0.0, 0.0, p.follower, p.platform, TOL, 0.1)
    assert out.status == "following" and abs(out.v) < 1e-9  # at the end of the wait: stands


# --- the planner -----------------------------------------------------------------------------


def _planner(static_map, pose, goal, params=ON):
    return _planner_on(static_map, pose, goal, params)  # (its goal tolerance: TOL, 0.25 m)


def test_a_person_beside_the_goal_gives_the_safe_pose_nearest_it_within_the_tolerance():
    s = load_scenario("empty_room")  # start (1, 4), goal (9, 4)
    # Beside the goal, clear of the walls; its cells a disc of 0.25 m, 0.45 m from the goal:
    # the goal nearer them than dis_th + goal_person_gap, a point 0.2 m farther off not.
    person = (9.0, 4.7)
    dut, context, _ = _planner(_with_person(s, person, t=0.0), s.robot.start, s.robot.goal)
    path: Path = dut.GetOutputPort("path").Eval(context)
    assert path.status == "ok" and path.target == "near_goal", path.reason
    end = np.array([path.x[-1], path.y[-1]])
    assert np.linalg.norm(end - s.robot.goal) <= TOL - 0.05 + 1e-9
    assert np.linalg.norm(end - person) > 0.25 + DIS_TH + ON.goal_person_gap
    np.testing.assert_array_equal(path.goal, s.robot.goal)
    stats = dut.GetOutputPort("planner_stats").Eval(context)
    assert stats.targets == ("near_goal",)


def test_a_person_on_the_goal_makes_the_robot_wait_with_the_berth_and_go_when_it_clears():
    s = load_scenario("empty_room")
    dut, context, sim = _planner(_with_person(s, s.robot.goal, t=0.0), s.robot.start, s.robot.goal)
    path: Path = dut.GetOutputPort("path").Eval(context)
    assert path.status == "ok" and path.target == "wait", path.reason
    end = np.array([path.x[-1], path.y[-1]])
    gap = np.linalg.norm(end - s.robot.goal)
    # The nearest point keeping the berth from the person's cells (radius 0.25 m).
    assert 0.25 + DIS_TH + ON.standing_berth - 0.05 < gap < 0.25 + DIS_TH + 1.2
    # Standing at the place to wait: no stall replans.
    dut.GetInputPort("robot_pose").FixValue(context, np.array([end[0], end[1], 0.0]))
    sim.AdvanceTo(8.0)
    assert dut.GetOutputPort("planner_stats").Eval(context).plans == 1
    # The person leaves: the goal is free, and the planner plans to it.
    clear = map_of(s)
    dut.GetInputPort("static_map").FixValue(
        context, StaticMap(clear.origin, 0.05, clear.log_odds, 0.5, t=8.0)
    )
    sim.AdvanceTo(8.1)
    stats = dut.GetOutputPort("planner_stats").Eval(context)
    assert stats.reasons == ("first", "goal_clear") and stats.targets == ("wait", "goal")
    path = dut.GetOutputPort("path").Eval(context)
    np.testing.assert_allclose([path.x[-1], path.y[-1]], s.robot.goal, atol=1e-9)


@pytest.mark.parametrize("case", ["fixed obstacle", "switched off"])
def test_a_goal_in_a_fixed_obstacle_or_with_the_switch_off_fails_as_before(case):
    s = load_scenario("empty_room")
    params = ON
    if case == "switched off":
        params = P.planner
        assert not params.standing_goal  # (off by default)
    owned = case != "fixed obstacle"
    m = _with_person(s, s.robot.goal, t=0.0, owned=owned)
    dut, context, _ = _planner(m, s.robot.start, s.robot.goal, params)
    path = dut.GetOutputPort("path").Eval(context)
    assert path.status == "goal_in_obstacle" and path.target == "goal"


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"goal_tolerance": -1}, "goal_tolerance = -1"),
        ({"cruise_speed": np.nan}, "cruise_speed = nan"),
    ],
)
def test_the_planner_refuses_a_bad_goal_tolerance_or_cruise_speed(kwargs, message):
    with pytest.raises(ValueError, match=message):
        RRTStarPlanner(P.planner, robot_radius=RADIUS, kappa_max=KAPPA, period=0.1, **kwargs)


# --- the episode -----------------------------------------------------------------------------

STANDS_ON_GOAL = """
time_limit: 40.0
world: {bounds: [0, 0, 10, 6], walls: true, boxes: [{center: [5.0, 1.0], size: [1.0, 1.0]}]}
robot: {start: [1.0, 3.0, 0.0], goal: [8.5, 3.0]}
pedestrians:
  - {waypoints: [[8.5, 5.5], [8.6, 3.2], [9.0, 0.8]], speed: 0.8, radius: 0.25,
     behavior: stop, behavior_time: 2.8, behavior_duration: 10.0}
"""


@pytest.mark.slow
def test_a_walker_who_stands_on_the_goal_is_waited_for_at_a_distance():
    """Diagram: a walker stops on the goal for 10 s, then walks off. The robot waits, away
    from them, says so once in the events, and reaches the goal (the monitor's ground truth)
    after they leave, without touching them."""
    s = scenario_from_string(STANDS_ON_GOAL)
    r = run_episode(s, "gvo_rrt", 0, overrides=["planner.standing_goal=true"])
    assert r.outcome == "success", r.events
    assert r.min_pedestrian_distance > 0.0
    waits = [e for e in r.events if e[2].startswith("goal blocked by a standing person")]
    assert len(waits) == 1
    leaves = 2.8 + 10.0  # s: the walker's stop, then its stand (start-time jitter 0)
    assert r.time_to_goal > leaves
    traj, col = r.trajectory, r.trajectory_columns.index
    during = (traj[:, 0] > waits[0][0] + 1.0) & (traj[:, 0] < leaves)
    robot = traj[during][:, [col("x"), col("y")]]
    walker = traj[during][:, [col("ped0_x"), col("ped0_y")]]
    gap = np.linalg.norm(robot - walker, axis=1) - RADIUS - 0.25
    assert np.min(gap) > 0.45  # waited outside their intimate space (0.45 m)
