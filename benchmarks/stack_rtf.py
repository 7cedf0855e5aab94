"""Full-stack real-time factor and per-component compute on a cluttered scene.

    python benchmarks/stack_rtf.py [--scenario NAME_OR_FILE | --room SEED] [--seeds 3]
        [--methods gvo_rrt,gvo]

Runs episodes one after another on one core and prints per method: outcomes, the real-time
factor by wall time (target >= 3x, moonshot 5x) and by the process's CPU time (the same on an
idle machine; on a busy one the CPU time still counts only this process's work), the control
cycle's p50 / p99 (target p99 <= 20 ms, moonshot 10 ms) and each component's p50 / p99 / max,
the planner's on its own. Without --scenario or --room it picks the built-in scenario with the
most obstacles; --room SEED draws a random cluttered room (drake_nav.rooms.random_room).
"""

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from drake_nav import load_scenario, run_episode
from drake_nav.resources import builtin_scenario_names
from drake_nav.rooms import write_room

RTF_TARGET = 3.0  # x real time
P99_TARGET = 20.0  # ms, the control cycle


def most_cluttered() -> str:
    def clutter(name):
        w = load_scenario(name).world
        return len(w.boxes) + len(w.cylinders)

    return max(builtin_scenario_names(), key=clutter)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--scenario", default=None, help="a built-in name or a scenario file")
    where.add_argument("--room", type=int, default=None, help="seed of a random room")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--methods", default="gvo_rrt,gvo")
    args = parser.parse_args()
    if args.room is not None:
        tmp = Path(tempfile.mkdtemp(prefix="stack_rtf_"))
        name = str(write_room(tmp / f"room_{args.room}.yaml", args.room))
    else:
        name = args.scenario or most_cluttered()
    scenario = load_scenario(name)
    print(f"scenario {name}")
    for method in args.methods.split(","):
        rtf, rtf_cpu, p50, p99, outcomes, comps = [], [], [], [], [], {}
        for seed in range(args.seeds):
            cpu = time.process_time()
            r = run_episode(scenario, method, seed)
            cpu = time.process_time() - cpu
            rtf.append(r.sim_time_s / r.wall_time_s)
            rtf_cpu.append(r.sim_time_s / cpu)
            p50.append(r.compute_ms["p50"])
            p99.append(r.compute_ms["p99"])
            outcomes.append(r.outcome)
            for key, st in r.compute_ms["per_component"].items():
                comps.setdefault(key, []).append(st)
        print(
            f"{method}: outcomes {outcomes}, real-time factor {np.mean(rtf):.2f}x by wall time "
            f"(min {min(rtf):.2f}x), {np.mean(rtf_cpu):.2f}x by CPU time (min "
            f"{min(rtf_cpu):.2f}x; target >= {RTF_TARGET:g}x, ratio "
            f"{np.mean(rtf_cpu) / RTF_TARGET:.2f}); control cycle p50 {np.mean(p50):.1f} ms, "
            f"p99 {max(p99):.1f} ms (target <= {P99_TARGET:g} ms, ratio "
            f"{max(p99) / P99_TARGET:.2f})"
        )
        for key, stats in comps.items():
            q50 = np.mean([s["p50"] for s in stats])
            q99 = max(s["p99"] for s in stats)
            mx = max(s["max"] for s in stats)
            print(f"  {key:<10} p50 {q50:6.2f} ms  p99 {q99:6.2f} ms  max {mx:6.2f} ms")


if __name__ == "__main__":
    main()
