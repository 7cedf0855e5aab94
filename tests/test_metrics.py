"""Social-navigation metrics against values worked out by hand."""

import math

import numpy as np
import pytest

from drake_nav import scenario_from_string
from drake_nav.metrics import (
    PERSONAL_ZONE,
    at_fault,
    shortest_length,
    social_metrics,
    stalled_time,
    time_to_collision,
)

ROOM = """
world: {bounds: [0.0, 0.0, 10.0, 6.0]}
robot: {start: [1.0, 3.0, 0.0], goal: [9.0, 3.0]}
"""


def test_time_to_collision_by_hand():
    # 2 m apart, closing at 1 m/s, radii summing to 0.5 m: contact after 1.5 s.
    assert time_to_collision([2.0, 0.0], [-1.0, 0.0], 0.5) == pytest.approx(1.5)
    assert time_to_collision([2.0, 0.0], [1.0, 0.0], 0.5) == np.inf  # moving apart
    assert time_to_collision([2.0, 1.0], [-1.0, 0.0], 0.5) == np.inf  # passes 1 m off
    assert time_to_collision([0.3, 0.0], [1.0, 0.0], 0.5) == 0.0  # already touching
    # Passing 0.3 m off with radii 0.5: |(2 - t, 0.3)| = 0.5 at t = 2 - 0.4.
    assert time_to_collision([2.0, 0.3], [-1.0, 0.0], 0.5) == pytest.approx(1.6)


def test_stalled_time_counts_the_time_without_progress():
    """At rest for 3 s, 8 m from the goal, then 1 m/s toward it: stalled from 1 s (a full
    window) until the progress over the last second reaches 0.05 m (3.05 s): 2.05 s."""
    t = np.arange(0.0, 5.0 + 1e-9, 0.01)
    to_goal = np.where(t < 3.0, 8.0, 8.0 - (t - 3.0))
    assert stalled_time(t, to_goal, 0.25) == pytest.approx(2.05, abs=0.02)
    # At the goal (within the tolerance) standing is not stalling.
    assert stalled_time(t, np.full_like(t, 0.1), 0.25) == 0.0


def test_at_fault_is_the_robots_speed_toward_the_person():
    assert at_fault([0.0, 0.0], [0.5, 0.0], [0.4, 0.0]) == "robot"
    assert at_fault([0.0, 0.0], [0.0, 0.0], [0.4, 0.0]) == "person"
    assert at_fault([0.0, 0.0], [0.0, 0.5], [0.4, 0.0]) == "person"  # moving past, sideways


def test_shortest_length_is_the_straight_line_or_the_way_round_a_block():
    s = scenario_from_string(ROOM)
    assert shortest_length(s) == pytest.approx(8.0, abs=0.02)
    # A 1 x 2 m block across the line (y from 2 to 4): the way round keeps the robot's radius
    # r = 0.177 m from its corners: at least the polyline through (4.5, 4 + r), (5.5, 4 + r).
    block = "boxes: [{center: [5.0, 3.0], size: [1.0, 2.0]}]"
    blocked = scenario_from_string(ROOM.replace("10.0, 6.0]}", f"10.0, 6.0], {block}}}"))
    r = 0.177
    legs = 2 * math.hypot(3.5, 1.0 + r) + 1.0
    got = shortest_length(blocked)
    assert legs - 0.02 <= got <= legs + 0.15


def _traj(t, robot_xy, yaw, v, peds):
    k = len(t)
    cols = [t, robot_xy[:, 0], robot_xy[:, 1], yaw, v, np.zeros(k)]
    for p in peds:
        cols += [p[:, 0], p[:, 1]]
    return np.column_stack(cols)


def test_social_metrics_of_a_synthetic_episode():
    """The robot drives along y = 3 at 1 m/s for 8 s; a person stands 1.0 m beside its path
    at x = 5 (surface gap 1 - 0.3 - 0.177 = 0.523 m when abreast): personal-zone time is when
    the surface gap < 1.2 m, i.e. centre distance < 1.677 m: |x - 5| < sqrt(1.677^2 - 1)
    = 1.346 m, 2.69 s at 1 m/s. Jerk 0 at constant speed; the person never moves, so no time
    to contact (they never meet)."""
    s = scenario_from_string(ROOM + "pedestrians: [{waypoints: [[5.0, 4.0]], speed: 1.0}]\n")
    t = np.arange(0.0, 8.0 + 1e-9, 0.01)
    robot = np.column_stack([1.0 + t, np.full_like(t, 3.0)])
    person = np.tile([5.0, 4.0], (len(t), 1))
    traj = _traj(t, robot, np.zeros_like(t), np.ones_like(t), [person])
    m = social_metrics(traj, s, "success", 8.0)
    half = math.sqrt((PERSONAL_ZONE + 0.477) ** 2 - 1.0)
    assert m["personal_zone_time"] == pytest.approx(2 * half, abs=0.03)
    assert m["mean_abs_jerk"] == pytest.approx(0.0, abs=1e-9)
    assert m["min_time_to_collision"] is None and m["at_fault"] is None
    assert m["path_efficiency"] == pytest.approx(1.0, abs=0.01)
    assert m["stalled_time"] == 0.0
    # The same drive, twice as long a path: efficiency halves.
    assert social_metrics(traj, s, "success", 16.0)["path_efficiency"] == pytest.approx(
        0.5, abs=0.01
    )
    assert social_metrics(traj, s, "timeout", 8.0)["path_efficiency"] is None


def test_the_jerk_of_a_cubic_speed_profile():
    """v = t^3 on [0, 2] s: d^2 v / dt^2 = 6 t, mean |.| = 6 over the interior (central
    differences are exact for a cubic)."""
    s = scenario_from_string(ROOM)
    t = np.arange(0.0, 2.0 + 1e-9, 0.01)
    robot = np.column_stack([1.0 + t**4 / 4, np.full_like(t, 3.0)])
    traj = _traj(t, robot, np.zeros_like(t), t**3, [])
    got = social_metrics(traj, s, "timeout", 4.0)["mean_abs_jerk"]
    expected = np.mean(6 * t[10:-10])
    assert got == pytest.approx(expected, rel=1e-6)


def test_a_collision_is_attributed():
    s = scenario_from_string(ROOM + "pedestrians: [{waypoints: [[3.0, 3.0]], speed: 1.0}]\n")
    t = np.arange(0.0, 1.55 + 1e-9, 0.01)
    robot = np.column_stack([1.0 + t, np.full_like(t, 3.0)])  # reaches contact at 1.523 s
    person = np.tile([3.0, 3.0], (len(t), 1))
    traj = _traj(t, robot, np.zeros_like(t), np.ones_like(t), [person])
    m = social_metrics(traj, s, "collision", 1.55)
    assert m["at_fault"] == "robot" and m["min_time_to_collision"] == 0.0


def test_no_path_efficiency_where_the_goal_moves():
    s = scenario_from_string(ROOM + "faults: {goal_changes: [{time: 1.0, goal: [9.0, 5.0]}]}\n")
    t = np.arange(0.0, 2.0 + 1e-9, 0.01)
    robot = np.column_stack([1.0 + t, np.full_like(t, 3.0)])
    traj = _traj(t, robot, np.zeros_like(t), np.ones_like(t), [])
    assert social_metrics(traj, s, "success", 2.0)["path_efficiency"] is None


def test_one_definition_of_the_metrics_feeds_results_and_summary():
    from drake_nav import load_scenario
    from drake_nav.metrics import EPISODE_METRICS, MONITOR_METRICS
    from drake_nav.results_file import RESULT_COLUMNS
    from drake_nav.summary import STATISTICS
    from drake_nav.systems.monitor import EpisodeMonitor, metrics_from_state

    dut = EpisodeMonitor(load_scenario("head_on"), 0.01)
    x = dut.CreateDefaultContext().get_discrete_state_vector().CopyToVector()
    assert set(MONITOR_METRICS) <= set(metrics_from_state(x))
    assert [c for c in RESULT_COLUMNS if c in EPISODE_METRICS] == list(EPISODE_METRICS)
    assert {metric for metric, _stat, _over in STATISTICS} <= {*EPISODE_METRICS, *RESULT_COLUMNS}


FOOTPRINTS = """
world:
  bounds: [0.0, 0.0, 10.0, 6.0]
  boxes: [{center: [5.0, 3.0], size: [2.0, 1.0]}, {center: [8.0, 1.5], size: [1.0, 1.0], yaw: 0.5}]
  cylinders: [{center: [2.0, 4.5], radius: 0.5}]
robot: {start: [1.0, 1.0, 0.0], goal: [9.0, 5.0]}
faults:
  appearing_boxes: [{center: [2.0, 1.5], size: [0.4, 0.4], time: 3.0}]
"""


def test_the_footprints_of_one_point_are_its_distances_worked_out_by_hand():
    from drake_nav.scenario import StaticFootprints

    dut = StaticFootprints(scenario_from_string(FOOTPRINTS))
    assert dut.distance_at(7.0, 3.0) == pytest.approx(1.0)  # off the box's east face
    assert dut.distance_at(7.0, 4.5) == pytest.approx(math.hypot(1.0, 1.0))  # off its corner
    assert dut.distance_at(5.0, 3.0) == pytest.approx(-0.5)  # its centre: half its height in
    assert dut.distance_at(2.0, 3.6) == pytest.approx(0.4)  # below the cylinder
    assert dut.distance_at(0.3, 5.0) == pytest.approx(0.3)  # by the west wall
    assert dut.distance_at(-0.5, 2.0) == pytest.approx(-0.5)  # outside the walls
    # The fault box counts from its time, and with no time only the fixed boxes do.
    assert dut.distance_at(2.0, 1.0, 2.9) == pytest.approx(1.0)  # the south wall
    assert dut.distance_at(2.0, 1.0, 3.0) == pytest.approx(0.3)
    assert dut.distance_at(2.0, 1.0) == pytest.approx(1.0)


def test_the_footprints_of_one_point_equal_the_array_distance_to_the_last_bit():
    """The monitor's distance (one point per step) and the array distance used everywhere
    else must agree exactly: the same episode gives the same metrics either way."""
    from drake_nav.rooms import random_room
    from drake_nav.scenario import StaticFootprints

    rng = np.random.default_rng(7)
    for scenario in [scenario_from_string(FOOTPRINTS)] + [
        scenario_from_string(random_room(seed)) for seed in range(4)
    ]:
        dut = StaticFootprints(scenario)
        x0, y0, x1, y1 = scenario.world.bounds
        points = rng.uniform([x0 - 1, y0 - 1], [x1 + 1, y1 + 1], (2000, 2))
        for t in (None, 0.0, 3.0, 50.0):
            expected = dut.distance(points, t)
            got = np.array([dut.distance_at(x, y, t) for x, y in points.tolist()])
            np.testing.assert_array_equal(got, expected)
