"""What the reactive crowd costs: the CrowdSimulator's share of an episode's wall time.

    python benchmarks/crowd_cost.py [--people 10] [--seeds 3] [--models orca,social_force]

Runs the square crossing (CrowdNav's set, drawn per seed) with N people for each crowd model,
``gvo_rrt``, and prints per model: the crowd's update time (p50 and p99 per call, ms), its total
over the episode and that total's share of the episode's wall time (target: at most 10% with
10 people), beside the scripted crowd's episode wall time for scale. Wall-clock numbers: they
depend on the machine and its load.
"""

import argparse
import dataclasses as dc

import numpy as np

from drake_nav import load_scenario
from drake_nav.episode import run_episode


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--people", type=int, default=10)
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--models", default="orca,social_force")
    args = p.parse_args()
    base = load_scenario("square_crossing")
    base = dc.replace(base, generator=dc.replace(base.generator, people=args.people))
    print(f"square_crossing, {args.people} people, gvo_rrt, seeds 0-{args.seeds - 1}")
    print(
        "| model | episodes | crowd p50 / p99 (ms per update) | crowd total (s) | wall (s) "
        "| share of wall |"
    )
    print("|---|---:|---|---:|---:|---:|")
    for model in args.models.split(","):
        s = dc.replace(base, crowd_model=dc.replace(base.crowd_model, kind=model.strip()))
        shares, p50, p99, totals, walls = [], [], [], [], []
        for seed in range(args.seeds):
            r = run_episode(s, "gvo_rrt", seed)
            c = r.compute_ms["per_component"].get("crowd", {"p50": 0, "p99": 0, "total": 0})
            totals.append(c["total"] / 1e3)
            walls.append(r.wall_time_s)
            shares.append(c["total"] / 1e3 / r.wall_time_s)
            p50.append(c["p50"])
            p99.append(c["p99"])
        print(
            f"| {model} | {args.seeds} | {np.median(p50):.2f} / {np.max(p99):.2f} "
            f"| {np.mean(totals):.2f} | {np.mean(walls):.1f} | {100 * np.mean(shares):.1f}% |"
        )


if __name__ == "__main__":
    main()
