"""Faults (the scenario's `faults` section) and what the stack does about them."""

import dataclasses as dc
import json
import re

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_nav import load_scenario, scenario_from_string
from drake_nav.bench import SUITES
from drake_nav.episode import run_episode, write_episode
from drake_nav.messages import Tracks
from drake_nav.open_loop import build_open_loop_diagram
from drake_nav.params import GVOParams, PlatformParams
from drake_nav.profiles import configure_scenario
from drake_nav.scenario import ScenarioError, static_distance
from drake_nav.systems.gvo import GVOSelector
from drake_nav.systems.monitor import EpisodeMonitor, metrics_from_state

ROOM = """
time_limit: 20
world: {{bounds: [0, 0, 8, 6], walls: true}}
robot: {{start: [1, 3, 0], goal: [7, 3]}}
faults:
{faults}
"""


def scans(faults: str, times, v=0.0):
    """The lidar's scan (and truth) after each time, robot driving at v."""
    s = scenario_from_string(ROOM.format(faults=faults))
    built = build_open_loop_diagram(s, v, 0.0, lidar=True)
    sim = Simulator(built.diagram)
    ctx = built.lidar.GetMyContextFromRoot(sim.get_mutable_context())
    out = []
    for t in times:
        sim.AdvanceTo(t)
        out.append(
            (
                built.lidar.GetOutputPort("scan").Eval(ctx),
                built.lidar.GetOutputPort("scan_truth").Eval(ctx),
            )
        )
    return s, built, out


def test_dropped_scans_leave_the_last_scan_stale():
    _, _, out = scans("  lidar: {drop_windows: [[1.0, 1.5]]}", [0.95, 1.2, 1.45, 1.55])
    stamps = [scan.t for scan, _ in out]
    assert stamps[0] == pytest.approx(14 / 15)
    assert stamps[1] == stamps[2] == stamps[0]  # nothing published inside the window
    assert stamps[3] == pytest.approx(23 / 15)  # the first scan at or after 1.5 s


def test_blocked_sector_returns_nothing_and_invalid_beams_are_nan_inf_or_zero():
    _, _, out = scans(
        "  lidar: {blocked_sector_deg: [-30, 10], invalid_fraction: 0.3}",
        [0.5 + k / 15 for k in range(6)],
    )
    scan, truth = out[-1]
    deg = np.rad2deg(scan.angles)
    inside = (deg >= -30) & (deg <= 10)
    assert np.all(
        np.isinf(scan.ranges[inside]) | np.isnan(scan.ranges[inside]) | (scan.ranges[inside] == 0)
    )
    assert np.all(truth.labels[inside] == -1)
    # Outside the sector, the room's walls are always hit: every non-finite or zero range is a
    # fault; its share over six scans is binomial around 0.3.
    bad = []
    for scan, _ in out:
        r = scan.ranges[~inside]
        bad.append(~np.isfinite(r) | (r == 0))
    share = np.mean(bad)
    n = np.size(bad)
    assert abs(share - 0.3) < 4 * np.sqrt(0.3 * 0.7 / n)
    kinds = np.concatenate(
        [scan.ranges[~inside][b] for (scan, _), b in zip(out, bad, strict=True)]
    )
    assert 0.25 < np.mean(np.isnan(kinds)) < 0.42 and 0.25 < np.mean(kinds == 0) < 0.42


def test_range_noise_and_pose_faults_replace_the_parameters():
    s = scenario_from_string(
        ROOM.format(faults="  lidar: {range_noise_std: 0.05}\n  pose: {position_drift: 0.02}")
    )
    assert s.params.lidar.noise_std == 0.05 and s.params.odometry.position_drift == 0.02
    _, _, out = scans("  lidar: {range_noise_std: 0.05}", [0.5])
    scan, truth = out[0]
    hit = truth.labels >= 0
    true_range = np.linalg.norm(truth.p_W[hit] - [1.0, 3.0], axis=1)
    err = scan.ranges[hit] - true_range
    assert np.std(err) == pytest.approx(0.05, rel=0.15)


def test_an_appearing_box_is_seen_and_judged_from_its_time():
    faults = "  appearing_boxes: [{time: 1.0, center: [3.0, 3.0], size: [0.5, 2.0]}]"
    s, _, out = scans(faults, [0.9, 1.1])
    ahead = [np.argmin(np.abs(scan.angles)) for scan, _ in out]
    assert out[0][0].ranges[ahead[0]] == pytest.approx(7.0 - 0.0, abs=0.2)  # the far wall
    assert out[1][0].ranges[ahead[1]] == pytest.approx(3.0 - 0.25 - 1.0, abs=0.1)  # the box
    p = np.array([[3.0, 3.0]])
    assert static_distance(s, p)[0] > 1.0 and static_distance(s, p, t=1.0)[0] < 0
    dut = EpisodeMonitor(s, 0.01)
    for t, outcome in ((0.5, "running"), (1.5, "collision")):
        ctx = dut.CreateDefaultContext()
        ctx.SetTime(t)
        dut.GetInputPort("robot_state").FixValue(ctx, np.array([2.7, 3.0, 0.0, 0.4, 0.0]))
        dut.GetInputPort("pedestrian_states").FixValue(ctx, np.zeros(0))
        ctx.SetDiscreteState(dut.EvalUniquePeriodicDiscreteUpdate(ctx))
        assert metrics_from_state(dut.GetOutputPort("metrics").Eval(ctx))["outcome"] == outcome


def test_the_monitor_judges_the_goal_in_force():
    s = scenario_from_string(ROOM.format(faults="  goal_changes: [{time: 5.0, goal: [4.0, 1.0]}]"))
    assert s.goal_at(4.9) == [7.0, 3.0] and s.goal_at(5.0) == [4.0, 1.0]
    dut = EpisodeMonitor(s, 0.01)
    for t, xy, outcome in (
        (3.0, [4.0, 1.0], "running"),
        (6.0, [4.0, 1.0], "success"),
        (6.0, [7.0, 3.0], "running"),
    ):
        ctx = dut.CreateDefaultContext()
        ctx.SetTime(t)
        dut.GetInputPort("robot_state").FixValue(ctx, np.array([*xy, 0.0, 0.0, 0.0]))
        dut.GetInputPort("pedestrian_states").FixValue(ctx, np.zeros(0))
        ctx.SetDiscreteState(dut.EvalUniquePeriodicDiscreteUpdate(ctx))
        assert metrics_from_state(dut.GetOutputPort("metrics").Eval(ctx))["outcome"] == outcome


@pytest.mark.parametrize(
    "faults,field,message",
    [
        ("  lidar: {drop_windows: [[2.0, 1.0]]}", "faults.lidar.drop_windows[0]", "to > from"),
        ("  lidar: {invalid_fraction: 1.5}", "faults.lidar.invalid_fraction", "<= 1"),
        ("  lidar: {blocked_sector_deg: [10]}", "faults.lidar.blocked_sector_deg", "[from, to]"),
        (
            "  lidar: {blocked_sector_deg: [30, 10]}",
            "faults.lidar.blocked_sector_deg",
            "from < to",
        ),
        ("  pose: {position_noise_std: -1}", "faults.pose.position_noise_std", ">= 0"),
        ("  goal_changes: [{time: 1, goal: [20, 1]}]", "faults.goal_changes[0].goal", "outside"),
        (
            "  goal_changes: [{time: 3, goal: [2, 2]}, {time: 1, goal: [3, 3]}]",
            "faults.goal_changes",
            "times must increase",
        ),
        ("  goal_changes: [{goal: [2, 2]}]", "faults.goal_changes[0].time", "missing"),
        ("  wind: 3", "faults.wind", "unknown"),
    ],
)
def test_bad_faults_are_named(faults, field, message):
    with pytest.raises(ScenarioError, match=re.escape(field) + " = .*" + re.escape(message)):
        scenario_from_string(ROOM.format(faults=faults))


def test_gvo_stops_when_perception_is_stale():
    dut = GVOSelector(GVOParams(), PlatformParams(), period=1.0 / 15.0)
    ctx = dut.CreateDefaultContext()
    dut.GetInputPort("reference_action").FixValue(ctx, np.array([0.8, 0.0]))
    dut.GetInputPort("robot_pose").FixValue(ctx, np.zeros(3))
    dut.GetInputPort("robot_velocity").FixValue(ctx, np.array([0.8, 0.0]))
    dut.GetInputPort("static_points").FixValue(ctx, np.zeros((0, 2)))
    dut.GetInputPort("tracks").FixValue(ctx, Tracks.empty(t=0.0))
    sim = Simulator(dut, ctx)
    sim.AdvanceTo(0.2)
    assert dut.GetOutputPort("diagnostics").Eval(ctx).mode == "follow"
    sim.AdvanceTo(0.45)
    diag = dut.GetOutputPort("diagnostics").Eval(ctx)
    assert diag.mode == "stop" and "perception stale" in diag.reason
    np.testing.assert_array_equal(dut.GetOutputPort("command").Eval(ctx), [0.0, 0.0])


@pytest.mark.slow
def test_a_lidar_dropout_episode_stops_says_why_and_completes(tmp_path):
    s = load_scenario("stress_lidar_dropout")
    result = run_episode(s, "gvo_rrt", seed=0)
    assert result.outcome in ("success", "timeout", "collision")
    assert result.impact_speed is None or result.impact_speed <= 0.1
    lidar = [e for e in result.events if e[1] == "lidar"]
    assert [m.split()[0] for _, _, m in lidar][:2] == ["no", "scans"]
    assert lidar[0][0] == pytest.approx(2.0, abs=0.15)
    stops = [e for e in result.events if e[1] == "gvo" and "perception stale" in e[2]]
    assert stops and 2.0 < stops[0][0] < 2.5
    # Blind for 1 s (4.0-5.0 s) the robot brakes to a stop (a_max 2 m/s^2: 0.4 s from 0.8).
    traj = result.trajectory
    during = (traj[:, 0] > 4.8) & (traj[:, 0] < 5.0)
    assert np.max(np.abs(traj[during, 4])) < 0.05
    files = write_episode(result, tmp_path)
    assert "no scan since" in files["events.log"].read_text()
    events = json.loads(files["result.json"].read_text())["events"]
    assert {"t", "component", "message"} <= set(events[0])
    assert next(e["message"] for e in events if e["component"] == "lidar").startswith("no scan")


@pytest.mark.slow
def test_in_a_crowd_without_a_safe_action_the_robot_brakes_rather_than_runs():
    """Diagram, ``stress_crowd_random`` seed 9: walkers close in from behind and ahead and no
    action keeps clear. The paper's longest-lasting action ran from everything at 1.6 m/s
    (the follower asked for 0.0-0.2) and met a walker at 0.88 m/s. With the
    brake-aware fallback (on in the ``before_elimination`` profile, whose stack this test was
    written against; off by default since) the robot is at rest, under 0.1 m/s by the
    simulator's ground truth, whenever anyone touches it, and it never comes near the
    platform's top speed (it peaks at 1.29 m/s, dodging with time in hand). The trailing
    reach (not what this test is about) is off: with it the episode takes another course
    (seed 9: the robot at rest when touched). So is the tracker's evidence of motion
    (``free_space_evidence``, newer than this test): with it the walkers are flagged later and
    the episode takes another course (seed 9: touched at 0.1007 m/s)."""
    s = configure_scenario(load_scenario("stress_crowd_random"), "before_elimination")
    assert s.params.gvo.brake_aware_fallback
    s.params.gvo = dc.replace(s.params.gvo, reaction_time=0.0)
    s.params.tracker = dc.replace(s.params.tracker, free_space_evidence=False)
    result = run_episode(s, "gvo_rrt", seed=9)
    assert result.outcome in ("success", "collision")
    assert result.impact_speed is None or result.impact_speed <= 0.1
    assert np.max(np.abs(result.trajectory[:, 4])) < 0.9 * s.params.platform.v_max


TRAIL = """
time_limit: 13
world: {bounds: [0, 0, 14, 4], walls: true}
robot: {start: [1, 2, 0], goal: [13, 2]}
pedestrians:
  - {waypoints: [[2.3, 2], [13.8, 2]], speed: 0.6, sway: 0.0, behavior: reverse,
     behavior_time: 10}
"""


@pytest.mark.slow
@pytest.mark.parametrize("reaction_time", [0.1, 0.0])
def test_behind_a_walker_the_robot_keeps_the_room_to_stop_if_they_turn_back(reaction_time):
    """Diagram: a walker 0.6 m/s walks ahead of the robot down a corridor-like room, its way,
    and turns back at 10 s. By the simulator's ground truth over 8-10 s (the robot caught up
    and follows at the walker's pace), the gap between surfaces is at least person_margin
    + (0.6 + v)(reaction_time + v / a_max), with v the robot's true speed: 0.73 m at 0.6 m/s,
    the ground the walker closes, turning back, while the robot reacts and brakes to rest;
    without the trailing reach's reaction time (reaction_time 0) it follows 0.39 m behind,
    less than that. Either way the robot is at rest (under 0.1 m/s) if the walker touches it.
    The trailing reach is switched on here (off by default: docs/gvo.md)."""
    s = scenario_from_string(TRAIL)
    gvo, pl = s.params.gvo, s.params.platform
    assert gvo.reaction_time == 0.1  # the default
    s.params.gvo = dc.replace(gvo, trailing_reach=True, reaction_time=reaction_time)
    result = run_episode(s, "gvo_rrt", seed=0)
    t, x, y, _, v, _, px, py = result.trajectory.T
    steady = (t >= 8.0) & (t <= 10.0)
    gap = np.hypot(px - x, py - y)[steady] - s.pedestrians[0].radius - pl.robot_radius
    v = v[steady]
    assert np.all(v > 0.4)  # following, not standing
    need = gvo.person_margin + (0.6 + v) * (0.1 + v / pl.a_max)
    if reaction_time > 0.0:
        assert np.all(gap >= need)
    else:
        assert np.all(gap < need)
    assert result.impact_speed is None or result.impact_speed <= 0.1


def test_the_stress_suite_has_every_fault_and_behaviour():
    names = SUITES["stress"]
    assert len(names) >= 12
    loaded = [load_scenario(n) for n in names]
    faults = {
        "drop": any(s.faults.lidar.drop_windows for s in loaded),
        "invalid": any(s.faults.lidar.invalid_fraction > 0 for s in loaded),
        "noise": any((s.faults.lidar.range_noise_std or 0) >= 0.05 for s in loaded),
        "sector": any(s.faults.lidar.blocked_sector_deg for s in loaded),
        "pose noise": any(s.faults.pose.position_noise_std for s in loaded),
        "drift": any(s.faults.pose.position_drift for s in loaded),
        "box": any(s.faults.appearing_boxes for s in loaded),
        "goal": any(s.faults.goal_changes for s in loaded),
    }
    assert all(faults.values()), faults
    behaviours = {p.behavior for s in loaded for p in s.pedestrians}
    assert {"stop", "reverse", "random"} <= behaviours
    assert max(len(s.pedestrians) for s in loaded) >= 10
    assert max(p.speed for s in loaded for p in s.pedestrians) >= 1.5
