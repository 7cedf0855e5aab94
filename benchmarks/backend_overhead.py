"""What the bench's backends cost: 1 vs 2 local workers, the Ray backend against the process
backend, and the parent's single results.csv writer per row.

    python benchmarks/backend_overhead.py --out DIR [--suite paper] [--methods gvo_rrt]
        [--runs 5] [--first-seed 100]

Runs one bench of the suite three times in fresh directories, in one process: ``--backend
process --jobs 1``, ``--backend process --jobs 2`` and ``--backend ray --jobs 2`` (a local Ray
started for the bench and shut down after, both inside the timing). Prints each bench's wall
time, the speed-up of 2 workers over 1, the Ray backend's overhead over the process backend
with 2 workers (target: at most 10%), whether the two 2-worker benches wrote the same rows
(every column but the wall-clock ones), and the writer's cost: one results.csv row appended
(``os.write`` on O_APPEND + fsync) in microseconds, and as a share of an episode's mean wall
time. Wall-clock numbers: they depend on the machine and its load; run it on an idle machine.
"""

import argparse
import csv
import statistics
import sys
import tempfile
import time
from pathlib import Path

from drake_nav.bench import run_bench
from drake_nav.results_file import _Appender, read_results

#: Columns that depend on the machine's load, not on the episode.
WALL_CLOCK = ("wall_time_s", "control_p50_ms", "control_p99_ms", "planner_max_ms")


def _bench(out: Path, backend: str, jobs: int, args) -> float:
    start = time.perf_counter()
    run_bench(
        [args.suite],
        methods=args.methods.split(","),
        runs=args.runs,
        jobs=jobs,
        out=out,
        first_seed=args.first_seed,
        figures=False,
        progress=False,
        backend=backend,
    )
    return time.perf_counter() - start


def _table(out: Path) -> dict:
    with open(out / "results.csv", newline="") as f:
        return {
            (r["scenario"], r["method"], r["seed"]): {
                k: v for k, v in r.items() if k not in WALL_CLOCK
            }
            for r in csv.DictReader(f)
        }


def writer_cost_us(row: dict, n: int = 2000) -> float:
    """Microseconds per row appended by the bench's writer (median of 5 batches of n/5)."""
    with tempfile.TemporaryDirectory() as tmp:
        appender = _Appender(Path(tmp) / "results.csv")
        per = []
        for _ in range(5):
            start = time.perf_counter()
            for _ in range(n // 5):
                appender.append(row)
            per.append((time.perf_counter() - start) / (n // 5) * 1e6)
        appender.close()
    return statistics.median(per)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", required=True, help="a directory for the three benches")
    p.add_argument("--suite", default="paper")
    p.add_argument("--methods", default="gvo_rrt")
    p.add_argument("--runs", type=int, default=5)
    p.add_argument("--first-seed", type=int, default=100)
    args = p.parse_args()
    root = Path(args.out)
    if root.exists() and any(root.iterdir()):
        sys.exit(f"--out {root}: exists and is not empty (the benches must start fresh)")
    walls = {}
    for name, backend, jobs in (
        ("process_1", "process", 1),
        ("process_2", "process", 2),
        ("ray_2", "ray", 2),
    ):
        walls[name] = _bench(root / name, backend, jobs, args)
        print(f"{name:10s} {walls[name]:8.1f} s", flush=True)
    same = _table(root / "process_2") == _table(root / "ray_2")
    rows, _ = read_results(root / "process_2" / "results.csv")
    episodes = len(rows)
    mean_episode = statistics.mean(r["wall_time_s"] for r in rows.values())
    us = writer_cost_us(next(iter(rows.values())))
    print()
    print(
        f"{args.suite} suite, {args.methods}, seeds {args.first_seed}-"
        f"{args.first_seed + args.runs - 1}: {episodes} episodes per bench"
    )
    print("| measure | value | target |")
    print("|---|---:|---|")
    print(f"| process, 1 worker (s) | {walls['process_1']:.1f} | |")
    print(f"| process, 2 workers (s) | {walls['process_2']:.1f} | |")
    print(f"| ray, 2 workers (s) | {walls['ray_2']:.1f} | |")
    print(f"| speed-up, 2 workers over 1 | {walls['process_1'] / walls['process_2']:.2f}x | |")
    overhead = walls["ray_2"] / walls["process_2"] - 1
    print(f"| ray overhead over process (2 workers) | {100 * overhead:+.1f}% | <= 10% |")
    print(f"| same rows on both backends | {'yes' if same else 'NO'} | yes |")
    print(f"| writer: one row appended + fsync (us) | {us:.0f} | |")
    print(
        f"| writer: share of a mean episode ({mean_episode:.1f} s) | "
        f"{100 * us * 1e-6 / mean_episode:.4f}% | |"
    )


if __name__ == "__main__":
    main()
