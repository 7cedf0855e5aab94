"""The RRT* planner's additions to Algorithm 1, one at a time: what each buys.

    python benchmarks/planner_ablation.py [--maps 20] [--first-map 40] [--seeds 5] [--jobs 2]
                                          [--markdown FILE]

Runs the planner of ``benchmarks/planner_vs_ompl.py`` (same random maps, clearance, start and
goal) with its default PlannerParams, with each addition switched off in turn, and with every
addition off (``paper``: Algorithm 1 as written), on maps never used for tuning (the default
40-59; the additions were chosen on maps 0-19). ``--heading random`` draws the robot's start
heading per seed, as a replan in closed loop finds it (after a dodge, facing a wall); a plan
with no path leaving within the turn limit is then made again with a turn in place, as the
planner system does. Per configuration: plans that failed (with a
Wilson 95% interval), the smoothed length over the grid reference (the shortest grid routes,
shortcut and smoothed alike: a near-lower bound on that map) as a mean over every run with a
bootstrap 95% interval (maps resampled), the same less the default's on the same map and seed
(paired: positive where the switched-off addition shortens the paths), the share of runs within
3% of the reference, samples drawn (median, and the geometric mean of the ratio to the default's
on the same map and seed, with its interval), and planning time (median, p90, max; wall time,
so machine-dependent).
"""

import argparse
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from scipy.stats import binomtest

sys.path.insert(0, str(Path(__file__).resolve().parent))

import planner_vs_ompl as bench

from drake_nav.algorithms.rrt_star import plan_path
from drake_nav.params import PlannerParams
from drake_nav.seeding import rng_for

#: (name, the PlannerParams overrides, what the addition answers).
CONFIGS = (
    ("default", {}, ""),
    ("informed_rounds=1", {"informed_rounds": 1}, "one informed pass (the paper's)"),
    ("geodesic_levels off", {"geodesic_levels": False}, "the set is the whole informed set"),
    ("shrink_informed on", {"shrink_informed": True}, "c_best follows the tree (off by default)"),
    ("reachable_nearest off", {"reachable_nearest": False}, "extend the Euclidean nearest"),
    ("steer_turn off", {"steer_turn": False}, "steer in distance only"),
    ("geodesic_informed off", {"geodesic_informed": False}, "the ellipse alone"),
    ("paper", PlannerParams.PAPER_SWITCHES, "Algorithm 1 as written"),
)


def _one_map(job):
    k, seeds, configs, heading = job
    scenario = bench.random_map(k)
    cmap = bench.grid_map(scenario, 0.05)
    grid = bench.run_grid(scenario, 0.05, {})
    reference = grid["smooth"] if grid else np.nan
    out = []
    for name, overrides, _ in configs:
        params = bench.planner_params(overrides)
        for seed in range(seeds):
            pose = bench.POSE.copy()
            if heading == "random":  # a replan's robot faces anywhere (e.g. after a dodge)
                pose[2] = rng_for(seed, "heading", k).uniform(-np.pi, np.pi)
            start = time.perf_counter()
            samples = 0
            # As the planner system does: where no path leaves within the turn limit of the
            # heading, plan again with a turn in place at the start.
            for turn_in_place in (False, True):
                r = plan_path(
                    pose,
                    bench.GOAL,
                    cmap,
                    params,
                    robot_radius=bench.ROBOT_RADIUS,
                    kappa_max=bench.KAPPA,
                    rng=rng_for(seed, "planner", 0),
                    bounds=bench.BOUNDS,
                    turn_in_place=turn_in_place,
                )
                samples += r.samples
                if r.status == "ok":
                    break
            ms = (time.perf_counter() - start) * 1e3
            ratio = r.smooth["s"][-1] / reference if r.status == "ok" else np.nan
            out.append((name, k, seed, r.status == "ok", ratio, samples, ms))
    return out


def _wilson(k: int, n: int) -> tuple[float, float]:
    ci = binomtest(k, n).proportion_ci(0.95, method="wilson")
    return ci.low, ci.high


def _bootstrap_mean(per_map: list, rng: np.random.Generator) -> tuple[float, float]:
    """95% interval of the mean over runs, maps resampled with replacement (each map's runs
    stay together: runs on one map are not independent)."""
    means = []
    for _ in range(2000):
        pick = rng.integers(0, len(per_map), len(per_map))
        vals = np.concatenate([per_map[i] for i in pick])
        means.append(np.nanmean(vals))
    return float(np.percentile(means, 2.5)), float(np.percentile(means, 97.5))


def _by_map(rows, name, maps, column: int = 4) -> list:
    """Per map, a column (default the length ratio) of the configuration's runs, seed order."""
    return [np.array([r[column] for r in rows if r[0] == name and r[1] == k]) for k in maps]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--maps", type=int, default=20)
    parser.add_argument("--first-map", type=int, default=40, help="seed of the first map")
    parser.add_argument("--seeds", type=int, default=5, help="planner seeds per map")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes")
    parser.add_argument("--markdown", metavar="FILE", help="also write the table to FILE")
    parser.add_argument(
        "--only", metavar="NAME,...", help="these configurations (and the default) only"
    )
    parser.add_argument(
        "--heading",
        choices=("goal", "random"),
        default="goal",
        help="the robot's heading at the start: toward the goal (default) or drawn per seed",
    )
    args = parser.parse_args()
    maps = range(args.first_map, args.first_map + args.maps)
    configs = CONFIGS
    if args.only:
        names = set(args.only.split(","))
        unknown = names - {c[0] for c in CONFIGS}
        if unknown:
            parser.error(f"--only: no configuration {sorted(unknown)}")
        configs = tuple(c for c in CONFIGS if c[0] == "default" or c[0] in names)
    jobs = [(k, args.seeds, configs, args.heading) for k in maps]
    with ProcessPoolExecutor(args.jobs) as pool:
        rows = [row for part in pool.map(_one_map, jobs) for row in part]
    rng = np.random.default_rng(0)
    lines = [
        f"maps {maps.start}-{maps.stop - 1}, {args.seeds} planner seeds each "
        f"({args.maps * args.seeds} plans per configuration), start heading {args.heading}",
        "",
        "| configuration | what it means | failed (95% CI) | length / grid reference, mean "
        "(95% CI) | less default's, paired (95% CI) | within 3% | samples median "
        "| samples / default's, paired (95% CI) | ms median / p90 / max |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    default = _by_map(rows, "default", maps)
    default_samples = _by_map(rows, "default", maps, column=5)
    for name, _, meaning in configs:
        mine = [r for r in rows if r[0] == name]
        n, ok = len(mine), sum(r[3] for r in mine)
        lo, hi = _wilson(n - ok, n)
        per_map = _by_map(rows, name, maps)
        ratio = np.array([r[4] for r in mine])
        b_lo, b_hi = _bootstrap_mean(per_map, rng)
        # The same map and seed under both: the difference's mean and interval (positive: the
        # configuration's paths are longer, i.e. what it switches off shortens them).
        diff = [a - b for a, b in zip(per_map, default, strict=True)]
        d_lo, d_hi = _bootstrap_mean(diff, rng)
        paired = (
            "-"
            if name == "default"
            else f"{np.nanmean(np.concatenate(diff)):+.4f} ({d_lo:+.4f} to {d_hi:+.4f})"
        )
        # Samples drawn: the geometric mean of the per-plan ratio to the default's.
        logs = [
            np.log(a / b)
            for a, b in zip(_by_map(rows, name, maps, column=5), default_samples, strict=True)
        ]
        s_lo, s_hi = _bootstrap_mean(logs, rng)
        samples = (
            "-"
            if name == "default"
            else f"{np.exp(np.mean(np.concatenate(logs))):.2f} "
            f"({np.exp(s_lo):.2f}-{np.exp(s_hi):.2f})"
        )
        ms = np.array([r[6] for r in mine])
        lines.append(
            f"| {name} | {meaning or 'every addition on'} | {n - ok}/{n} "
            f"({100 * lo:.0f}-{100 * hi:.0f}%) | {np.nanmean(ratio):.3f} ({b_lo:.3f}-{b_hi:.3f})"
            f" | {paired} | {np.mean(ratio[np.isfinite(ratio)] <= 1.03):.0%} "
            f"| {np.median([r[5] for r in mine]):.0f} | {samples} | {np.median(ms):.0f} / "
            f"{np.percentile(ms, 90):.0f} / {ms.max():.0f} |"
        )
    text = "\n".join(lines)
    print(text)
    if args.markdown:
        Path(args.markdown).write_text(text + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
