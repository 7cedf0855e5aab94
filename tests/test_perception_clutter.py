"""Random cluttered rooms (`drake_nav.rooms`) and closed-loop perception scoring
(`perception_eval.score_episode_dir`) against hand-built ground truth."""

import csv
import itertools
import json

import numpy as np
import pytest

from drake_nav.perception_eval import score_episode_dir
from drake_nav.planning import plan_on_scenario
from drake_nav.rooms import RoomSpec, random_room, write_room
from drake_nav.scenario import load_scenario, scenario_from_string, static_distance

SMALL = """\
time_limit: 10.0
world:
  bounds: [0.0, 0.0, 4.0, 3.0]
robot:
  start: [0.6, 1.5, 0.0]
  goal: [3.3, 1.5]
pedestrians:
  - waypoints: [[1.0, 2.5], [3.6, 2.5]]
    speed: 1.0
"""


def test_a_room_is_a_function_of_its_seed():
    assert random_room(7) == random_room(7)
    assert random_room(7) != random_room(8)


@pytest.mark.parametrize("seed", [3, 11, 29])
def test_rooms_are_valid_reachable_and_their_walkers_clear_the_obstacles(seed, tmp_path):
    s = load_scenario(write_room(tmp_path / f"room_{seed}.yaml", seed))
    spec = RoomSpec()
    assert spec.blocks[0] <= len(s.world.boxes) <= spec.blocks[1]
    assert spec.walkers[0] <= len(s.pedestrians) <= spec.walkers[1]
    # Every walker's legs keep the person's radius from the static geometry (scenario.py's own
    # distance function, not the generator's grid).
    for p in s.pedestrians:
        w = np.array(p.waypoints)
        for a, b in itertools.pairwise(w):
            pts = a + np.linspace(0, 1, 200)[:, None] * (b - a)
            assert static_distance(s, pts).min() >= p.radius
    # The planner finds the goal on the known geometry.
    assert plan_on_scenario(s, seed=0).status == "ok"


def _write_run(d, tracks, labels_from=0.0, hits=5, scan_period=0.1):
    """An episode directory by hand: the person walks +x at 1 m/s from (1.0, 2.5) over 2 s,
    the robot stands at (0.6, 1.5); scans every ``scan_period`` s see the person from
    ``labels_from``."""
    d.mkdir()
    (d / "scenario.yaml").write_text(SMALL)
    result = {"scenario": "small", "method": "gvo", "seed": 0, "outcome": "timeout"}
    result["compute_ms"] = {"per_component": {"clusterer": {"p50": 1.5}, "tracker": {"p50": 0.5}}}
    (d / "result.json").write_text(json.dumps(result))
    t = np.round(np.arange(0, 2.001, 0.01), 6)
    with open(d / "trajectory.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t", "x", "y", "yaw", "v", "w", "ped0_x", "ped0_y"])
        for ti in t:
            w.writerow([ti, 0.6, 1.5, 0.0, 0.0, 0.0, 1.0 + ti, 2.5])
    cov = [f"c{i}{j}" for i in range(4) for j in range(4)]
    with open(d / "tracks.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t", "id", "px", "py", "vx", "vy", *cov, "moving"])
        for row in tracks:
            w.writerow(row)
    (d / "paths.csv").write_text("plan,t,x,y,source\n")
    scan_t = np.round(np.arange(0, 2.001, scan_period), 6)
    labels = np.full((len(scan_t), 20), 0, np.int16)
    labels[scan_t >= labels_from - 1e-9, :hits] = 1
    np.savez(d / "scans.npz", t=scan_t, ranges=np.ones_like(labels, float), labels=labels)


def _track(t, tid, px, py, vx, vy, var, moving=1):
    c = np.diag([var, var, 0.04, 0.04]).ravel()
    return [t, tid, px, py, vx, vy, *c, moving]


def test_score_counts_phantoms_recall_and_errors(tmp_path):
    scans = np.round(np.arange(0, 2.001, 0.1), 6)
    tracks = [_track(t, 1, 1.1 + t, 2.5, 1.0, 0.0, 0.01) for t in scans if t >= 0.5 - 1e-9]
    tracks += [_track(t, 2, 3.5, 0.5, 0.8, 0.0, 0.01) for t in scans if t >= 1.5 - 1e-9]
    tracks += [_track(t, 3, 3.5, 1.0, 0.0, 0.0, 0.01, moving=0) for t in scans]  # standing
    _write_run(tmp_path / "run", tracks)
    s = score_episode_dir(tmp_path / "run")
    assert s.visible_scans == 16  # scans 0.5 .. 2.0: in view for 0.5 s and walking
    assert s.recalled_scans == 16 and s.recall == 1.0
    assert s.moving_track_scans == 16 + 6 and s.phantom_track_scans == 6
    assert s.phantom_rate == pytest.approx(6 / 22)
    assert np.sqrt(np.mean(s.position_sq_errors)) == pytest.approx(0.1, abs=1e-6)
    assert np.sqrt(np.mean(s.velocity_sq_errors)) == pytest.approx(0.0, abs=1e-6)
    assert s.mahalanobis_d2 == pytest.approx([1.0] * 16, abs=1e-6)  # 0.1^2 / 0.01
    assert s.ms_per_scan == pytest.approx(2.0)


def test_the_truth_is_taken_at_the_scan_time_between_logged_steps(tmp_path):
    # Scans at 15 Hz fall between the 100 Hz log's steps; a track exactly on the person at the
    # scan's time (1 mm std) has no error, where the next logged step is up to 10 mm ahead.
    scans = np.round(np.arange(0, 2.001, 1 / 15), 6)
    tracks = [_track(t, 1, 1.0 + t, 2.5, 1.0, 0.0, 1e-6) for t in scans if t >= 0.5]
    _write_run(tmp_path / "run", tracks, scan_period=1 / 15)
    s = score_episode_dir(tmp_path / "run")
    assert s.recalled_scans == len(tracks) == 23
    assert max(s.position_sq_errors) == pytest.approx(0.0, abs=1e-12)
    assert max(s.mahalanobis_d2) == pytest.approx(0.0, abs=1e-6)
    # The velocity's own d^2 under its covariance (0.04 (m/s)^2): 0.1 m/s off is 0.25.
    tracks = [_track(t, 1, 1.0 + t, 2.5, 1.1, 0.0, 1e-6) for t in scans if t >= 0.5]
    _write_run(tmp_path / "fast", tracks, scan_period=1 / 15)
    s = score_episode_dir(tmp_path / "fast")
    assert s.velocity_mahalanobis_d2 == pytest.approx([0.25] * 23, abs=1e-6)


def test_a_walker_tracked_but_not_flagged_moving_is_a_miss_counted_as_unflagged(tmp_path):
    """The walker's track follows them from 0.5 s, flagged moving only from 1.5 s: the 10
    scans 0.5 .. 1.4 are misses with a track on them (unflagged), the 6 after recalled; a
    standing track 1 m away is on no one."""
    scans = np.round(np.arange(0, 2.001, 0.1), 6)
    tracks = [
        _track(t, 1, 1.0 + t, 2.5, 1.0, 0.0, 0.01, moving=int(t >= 1.5 - 1e-9))
        for t in scans
        if t >= 0.5 - 1e-9
    ]
    tracks += [_track(t, 2, 3.5, 1.0, 0.0, 0.0, 0.01, moving=0) for t in scans]
    _write_run(tmp_path / "run", tracks)
    s = score_episode_dir(tmp_path / "run")
    assert (s.visible_scans, s.recalled_scans, s.unflagged_scans) == (16, 6, 10)


def test_a_person_comes_into_view_and_recall_waits_for_the_settle_time(tmp_path):
    _write_run(tmp_path / "run", [], labels_from=1.0)
    s = score_episode_dir(tmp_path / "run")
    assert s.visible_scans == 6 and s.recalled_scans == 0 and s.recall == 0.0  # 1.5 .. 2.0
    _write_run(tmp_path / "few", [], hits=2)  # 2 beams: not in view
    assert score_episode_dir(tmp_path / "few").visible_scans == 0


def test_score_needs_the_scans(tmp_path):
    _write_run(tmp_path / "run", [])
    (tmp_path / "run" / "scans.npz").unlink()
    with pytest.raises(Exception, match=r"holds no scans\.npz"):
        score_episode_dir(tmp_path / "run")


def test_room_spec_too_crowded_is_an_error():
    spec = RoomSpec(size=(4.0, 4.0), blocks=(60, 60), block_side=(0.8, 1.2))
    with pytest.raises(ValueError, match="no room with a reachable goal"):
        random_room(0, spec)
    with pytest.raises(ValueError, match=r"RoomSpec\.blocks = \(5, 2\): must be 0 <= low"):
        RoomSpec(blocks=(5, 2))
    assert scenario_from_string(random_room(1)).pedestrians
