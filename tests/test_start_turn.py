"""A turn in place where it is quicker than the path within the turn limit
(planner.start_turn_rate): the estimate, the planner's choice, and the episode's record."""

import dataclasses as dc

import numpy as np
import pytest
from planning_cases import KAPPA, P, _planner_on, map_of

from drake_nav import load_scenario
from drake_nav.algorithms.clearance import ClearanceMap
from drake_nav.algorithms.kinematics import wrap_angle
from drake_nav.algorithms.rrt_problem import start_turn, travel_time
from drake_nav.algorithms.rrt_star import plan_path
from drake_nav.scenario import static_distance
from drake_nav.seeding import rng_for

#: Scene3's wall with its 1.2 m gap (y 3.2-4.4 at x = 5); the robot stands by the gap's upper
#: end facing north (as a dodge of a person coming through the gap leaves it), the goal beyond
#: the wall to the north-east: through the gap is 5 m, first turning about 2.3 rad.
SCENE = load_scenario("scene3")
POSE = np.array([4.5, 4.2, 1.58])
RATE = 0.75  # rad/s
CRUISE = 0.5  # m/s, the planner's cruise speed in _planner_on


def _straight(heading: float, length: float = 2.0) -> dict:
    s = np.arange(0.0, length + 1e-9, 0.05)
    return {"x": s * np.cos(heading), "y": s * np.sin(heading), "s": s}


@pytest.mark.parametrize(
    "heading,yaw,turn", [(0.0, 0.0, 0.0), (0.0, 2.0, 2.0), (3.0, -3.0, 0.283)]
)
def test_the_start_turn_is_the_turn_toward_the_path_ahead(heading, yaw, turn):
    # By hand: the path's direction is its heading; the turn the wrapped difference.
    assert start_turn(_straight(heading), yaw) == pytest.approx(turn, abs=1e-3)


def test_the_travel_time_is_length_over_speed_plus_turn_over_rate():
    path = _straight(np.pi / 2, length=3.0)
    assert travel_time(path, 0.0, 0.5, 0.75) == pytest.approx(3.0 / 0.5 + (np.pi / 2) / 0.75)
    assert start_turn({"x": np.zeros(1), "y": np.zeros(1), "s": np.zeros(1)}, 1.0) == 0.0


def _length(result) -> float:
    return float(result.smooth["s"][-1])


def test_facing_away_from_its_way_the_robot_turns_in_place_where_that_is_quicker():
    static_map = map_of(SCENE)
    cmap = ClearanceMap.from_occupancy(static_map.occupied(), static_map.origin, 0.05)
    goal = np.array(SCENE.robot.goal)
    kwargs = dict(robot_radius=0.177, kappa_max=KAPPA)
    # Within the turn limit of its heading, some trees loop round (west, south, then east
    # through the gap: 8-9 m); the planner's draws for episode seed k are rng_for(k, ...).
    limited = {
        k: plan_path(POSE, goal, cmap, P.planner, rng=rng_for(k, "planner", 0), **kwargs)
        for k in range(6)
    }
    loops = [k for k, r in limited.items() if r.status == "ok" and _length(r) > 7.0]
    assert loops, "the setup: some limited plan loops"
    params = dc.replace(P.planner, start_turn_rate=RATE)
    for k in loops[:2]:
        # Without the switch the planner keeps the loop (a path within the limit exists).
        dut, context, _ = _planner_on(static_map, POSE, goal, seed=k)
        stats = dut.GetOutputPort("planner_stats").Eval(context)
        assert stats.turns == (False,) and stats.quick_turns == (False,)
        assert dut.GetOutputPort("path").Eval(context).length == pytest.approx(_length(limited[k]))
        # With it: a turn in place toward the gap, then through it.
        dut, context, _ = _planner_on(static_map, POSE, goal, params=params, seed=k)
        stats = dut.GetOutputPort("planner_stats").Eval(context)
        assert stats.turns == (True,) and stats.quick_turns == (True,)
        path = dut.GetOutputPort("path").Eval(context)
        assert path.length < 6.0
        ahead = np.arctan2(path.y[6] - path.y[0], path.x[6] - path.x[0])
        to_gap = np.arctan2(3.8 - POSE[1], 5.0 - POSE[0])
        assert abs(wrap_angle(ahead - to_gap)) < 0.5
        xy = np.column_stack([path.x, path.y])
        assert np.min(static_distance(SCENE, xy)) > 0.177
        # The estimate by hand from the two paths.
        sm = limited[k].smooth
        start = np.arctan2(sm["y"][6] - POSE[1], sm["x"][6] - POSE[0])
        t_limited = _length(limited[k]) / CRUISE + abs(wrap_angle(start - POSE[2])) / RATE
        t_turn = path.length / CRUISE + abs(wrap_angle(ahead - POSE[2])) / RATE
        assert t_turn < t_limited


def test_facing_its_way_the_robot_needs_no_turn():
    pose = np.array([4.0, 3.8, 0.0])
    params = dc.replace(P.planner, start_turn_rate=RATE)
    dut, context, _ = _planner_on(map_of(SCENE), pose, SCENE.robot.goal, params=params)
    path = dut.GetOutputPort("path").Eval(context)
    # Whichever search gave the path, it leaves ahead through the gap: no turn is worth it.
    ahead = np.arctan2(path.y[6] - path.y[0], path.x[6] - path.x[0])
    assert abs(ahead) < 0.5
    assert path.length < 6.0
