"""Clustering + tracking time per scan at 811 beams with 5 people (one core).

    python benchmarks/perception_speed.py [--duration 10]

Simulates a 12 x 10 m room with 5 walking people (the lidar only), records the scans and the
odometry, then replays them through the perception cores and times each stage per scan:
map explanation + DBSCAN + circle fits (``process_scan`` minus the map update), the map update
(free-space clearing), and the tracker step. Prints p50 / p99 in ms and the ratio of the
clustering + tracking total to the 3 ms target, after a 1 s start-up (the first scans cluster
everything: the map is empty) and for the start-up alone.

How DBSCAN's work is reduced: returns the static map already explains (cells with log-odds
above ``log_odds_explained``, 8-neighbourhood) are static without clustering, so in steady
state DBSCAN sees only the returns on people and on newly seen surfaces; and it uses brute-force
neighbours for those few hundred points.
"""

import argparse
import time

import numpy as np
from pydrake.systems.analysis import Simulator

import drake_nav.algorithms.occupancy as occupancy
from drake_nav import scenario_from_string
from drake_nav.algorithms.clustering import process_scan
from drake_nav.algorithms.occupancy import MapGrid
from drake_nav.algorithms.tracking import TrackState, tracker_step
from drake_nav.open_loop import build_open_loop_diagram
from drake_nav.systems.perception import clusterer_track_inputs, tracks_message

CROWD = """
world: {bounds: [0, 0, 12, 10], walls: true, boxes: [{center: [4, 7.5], size: [1, 1]}],
        cylinders: [{center: [8, 2.5], radius: 0.4}]}
robot: {start: [1, 5, 0], goal: [11, 5]}
pedestrians:
  - {waypoints: [[11, 1.5], [2, 1.5], [11, 1.5]], speed: 1.0}
  - {waypoints: [[2, 3.5], [11, 3.5], [2, 3.5]], speed: 0.8}
  - {waypoints: [[11, 6.0], [3, 6.0], [11, 6.0]], speed: 1.2}
  - {waypoints: [[6, 9.0], [6, 0.8], [6, 9.0]], speed: 0.9}
  - {waypoints: [[9, 9.0], [9, 4.5], [9, 9.0]], speed: 0.7}
"""
TARGET_MS = 3.0


def record(duration: float):
    scenario = scenario_from_string(CROWD, "crowd")
    built = build_open_loop_diagram(scenario, 0.3, 0.05, lidar=True)
    sim = Simulator(built.diagram)
    root = sim.get_context()
    period = scenario.params.lidar.period
    scans, poses = [], []
    for k in range(int(duration / period)):
        sim.AdvanceTo(k * period + 1e-3)
        scans.append(
            built.lidar.GetOutputPort("scan").Eval(built.lidar.GetMyContextFromRoot(root))
        )
        poses.append(
            built.odometry.GetOutputPort("robot_pose")
            .Eval(built.odometry.GetMyContextFromRoot(root))
            .copy()
        )
    return scenario, scans, poses


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=10.0)
    args = parser.parse_args()
    scenario, scans, poses = record(args.duration)
    cp, tp = scenario.params.clusterer, scenario.params.tracker
    grid = MapGrid.around(scenario.world.bounds, cp.map_margin, cp.map_resolution)
    log_odds = np.zeros(grid.shape)
    state = TrackState.empty(0.0)
    map_time = [0.0]
    original = occupancy.update_log_odds

    def timed_update(*a, **kw):
        start = time.perf_counter()
        out = original(*a, **kw)
        map_time[0] += time.perf_counter() - start
        return out

    occupancy.update_log_odds = timed_update
    rows = []
    for scan, pose in zip(scans, poses, strict=True):
        xy, moving, settled, radius, claim, _ids = clusterer_track_inputs(
            tracks_message(state, tp), scan.t, cp, tp.radius_floor_std**2
        )
        map_time[0] = 0.0
        start = time.perf_counter()
        res = process_scan(
            scan.ranges,
            scan.angles,
            pose,
            xy,
            moving,
            settled,
            log_odds,
            grid,
            cp,
            scenario.params.lidar.noise_std,
            radius,
            claim,
        )
        t_scan = time.perf_counter() - start
        start = time.perf_counter()
        state = tracker_step(
            state,
            scan.t,
            res.centers,
            res.center_covs,
            tp,
            res.radii,
            res.radius_vars,
            (cp.person_radius, cp.person_radius_std),
        )
        t_track = time.perf_counter() - start
        log_odds = res.log_odds
        rows.append(
            (scan.t, (t_scan - map_time[0]) * 1e3, map_time[0] * 1e3, t_track * 1e3, res.clustered)
        )
    data = np.array(rows)
    print(f"{len(scans)} scans, 811 beams, 5 people, {len(state)} tracks at the end")
    print(f"{'stage':<28} {'p50 ms':>7} {'p99 ms':>7}")
    for label, use in (
        ("steady state (t >= 1 s)", data[:, 0] >= 1.0),
        ("start-up (t < 1 s)", data[:, 0] < 1.0),
    ):
        d = data[use]
        print(label)
        total = d[:, 1] + d[:, 3]
        for name, col in (
            ("  clustering (DBSCAN, fits)", d[:, 1]),
            ("  map update", d[:, 2]),
            ("  tracking", d[:, 3]),
            ("  clustering + tracking", total),
            ("  all three", total + d[:, 2]),
        ):
            print(f"{name:<28} {np.median(col):7.2f} {np.percentile(col, 99):7.2f}")
        print(f"  points DBSCAN saw per scan: median {np.median(d[:, 4]):.0f}")
        print(f"  clustering + tracking p50 / 3 ms target: {np.median(total) / TARGET_MS:.2f}")


if __name__ == "__main__":
    main()
