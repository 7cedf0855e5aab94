"""Full-stack real-time factor and per-component compute on the most cluttered built-in scene.

    python benchmarks/stack_rtf.py [--scenario NAME] [--seeds 3]

Runs `gvo_rrt` and `gvo` episodes (one core) and prints per method: outcome, simulated and
wall time, the real-time factor (goal >= 2x), the control cycle's p50 / p99 (target p99 <=
66 ms, one scan period) and each component's p50 / p99 / max, the planner's on its own.
Without --scenario it picks the built-in scenario with the most obstacles.
"""

import argparse

import numpy as np

from drake_nav import load_scenario, run_episode
from drake_nav.resources import builtin_scenario_names


def most_cluttered() -> str:
    def clutter(name):
        w = load_scenario(name).world
        return len(w.boxes) + len(w.cylinders)

    return max(builtin_scenario_names(), key=clutter)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenario", default=None)
    parser.add_argument("--seeds", type=int, default=3)
    args = parser.parse_args()
    name = args.scenario or most_cluttered()
    scenario = load_scenario(name)
    print(f"scenario {name}")
    for method in ("gvo_rrt", "gvo"):
        rtf, p99, outcomes, comps = [], [], [], {}
        for seed in range(args.seeds):
            r = run_episode(scenario, method, seed)
            rtf.append(r.sim_time_s / r.wall_time_s)
            p99.append(r.compute_ms["p99"])
            outcomes.append(r.outcome)
            for key, st in r.compute_ms["per_component"].items():
                comps.setdefault(key, []).append(st)
        print(
            f"{method}: outcomes {outcomes}, real-time factor {np.mean(rtf):.1f}x "
            f"(min {min(rtf):.1f}x; goal >= 2x), control cycle p99 {max(p99):.1f} ms "
            f"(target <= 66 ms, ratio {max(p99) / 66.0:.2f})"
        )
        for key, stats in comps.items():
            p50 = np.mean([s["p50"] for s in stats])
            q99 = max(s["p99"] for s in stats)
            mx = max(s["max"] for s in stats)
            print(f"  {key:<10} p50 {p50:6.2f} ms  p99 {q99:6.2f} ms  max {mx:6.2f} ms")


if __name__ == "__main__":
    main()
