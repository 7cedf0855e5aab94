"""The navigation diagram, EpisodeMonitor, episodes and `drake-nav run`."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_nav import load_scenario, scenario_from_string
from drake_nav.cli import main
from drake_nav.episode import run_episode, write_episode
from drake_nav.navigation import NAVIGATION_SYSTEMS, build_navigation_diagram
from drake_nav.resources import builtin_scenario_names
from drake_nav.systems.monitor import OUTCOMES, EpisodeMonitor, metrics_from_state

# Where a navigation system may take its inputs from (system name, output port name).
ALLOWED_SOURCES = {
    ("lidar", "scan"),
    ("odometry", "robot_pose"),
    ("odometry", "robot_velocity"),
    ("goal", "y0"),
    ("lidar_clusterer", "static_points"),
    ("lidar_clusterer", "static_map"),
    ("lidar_clusterer", "clusters"),
    ("kalman_tracker", "tracks"),
    ("rrt_star_planner", "path"),
    ("klancar_follower", "reference_action"),
    ("goal_reference", "reference_action"),
    ("gvo_selector", "command"),
    ("dwa_planner", "command"),
}


@pytest.mark.parametrize("method", ["gvo_rrt", "gvo", "dwa"])
def test_no_navigation_system_reads_ground_truth(method):
    nav = build_navigation_diagram(load_scenario("head_on"), method)
    seen = set()
    for (system, _port), (src, src_port) in nav.diagram.connection_map().items():
        if system.get_name() in NAVIGATION_SYSTEMS:
            source = (src.get_name(), src.get_output_port(src_port).get_name())
            assert source in ALLOWED_SOURCES, (system.get_name(), source)
            seen.add(system.get_name())
    expected = {"lidar_clusterer", "kalman_tracker", "diff_drive_controller"}
    expected |= {
        "gvo_rrt": {"rrt_star_planner", "klancar_follower", "gvo_selector"},
        "gvo": {"goal_reference", "gvo_selector"},
        "dwa": {"dwa_planner"},
    }[method]
    assert expected <= seen


def test_scan_to_command_latency_is_below_one_period():
    s = load_scenario("head_on")
    nav = build_navigation_diagram(s, "gvo_rrt")
    sim = Simulator(nav.diagram)
    period = s.params.lidar.period
    root = sim.get_context()
    for k in (10, 11, 30):
        scan_time = k * period
        sim.AdvanceTo(scan_time + 0.006)
        scan = nav.lidar.GetOutputPort("scan").Eval(nav.lidar.GetMyContextFromRoot(root))
        tracks = nav.tracker.GetOutputPort("tracks").Eval(nav.tracker.GetMyContextFromRoot(root))
        diag = nav.gvo.GetOutputPort("diagnostics").Eval(nav.gvo.GetMyContextFromRoot(root))
        assert scan.t == pytest.approx(scan_time)
        assert tracks.t == pytest.approx(scan_time)  # tracked in the same instant
        latency = diag.t - scan.t
        assert 0 < latency < period and latency == pytest.approx(0.005)


def test_monitor_system_catches_a_collision_and_a_success():
    s = scenario_from_string(
        "world: {bounds: [0, 0, 6, 6]}\nrobot: {start: [1, 1, 0], goal: [5, 5]}\n"
        "pedestrians: [{waypoints: [[3, 3]], speed: 1.0}]\n"
    )
    for robot, peds, outcome in (
        ([2.6, 3.0, 0.0, 0.5, 0.0], [3.0, 3.0, 0, 0], "collision"),  # footprints overlap
        ([0.1, 3.0, 0.0, 0.3, 0.0], [3.0, 3.0, 0, 0], "collision"),  # in the west wall
        ([5.0, 5.1, 0.0, 0.0, 0.0], [3.0, 3.0, 0, 0], "success"),
        ([1.0, 1.0, 0.0, 0.0, 0.0], [3.0, 3.0, 0, 0], "running"),
    ):
        dut = EpisodeMonitor(s, 0.01)
        context = dut.CreateDefaultContext()
        dut.GetInputPort("robot_state").FixValue(context, np.array(robot, float))
        dut.GetInputPort("pedestrian_states").FixValue(context, np.array(peds, float))
        context.SetDiscreteState(dut.EvalUniquePeriodicDiscreteUpdate(context))
        m = metrics_from_state(dut.GetOutputPort("metrics").Eval(context))
        assert m["outcome"] == outcome
        if outcome == "collision":
            assert m["impact_speed"] == pytest.approx(robot[3])
    assert OUTCOMES[0] == "running"


def test_monitor_system_measures_clearances_and_path_by_hand():
    s = scenario_from_string(
        "world: {bounds: [0, 0, 6, 6], cylinders: [{center: [4, 1], radius: 0.5}]}\n"
        "robot: {start: [1, 1, 0], goal: [5, 5]}\n"
        "pedestrians: [{waypoints: [[3, 3]], speed: 1.0, radius: 0.3},"
        " {waypoints: [[1, 5]], speed: 1.0, radius: 0.25}]\n"
    )
    r = s.params.platform.robot_radius
    dut = EpisodeMonitor(s, 0.01)
    context = dut.CreateDefaultContext()
    peds = dut.GetInputPort("pedestrian_states")
    peds.FixValue(context, np.array([3.0, 3.0, 0, 0, 1.0, 5.0, 0, 0]))
    robot = dut.GetInputPort("robot_state")
    for pose in ([1.0, 1.0, 0.0, 0.2, 0.1], [2.0, 1.0, 0.0, 0.2, 0.3]):  # 1 m east
        robot.FixValue(context, np.array(pose))
        context.SetDiscreteState(dut.EvalUniquePeriodicDiscreteUpdate(context))
    m = metrics_from_state(dut.GetOutputPort("metrics").Eval(context))
    assert m["outcome"] == "running"
    assert m["path_length"] == pytest.approx(1.0)
    # At (2, 1): the cylinder's surface 1.5 m east, the south wall 1 m; at (1, 1) both walls
    # are 1 m away.
    assert m["min_static_clearance"] == pytest.approx(1.0 - r)
    # The first person, sqrt(5) m from (2, 1), is the nearer (the second is 4 m from (1, 1)).
    assert m["min_pedestrian_distance"] == pytest.approx(math.sqrt(5.0) - r - 0.3)
    assert m["mean_abs_dw_dt"] == pytest.approx(0.2 / 0.01)


def test_a_person_from_behind_collides_and_is_caught():
    """The lidar is blind behind: a fast person catching up hits the robot."""
    s = scenario_from_string(
        "time_limit: 20\nworld: {bounds: [0, 0, 12, 8]}\n"
        "robot: {start: [1.5, 4, 0], goal: [11, 4]}\n"
        "pedestrians: [{waypoints: [[0.4, 4], [11.5, 4]], speed: 1.5, sway: 0.0}]\n"
    )
    r = run_episode(s, "gvo", seed=0)
    assert r.outcome == "collision"
    assert r.impact_speed is not None and r.impact_speed >= 0
    assert r.sim_time_s < 10.0  # the episode ended there


@pytest.mark.slow
@pytest.mark.parametrize("name", ["empty_room", "head_on", "crossing"])
def test_builtin_scenarios_succeed_with_gvo_rrt(name):
    for seed in range(3):
        r = run_episode(load_scenario(name), "gvo_rrt", seed=seed)
        assert r.outcome == "success", (name, seed, r.to_dict())
        assert r.impact_speed is None
        if r.min_pedestrian_distance is not None:
            assert r.min_pedestrian_distance > 0.0


@pytest.mark.slow
@pytest.mark.parametrize("name", builtin_scenario_names())
def test_the_paper_profile_runs_every_builtin_scenario(name):
    """Algorithms 1 and 3 as written (every addition off) build and run on every built-in
    scenario: the first 2 s, no error, a finite trajectory, the robot under way or stopped by
    its own rule (an outcome, not an exception)."""
    s = load_scenario(name)
    s.time_limit = 2.0
    r = run_episode(s, "gvo_rrt", seed=0, profile="paper")
    assert r.profile == "paper" and r.outcome in OUTCOMES
    assert r.outcome != "running" and np.all(np.isfinite(r.trajectory))
    assert r.sim_time_s >= 1.9 or r.outcome in ("success", "collision")


@pytest.mark.slow
def test_every_plan_of_an_episode_says_where_its_path_came_from():
    """Each ok plan is a line in events.log naming its source and length, and the same
    source rides on the path the follower got (paths.csv's rows): the RRT*'s, by default."""
    r = run_episode(load_scenario("scene3"), "gvo_rrt", seed=0)
    lines = [m for _, c, m in r.events if c == "planner plan"]
    assert len(lines) == len(r.paths) >= 1
    for line, (_, x, y, source) in zip(lines, r.paths, strict=True):
        assert source in ("rrt_first", "rrt_informed")
        assert line.endswith(f"from {source}")
        # (the polyline through the path's 5 cm samples: within 1% of its arc length)
        chord = float(np.sum(np.hypot(np.diff(x), np.diff(y))))
        stated = float(line.split(": ")[1].split(" m ")[0])
        assert abs(chord - stated) <= 0.01 * stated + 0.005
    # The path driven over the first plan's length: the monitor's ground truth over the first
    # path's polyline.
    _, x, y, _ = r.paths[0]
    first = float(np.sum(np.hypot(np.diff(x), np.diff(y))))
    assert r.first_plan_length == pytest.approx(first)
    assert r.path_over_first_plan == pytest.approx(r.path_length / first)
    assert r.to_dict()["path_over_first_plan"] == r.path_over_first_plan
    assert "x the first plan" in r.summary_line()


def test_an_episode_without_a_planner_has_no_first_plan():
    s = scenario_from_string(
        "time_limit: 3\nworld: {bounds: [0, 0, 6, 4]}\nrobot: {start: [1, 2, 0], goal: [5, 2]}\n"
    )
    r = run_episode(s, "gvo", seed=0)
    assert r.first_plan_length is None and r.path_over_first_plan is None


@pytest.mark.slow
def test_same_seed_gives_byte_identical_trajectories(tmp_path):
    s = load_scenario("crossing")
    for k in (0, 1):
        write_episode(run_episode(s, "gvo_rrt", seed=4), tmp_path / f"run{k}")
    a = (tmp_path / "run0" / "trajectory.csv").read_bytes()
    b = (tmp_path / "run1" / "trajectory.csv").read_bytes()
    assert a == b and len(a) > 10_000
    other = run_episode(s, "gvo_rrt", seed=5)
    write_episode(other, tmp_path / "run2")
    assert (tmp_path / "run2" / "trajectory.csv").read_bytes() != a


RESULT_KEYS = {
    "scenario",
    "method",
    "seed",
    "outcome",
    "time_to_goal",
    "path_length",
    "min_pedestrian_distance",
    "min_static_clearance",
    "personal_space_time",
    "danger_rate",
    "impact_speed",
    "sim_time_s",
    "wall_time_s",
    "compute_ms",
}


@pytest.mark.slow
def test_cli_run_writes_its_files(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "crossing", "--method", "gvo", "--seed", "2", "--out", str(out)]) == 0
    assert "crossing gvo seed 2: success" in capsys.readouterr().out
    result = json.loads((out / "result.json").read_text())
    assert RESULT_KEYS <= set(result)
    assert result["outcome"] == "success" and result["time_to_goal"] > 0
    assert {"p50", "p99", "per_component"} <= set(result["compute_ms"])
    header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    assert header == ["t", "x", "y", "yaw", "v", "w", "ped0_x", "ped0_y"]
    rows = (out / "trajectory.csv").read_text().splitlines()[1:]
    times = np.array([float(r.split(",")[0]) for r in rows])
    np.testing.assert_allclose(np.diff(times), 0.01, atol=1e-9)  # the monitor's rate
    tracks = (out / "tracks.csv").read_text().splitlines()
    assert tracks[0].split(",")[:6] == ["t", "id", "px", "py", "vx", "vy"]
    assert len(tracks[0].split(",")) == 6 + 16 + 1 and len(tracks) > 10
    assert tracks[0].split(",")[-1] == "moving"
    # gvo plans nothing: paths.csv has its header only; the scenario is copied alongside.
    assert (out / "paths.csv").read_text().splitlines() == ["plan,t,x,y,source"]
    assert (out / "scenario.yaml").read_text() == Path(
        load_scenario("crossing").source
    ).read_text()


@pytest.mark.parametrize(
    "args,message",
    [
        (["no_such_scenario"], "no built-in scenario of that name"),
        (["head_on", "--method", "astar"], "--method = 'astar': must be one of gvo_rrt, gvo, dwa"),
        (["head_on", "--seed", "-2"], "--seed = -2: must be >= 0"),
        (["head_on", "--record", "x.gif"], "--record = 'x.gif': must end in .html"),
    ],
)
def test_cli_run_bad_input(args, message, capsys):
    assert main(["run", *args]) == 2
    assert message in capsys.readouterr().err


def test_cli_run_out_must_be_a_directory(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["run", "head_on", "--out", str(f)]) == 2
    assert "exists and is not a directory" in capsys.readouterr().err


@pytest.mark.slow
def test_a_robot_in_a_dead_end_turns_round_and_reaches_the_goal_behind_it():
    """Diagram: the robot starts at the end of a pocket 0.8 m wide, facing its end wall, the
    goal behind it. No path leaves within the turn limit of its heading (without the planner's
    turn in place the episode times out, the planner failing every retry); with it the robot
    turns round in place and drives out, never touching the pocket (simulator ground truth),
    and the log says why the path starts with a turn."""
    s = scenario_from_string(
        "time_limit: 25.0\n"
        "world: {bounds: [0, 0, 6, 4], walls: true, boxes: ["
        "{center: [3.7, 2.0], size: [0.2, 1.2]},"
        " {center: [2.8, 1.55], size: [1.6, 0.1]}, {center: [2.8, 2.45], size: [1.6, 0.1]}]}\n"
        "robot: {start: [3.2, 2.0, 0.0], goal: [1.0, 2.0]}\n"
    )
    r = run_episode(s, "gvo_rrt", seed=0)
    assert r.outcome == "success"
    assert r.min_static_clearance > 0.05
    assert any(component == "planner turn" for _, component, _ in r.events)


@pytest.mark.slow
def test_the_standing_berth_replans_wide_of_a_standing_person_in_closed_loop():
    """Diagram, the berth (the default, 1.0 m; set here explicitly): in
    ``stress_stand_then_walk`` the person (radius 0.3 m) stands 0.8 m beside the straight way.
    Once the perception maps it as a standing person, the planner replans (said in the log)
    to keep robot radius + margin + berth from its surface, measured against the person's
    true standing position; seed 4, where the robot without the berth meets the person
    stepping out, then succeeds."""
    import dataclasses as dc

    s = load_scenario("stress_stand_then_walk")
    s.params.planner = dc.replace(s.params.planner, standing_berth=1.0)
    r = run_episode(s, "gvo_rrt", seed=4)
    assert r.outcome == "success"
    assert any(c == "planner berth" and "replanned" in m for _, c, m in r.events)
    person = np.array(s.pedestrians[0].waypoints[0])
    _, first_x, first_y, _ = r.paths[0]
    assert np.min(np.hypot(first_x - person[0], first_y - person[1])) < 1.0  # straight by it
    t, x, y, _ = r.paths[1]
    assert t < s.pedestrians[0].start_time - s.pedestrians[0].start_time_jitter  # still standing
    keep = 0.3 + s.params.platform.robot_radius + s.params.planner.clearance_margin + 1.0
    assert np.min(np.hypot(x - person[0], y - person[1])) > keep - 0.1  # the grid's slack


@pytest.mark.slow
def test_behind_a_walker_in_a_corridor_too_narrow_to_pass_the_robot_trails():
    """Diagram, ``tracker.vacated_evidence``: a walker at about 0.5 m/s goes straight away
    from the robot down a 1.4 m corridor, their near side on floor their own body hid. With the
    evidence of the cells the beams cross, they are tracked moving, not mapped across the
    corridor: the robot follows behind them, never alongside (ground truth), and reaches the
    goal, which they walk past."""
    s = load_scenario("overtake_corridor_narrow")
    r = run_episode(s, "gvo_rrt", seed=0, overrides=["tracker.vacated_evidence=true"])
    assert r.outcome == "success", r.events
    traj, col = r.trajectory, r.trajectory_columns.index
    walking = traj[:, col("ped0_x")] < s.pedestrians[0].waypoints[-1][0] - 0.05
    behind = traj[walking, col("ped0_x")] - traj[walking, col("x")]
    assert np.min(behind) > 0.25 + s.params.platform.robot_radius  # never alongside
    assert r.min_pedestrian_distance > 0.0
