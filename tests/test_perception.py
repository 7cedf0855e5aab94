"""Perception systems and diagrams, judged against the simulator's ground truth."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_nav import load_scenario, scenario_from_string
from drake_nav.messages import Clusters, LidarScan, StaticMap, Tracks
from drake_nav.open_loop import build_open_loop_diagram
from drake_nav.params import ClustererParams, TrackerParams
from drake_nav.perception_eval import record_perception, score_perception
from drake_nav.scenario import static_distance
from drake_nav.systems.perception import KalmanTracker, LidarClusterer

PERIOD = 1.0 / 15.0


# --- system tests (FixValue -> simulate the system alone -> Eval) -----------------------------


def clusterer_dut():
    return LidarClusterer(
        ClustererParams(),
        bounds=[0, 0, 6, 6],
        num_beams=811,
        period=PERIOD,
        noise_std=0.02,
        tracker_params=TrackerParams(),
    )


def room_scan(pose, t=0.0, person=None):
    """Noise-free scan of a 6 x 6 room (and a person's circle) from pose."""
    angles = np.deg2rad(np.linspace(-135, 135, 811))
    th = pose[2] + angles
    c, s = np.cos(th), np.sin(th)
    with np.errstate(divide="ignore"):
        tx = np.where(c > 0, (6 - pose[0]) / c, np.where(c < 0, -pose[0] / c, np.inf))
        ty = np.where(s > 0, (6 - pose[1]) / s, np.where(s < 0, -pose[1] / s, np.inf))
    r = np.minimum(tx, ty)
    if person is not None:
        oc = np.array(pose[:2]) - person
        b = oc[0] * c + oc[1] * s
        disc = b**2 - (oc @ oc - 0.3**2)
        t_hit = -b - np.sqrt(np.maximum(disc, 0))
        r = np.where((disc > 0) & (t_hit > 0), np.minimum(r, t_hit), r)
    return LidarScan(r, angles, t)


def run_clusterer(scans, pose):
    dut = clusterer_dut()
    context = dut.CreateDefaultContext()
    dut.GetInputPort("robot_pose").FixValue(context, np.asarray(pose, float))
    dut.GetInputPort("tracks").FixValue(context, Tracks.empty())
    sim = Simulator(dut, context)
    for k, scan in enumerate(scans):
        dut.GetInputPort("scan").FixValue(context, scan)
        sim.AdvanceTo(k * PERIOD + 2e-3)
    return dut, context


def test_clusterer_maps_walls_and_offers_the_person():
    pose = [2.0, 3.0, 0.0]
    person = np.array([4.0, 3.2])
    scans = [room_scan(pose, k * PERIOD, person) for k in range(4)]
    dut, context = run_clusterer(scans, pose)
    clusters: Clusters = dut.GetOutputPort("clusters").Eval(context)
    static_map: StaticMap = dut.GetOutputPort("static_map").Eval(context)
    points = dut.GetOutputPort("static_points").Eval(context)
    classes = dut.GetOutputPort("beam_classes").Eval(context)
    assert clusters.t == pytest.approx(3 * PERIOD)
    assert len(clusters) == 1
    np.testing.assert_allclose(clusters.centers[0], person, atol=0.01)
    # The walls are occupied in the map; the free room in front of them is not.
    occ = static_map.occupied_points()
    assert np.min(np.min(np.column_stack([occ, 6 - occ]), axis=1)) >= -0.06
    inner = occ[np.min(np.column_stack([occ, 6 - occ]), axis=1) > 0.1]
    assert len(inner) == 0  # the untracked person is not mapped before it settles
    assert len(points) > 600 and np.all(classes[np.isfinite(scans[-1].ranges)] == 0)


@pytest.mark.parametrize("bad", ["nan", "inf", "zeros", "empty"])
def test_clusterer_survives_bad_scans_without_phantoms(bad):
    angles = np.deg2rad(np.linspace(-135, 135, 811))
    ranges = {
        "nan": np.full(811, np.nan),
        "inf": np.full(811, np.inf),
        "zeros": np.zeros(811),
        "empty": None,
    }[bad]
    if ranges is None:
        scans = [LidarScan(np.zeros(0), np.zeros(0), k * PERIOD) for k in range(5)]
    else:
        scans = [LidarScan(ranges, angles, k * PERIOD) for k in range(5)]
    dut, context = run_clusterer(scans, [2.0, 3.0, 0.0])
    assert len(dut.GetOutputPort("clusters").Eval(context)) == 0
    assert len(dut.GetOutputPort("static_points").Eval(context)) == 0
    assert not dut.GetOutputPort("static_map").Eval(context).occupied().any()


def test_clusterer_skips_a_scan_with_a_nan_pose():
    dut, context = run_clusterer([room_scan([2.0, 3.0, 0.0])], [np.nan, 3.0, 0.0])
    assert dut.GetOutputPort("static_map").Eval(context).t < 0  # never updated
    assert len(dut.GetOutputPort("static_points").Eval(context)) == 0


def test_tracker_system_follows_fixed_clusters():
    dut = KalmanTracker(TrackerParams(), period=PERIOD)
    context = dut.CreateDefaultContext()
    sim = Simulator(dut, context)
    v = np.array([0.5, 0.2])
    for k in range(30):
        t = k * PERIOD
        z = np.array([[1.0, 1.0]]) + v * t
        clusters = Clusters(z, [0.5], [20], z, [np.eye(2) * 1e-4], t=t)
        dut.GetInputPort("clusters").FixValue(context, clusters)
        sim.AdvanceTo(t + 3e-3)
    tracks: Tracks = dut.GetOutputPort("tracks").Eval(context)
    assert len(tracks) == 1 and tracks.confirmed[0] and tracks.moving[0]
    np.testing.assert_allclose(tracks.means[0, 2:], v, atol=0.05)
    assert tracks.t == pytest.approx(29 * PERIOD)


# --- diagrams against ground truth --------------------------------------------------------------


@pytest.fixture(scope="module")
def builtin_scores():
    scores = {}
    for name in ("head_on", "crossing", "empty_room"):
        s = load_scenario(name)
        for v in (0.0, 0.3):
            rec = record_perception(s, 10.0, v=v, map_every=3)
            scores[(name, v)] = (
                score_perception(
                    rec, static_geometry_distance=lambda p, s=s: static_distance(s, p)
                ),
                rec,
            )
    return scores


@pytest.mark.slow
def test_beam_classification_accuracy(builtin_scores):
    for (name, v), (score, _) in builtin_scores.items():
        assert score.static_precision >= 0.98, (name, v, score)
        if name != "empty_room":
            assert score.pedestrian_recall >= 0.90, (name, v, score)
            # Calling everything static must fail the precision bar: the metric has teeth.
            assert score.all_static_precision < 0.98, (name, v, score)


def test_no_ghosts_in_the_static_map(builtin_scores):
    for (name, v), (score, _) in builtin_scores.items():
        assert score.ghost_cells == 0, (name, v)


def test_track_accuracy_and_consistency(builtin_scores):
    n68 = n95 = n = 0
    for (name, v), (score, _) in builtin_scores.items():
        if name == "empty_room":
            assert score.track_scans == 0 and score.false_moving_scans == 0
            continue
        assert score.position_rmse <= 0.10, (name, v, score)
        assert score.velocity_rmse <= 0.20, (name, v, score)  # the target (docs/perception.md)
        assert score.ids_per_person == [1], (name, v, score)
        assert score.false_moving_scans == 0, (name, v, score)
        n68 += score.coverage_68 * score.track_scans
        n95 += score.coverage_95 * score.track_scans
        n += score.track_scans
    # Not over-confident over all track-scans (the 68% / 95% targets' lower ends). These
    # walkers keep a constant speed between waypoints, so the process noise calibrated on
    # walkers with a gait (docs/perception.md, 60-76% in never-seen rooms) makes their
    # ellipses conservative: about 81% here; 0.85 bounds a covariance inflated past use.
    assert 0.60 <= n68 / n <= 0.85
    assert n95 / n >= 0.90


TWO_PASSING = """
world: {bounds: [0, 0, 12, 8], walls: true}
robot: {start: [1.0, 6.5, -0.5], goal: [2, 7]}
pedestrians:
  - {waypoints: [[2.0, 3.6], [10.0, 3.6]], speed: 1.0}
  - {waypoints: [[10.0, 4.4], [2.0, 4.4]], speed: 1.0}
"""


@pytest.mark.slow
def test_two_people_passing_at_0p8_m_keep_their_ids():
    s = scenario_from_string(TWO_PASSING)
    rec = record_perception(s, 8.0)
    score = score_perception(rec, t_from=1.0)
    assert score.ids_per_person == [1, 1], score


OCCLUDED = """
world:
  bounds: [0, 0, 10, 8]
  walls: true
  boxes: [{center: [5.0, 5.0], size: [1.0, 0.6]}]
robot: {start: [5.0, 1.0, 1.5708], goal: [5, 2]}
pedestrians:
  - {waypoints: [[1.5, 6.0], [9.0, 6.0]], speed: 1.0}
"""


@pytest.mark.slow
def test_a_person_hidden_for_under_a_second_keeps_its_id():
    rec = record_perception(scenario_from_string(OCCLUDED), 8.0)
    # Behind the box (seen from the robot) for about 0.8 s around x = 5.
    hidden = [k for k, labels in enumerate(rec.labels) if not np.any(labels == 1)]
    walking = (rec.times > 1.0) & (rec.times < 7.0)
    gap = [k for k in hidden if walking[k]]
    assert 5 <= len(gap) <= 15  # the occlusion really happens, and is under a second
    score = score_perception(rec, t_from=1.0)
    assert score.ids_per_person == [1], score


POST = """
world:
  bounds: [0, 0, 10, 6]
  walls: true
  cylinders: [{center: [5.0, 2.2], radius: 0.3}]
robot: {start: [1.0, 3.2, 0.0], goal: [9, 3]}
"""


@pytest.mark.slow
def test_a_person_sized_post_never_becomes_a_moving_track():
    """The robot drives past a 0.3 m post: the post's visible arc changes, it never moves."""
    rec = record_perception(scenario_from_string(POST), 12.0, v=0.6)
    for tracks in rec.tracks:
        near = np.linalg.norm(tracks.means[:, :2] - [5.0, 2.2], axis=1) < 1.0
        assert not np.any(tracks.moving & tracks.confirmed & near)
    assert rec.robot[-1, 0] > 7.0  # it did drive past


STANDING = """
world: {bounds: [0, 0, 10, 8], walls: true}
robot: {start: [1.0, 4.0, 0.0], goal: [2, 4]}
pedestrians:
  - {waypoints: [[6.0, 6.0], [6.0, 1.0]], speed: 1.0, start_time: 3.0}
"""


def test_a_person_standing_still_is_flagged_moving_soon_after_walking_off():
    rec = record_perception(scenario_from_string(STANDING), 6.0)
    flagged = [
        rec.times[k]
        for k, tr in enumerate(rec.tracks)
        if np.any(
            tr.moving
            & tr.confirmed
            & (np.linalg.norm(tr.means[:, :2] - rec.pedestrians[k, 0, :2], axis=1) < 0.5)
        )
    ]
    delay = flagged[0] - 3.0
    assert 0.0 < delay < 0.6, delay  # measured: see the README


def test_perception_reads_no_ground_truth():
    built = build_open_loop_diagram(load_scenario("head_on"), 0.0, 0.0, perception=True)
    sources = {}
    for (system, port_index), (src, src_port) in built.diagram.connection_map().items():
        if system in (built.clusterer, built.tracker):
            name = system.get_input_port(port_index).get_name()
            sources[(system.get_name(), name)] = (
                src.get_name(),
                src.get_output_port(src_port).get_name(),
            )
    assert sources == {
        ("lidar_clusterer", "scan"): ("lidar", "scan"),
        ("lidar_clusterer", "robot_pose"): ("odometry", "robot_pose"),
        ("lidar_clusterer", "tracks"): ("kalman_tracker", "tracks"),
        ("kalman_tracker", "clusters"): ("lidar_clusterer", "clusters"),
        ("kalman_tracker", "robot_pose"): ("odometry", "robot_pose"),
        ("kalman_tracker", "scan"): ("lidar", "scan"),
    }


WALK_AT_ROBOT = """
world: {bounds: [0, 0, 10, 8], walls: true}
robot: {start: [1.0, 4.0, 0.0], goal: [2, 4]}
pedestrians:
  - {waypoints: [[8.0, 4.0], [3.5, 4.0]], speed: 1.0, start_time: 3.0, sway: 0.0}
"""


def _occupied_near(static_map, p, r):
    ys, xs = np.nonzero(static_map.log_odds > static_map.occupied_threshold)
    cx = static_map.origin[0] + (xs + 0.5) * static_map.resolution
    cy = static_map.origin[1] + (ys + 0.5) * static_map.resolution
    return int(np.sum(np.hypot(cx - p[0], cy - p[1]) <= r))


def test_where_a_person_stood_is_freed_when_it_walks_at_the_robot():
    """A person stands 3 s (long enough to be mapped), then walks straight at the robot: its
    body hides the spot it left from the lidar, so only knowing the spot was the person frees
    it (found in scene1, where the robot waited 7 s for a goal "in an obstacle")."""
    rec = record_perception(scenario_from_string(WALK_AT_ROBOT), 5.0)
    k_stand = int(np.searchsorted(rec.times, 2.9))
    assert _occupied_near(rec.maps[k_stand], [8.0, 4.0], 0.35) > 0  # it was mapped
    k_gone = int(np.searchsorted(rec.times, 4.2))  # 1.2 m away, still hiding the spot
    assert rec.pedestrians[k_gone, 0, 0] < 7.0
    assert _occupied_near(rec.maps[k_gone], [8.0, 4.0], 0.35) == 0
    # The wall beside the spot (never hidden) stays mapped.
    assert _occupied_near(rec.maps[k_gone], [10.0, 5.0], 0.1) > 0
