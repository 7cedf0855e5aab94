"""Backward elimination of the stack's additions to the paper, one step at a time, resumable.

    python benchmarks/backward_elimination.py --out DIR [--set SECTION.FIELD=VALUE ...]
        [--candidates no_a,no_b,...] [--suites paper,stress] [--first-seed 110] [--runs 20]
        [--steps N] [--jobs 2] [--confirm-first-seed S] [--keep no_a,...]
    python benchmarks/backward_elimination.py --out DIR --report

The one-at-a-time rows of ``benchmarks/gvo_ablation.py`` measure each addition against a
default with every other addition on; switching off all of those whose rows showed no benefit
at once (``lean``) was measured worse (docs/gvo.md). The elimination answers which of them
carry the safety:

1. ``base``: the default with the ``--set`` overrides, on the suites' seeds
   ``first_seed ... first_seed + runs - 1`` (fresh ones: never used to choose anything).
2. For each candidate in order (the ``no_*`` rows of ``gvo_ablation.VARIANTS`` and those that
   restore the paper where the default departs from it, ``PAPER_RESTORED``; weakest first):
   the current stack less that addition, on the same seeds, paired with the current stack.
   The addition is **kept** where switching it off is worse outside its interval on any
   suite (the paired bootstrap 95% interval of the success difference lies below 0, or that
   of the collisions above 0.1 m/s above 0; the bootstrap resamples the seeds within each
   scenario, the suite's scenarios fixed strata, so that an effect confined to some of them
   is seen); otherwise it goes **off** and the stack less it becomes the current stack (the
   issue's rule: an addition whose benefit lies inside its interval is switched off).
   ``--keep NAME,...``: those candidates are kept whatever their rows say (a requirement the
   rule does not measure, named in docs/gvo.md); the record shows what the rule said.
3. ``--confirm-first-seed S``: the base and the final stack on seeds never used by the
   steps, paired: whether the eliminated stack holds on fresh seeds.

Each step is a ``drake-nav bench`` in ``DIR/<k>_<candidate>/<suite>/`` (``DIR/base/``,
``DIR/confirm_base/``, ``DIR/confirm_final/``), resumable; the decisions are recomputed from
the rows every time (the bootstrap is seeded), so an interrupted elimination resumes where it
stopped. ``--steps N`` runs at most N new steps and stops (a session's budget). The decisions
go to ``DIR/elimination.json`` (with ``--report``, only to ``--json FILE``) and to a markdown
table, which also shows, outside the rule, how many episodes changed, how many outcomes turned
to or from success and the paired time to goal.
"""

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import gvo_ablation

#: The removals in order, weakest addition first, by their rows against the default
#: (docs/gvo.md, seeds 20-39): fewest collisions above 0.1 m/s added when off (the two suites'
#: paired differences summed), then the most successes gained; each row's differences in pp
#: as (fast collisions paper, stress; success paper, stress). Not candidates, their benefit
#: measured outside its interval where their failure lives: the person margin (these suites),
#: the person escape (the CrowdNav sets), the free-space evidence (phantom walkers in
#: never-seen cluttered rooms), the bounded clearing (phantoms under faulty beams) and the pose
#: uncertainty (phantoms and ellipses under odometry noise; both benchmarks/perception_switch.py).
CANDIDATES = (
    "no_tracker_maneuver",  # (0.0, -0.7; +2.5, 0.0)
    "with_path_static_range",  # (0.0, -0.4; +1.2, +1.1): the paper's static range restored
    "no_brake_aware_fallback",  # (0.0, -0.4; 0.0, +1.4)
    "no_contact_fallback",  # (0.0, -0.4; -1.2, -0.4)
    "no_static_map",  # (0.0, 0.0; +2.5, 0.0)
    "no_stale_stop",  # (0.0, 0.0; 0.0, +1.4)
    "no_turn_away",  # (0.0, 0.0; +1.2, -0.4)
    "no_escape",  # (0.0, 0.0; -1.2, -0.7)
    "no_trailing_reach",  # (0.0, +0.7; +1.2, +1.1)
    "no_tracker_reacquire",  # (0.0, +0.7; 0.0, +1.1)
    "no_standing_berth",  # (0.0, +0.7; +1.2, -0.4)
    "no_acceleration_window",  # (+3.8, +1.1; -3.8, +1.8)
)

#: The bootstrap's seed: the same rows give the same decisions.
BOOTSTRAP_SEED = 0


def _removes_an_addition(name: str) -> bool:
    """A ``no_*`` row of gvo_ablation, or one that restores the paper where the default departs
    from it (``gvo_ablation.PAPER_RESTORED``)."""
    return name in gvo_ablation.VARIANTS and (
        name.startswith("no_") or name in gvo_ablation.PAPER_RESTORED
    )


def _rows(path: Path) -> dict:
    if not path.exists():
        return {}
    return {(r["scenario"], int(r["seed"])): r for r in gvo_ablation.read_rows(path)}


def _won(row: dict) -> bool:
    return row["outcome"] == "success"


#: What makes two runs of one (scenario, seed) the same episode, for the count of changed ones.
SAME_EPISODE = ("outcome", "time_to_goal", "path_length", "min_pedestrian_distance")


def compare(variant: dict, base: dict) -> dict:
    """The paired differences variant - base over the (scenario, seed) both hold: success and
    collisions above 0.1 m/s, each (mean, low, high) as fractions, with the counts; how many
    episodes changed at all (``SAME_EPISODE``) and how many outcomes turned to or from
    success; the time to goal (s) over the pairs both succeed in (the decisions use only
    success and fast collisions)."""
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    success = gvo_ablation.paired_difference(variant, base, _won, rng, strata=True)
    fast = gvo_ablation.paired_difference(variant, base, gvo_ablation._fast, rng, strata=True)
    keys = sorted(set(variant) & set(base))
    both = [k for k in keys if _won(variant[k]) and _won(base[k])]
    time = gvo_ablation.paired_difference(
        {k: variant[k] for k in both},
        {k: base[k] for k in both},
        lambda r: float(r["time_to_goal"]),
        np.random.default_rng(BOOTSTRAP_SEED + 1),
        strata=True,
    )
    return {
        "episodes": len(keys),
        "success": [sum(variant[k]["outcome"] == "success" for k in keys),
                    sum(base[k]["outcome"] == "success" for k in keys)],
        "fast": [sum(gvo_ablation._fast(variant[k]) for k in keys),
                 sum(gvo_ablation._fast(base[k]) for k in keys)],
        "d_success": success,
        "d_fast": fast,
        "changed": sum(any(variant[k][c] != base[k][c] for c in SAME_EPISODE) for k in keys),
        "better": sum(_won(variant[k]) and not _won(base[k]) for k in keys),
        "worse": sum(_won(base[k]) and not _won(variant[k]) for k in keys),
        "d_time": time,
    }  # fmt: skip


def worse_outside_interval(diff: dict) -> bool:
    """Whether the stack less an addition is measurably worse: its success interval lies
    below 0 or its fast-collision interval above 0."""
    s, f = diff["d_success"], diff["d_fast"]
    return (s is not None and s[2] < 0.0) or (f is not None and f[1] > 0.0)


def decide(variant_by_suite: dict, base_by_suite: dict) -> tuple[str, dict]:
    """``("kept", diffs)`` where switching the addition off is worse outside its interval on
    any suite, else ``("off", diffs)``. Both: {suite: {(scenario, seed): row}}."""
    diffs = {s: compare(variant_by_suite[s], base_by_suite[s]) for s in base_by_suite}
    kept = any(worse_outside_interval(d) for d in diffs.values())
    return ("kept" if kept else "off"), diffs


def _bench(out: Path, suites, overrides, args, runner) -> dict:
    from drake_nav.bench import run_bench

    for suite in suites:
        if args.dry:
            continue
        run_bench(
            [suite],
            methods=["gvo_rrt"],
            runs=args.runs,
            jobs=args.jobs,
            out=out / suite,
            first_seed=args.first_seed,
            figures=False,
            progress=not args.quiet,
            overrides=tuple(overrides),
            runner=runner,
        )
    return {s: _rows(out / s / "results.csv") for s in suites}


def _complete(by_suite: dict, expected: dict) -> bool:
    return all(len(by_suite.get(s, {})) == n for s, n in expected.items())


def eliminate(args, runner: Callable | None = None) -> dict:
    """Run (or, with ``args.dry``, only read) the elimination's steps; returns the record
    written to DIR/elimination.json."""
    out = Path(args.out)
    base_sets = list(args.set)
    record = {"base_overrides": base_sets, "first_seed": args.first_seed, "runs": args.runs,
              "suites": list(args.suites), "keep": list(args.keep), "steps": [], "off": [],
              "kept": []}  # fmt: skip
    base = _bench(out / "base", args.suites, base_sets, args, runner)
    expected = {s: len(base[s]) for s in args.suites}
    if not all(expected.values()):
        return record
    current, current_sets, new_steps = base, list(base_sets), 0
    for k, name in enumerate(args.candidates, start=1):
        step_dir = out / f"{k:02d}_{name}"
        sets = current_sets + list(gvo_ablation.VARIANTS[name][1])
        done = _complete({s: _rows(step_dir / s / "results.csv") for s in args.suites}, expected)
        if not done:
            if args.steps is not None and new_steps >= args.steps:
                break
            new_steps += 1
        variant = _bench(step_dir, args.suites, sets, args, runner)
        if not _complete(variant, expected):
            break
        decision, diffs = decide(variant, current)
        step = {"step": k, "candidate": name, "overrides": sets, "decision": decision,
                "diffs": diffs}  # fmt: skip
        if name in args.keep and decision == "off":
            step.update(decision="kept", by_rule="off")  # kept by --keep, against its rows
            decision = "kept"
        record["steps"].append(step)
        record[decision].append(name)
        if decision == "off":
            current, current_sets = variant, sets
    record["final_overrides"] = current_sets
    finished = len(record["steps"]) == len(args.candidates)
    if finished and args.confirm_first_seed is not None:
        confirm = argparse.Namespace(**{**vars(args), "first_seed": args.confirm_first_seed})
        c_base = _bench(out / "confirm_base", args.suites, base_sets, confirm, runner)
        c_final = _bench(out / "confirm_final", args.suites, current_sets, confirm, runner)
        if all(c_base.values()) and _complete(c_final, {s: len(c_base[s]) for s in c_base}):
            record["confirm"] = {
                "first_seed": args.confirm_first_seed,
                "diffs": {s: compare(c_final[s], c_base[s]) for s in args.suites},
            }
    return record


def _pp(d) -> str:
    if d is None:
        return "-"
    mark = " **" if d[1] > 0 or d[2] < 0 else ""
    return f"{100 * d[0]:+.1f} ({100 * d[1]:+.1f}, {100 * d[2]:+.1f}){mark}"


def _seconds(d) -> str:
    return "-" if d is None else f"{d[0]:+.2f} ({d[1]:+.2f}, {d[2]:+.2f})"


def report(record: dict) -> str:
    """The steps as a markdown table: per step and suite, the stack less the candidate against
    the current stack (successes, fast collisions, paired differences) and the decision."""
    lines = [
        "| step | candidate (the stack less the addition) | suite | episodes "
        "| success (less it / stack) | fast collisions (less it / stack) | success diff (pp) "
        "| fast collisions diff (pp) | decision | changed | better / worse "
        "| time to goal diff (s) |",
        "|---:|---|---|---:|---|---|---|---|---|---:|---|---|",
    ]
    rows = [(step["step"], step["candidate"],
             step["decision"] + (" (--keep; the rule: off)" if "by_rule" in step else ""),
             step["diffs"]) for step in record["steps"]]  # fmt: skip
    if "confirm" in record:
        first = record["confirm"]["first_seed"]
        rows.append(("confirm", f"final vs base (seeds from {first})", "-",
                     record["confirm"]["diffs"]))  # fmt: skip
    for step, candidate, decision, diffs in rows:
        for suite, d in diffs.items():
            lines.append(
                f"| {step} | {candidate} | {suite} | {d['episodes']} "
                f"| {d['success'][0]} / {d['success'][1]} | {d['fast'][0]} / {d['fast'][1]} "
                f"| {_pp(d['d_success'])} | {_pp(d['d_fast'])} | {decision} "
                f"| {d.get('changed', '-')} | {d.get('better', '-')} / {d.get('worse', '-')} "
                f"| {_seconds(d.get('d_time'))} |"
            )
    lines.append("")
    lines.append(f"off: {', '.join(record['off']) or 'none'}; kept: "
                 f"{', '.join(record['kept']) or 'none'}")  # fmt: skip
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None, runner: Callable | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", required=True, help="the elimination's directory")
    p.add_argument("--set", action="append", default=[], metavar="SECTION.FIELD=VALUE",
                   help="the base stack's overrides of the default (repeatable)")  # fmt: skip
    p.add_argument("--candidates", default=",".join(CANDIDATES),
                   help="rows of gvo_ablation (no_* or paper-restoring), in order")  # fmt: skip
    p.add_argument("--suites", default="paper,stress", help="comma-separated bench suites")
    p.add_argument("--first-seed", type=int, default=110, help="the steps' first seed (110)")
    p.add_argument("--runs", type=int, default=20, help="seeds per scenario (default 20)")
    p.add_argument("--steps", type=int, default=None, help="run at most N new steps")
    p.add_argument("--confirm-first-seed", type=int, default=None,
                   help="after the last step: base and final on these fresh seeds")  # fmt: skip
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: cores)")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument("--report", action="store_true", help="only read DIR and print the table")
    p.add_argument("--markdown", metavar="FILE", help="also write the table to FILE")
    p.add_argument("--json", metavar="FILE", help="the record's file (DIR/elimination.json)")
    p.add_argument("--keep", default="",
                   help="candidates kept whatever their rows say (a requirement outside the "
                   "rule, named in the docs), comma-separated")  # fmt: skip
    args = p.parse_args(argv)
    args.keep = [c.strip() for c in args.keep.split(",") if c.strip()]
    args.candidates = [c.strip() for c in args.candidates.split(",") if c.strip()]
    args.suites = [s.strip() for s in args.suites.split(",") if s.strip()]
    bad = [c for c in args.candidates if not _removes_an_addition(c)]
    if bad:
        p.error(
            f"--candidates: not a no_* or paper-restoring row of gvo_ablation: {', '.join(bad)}"
        )
    unknown = [c for c in args.keep if c not in args.candidates]
    if unknown:
        p.error(f"--keep: not a candidate: {', '.join(unknown)}")
    if len(set(args.candidates)) != len(args.candidates):
        p.error("--candidates: a candidate is named twice")
    if args.steps is not None and args.steps < 0:
        p.error(f"--steps {args.steps}: must be >= 0")
    args.dry = args.report
    from drake_nav.validation import ConfigError

    try:
        record = eliminate(args, runner)
    except ConfigError as e:  # a bad --set, checked by the bench before any episode runs
        p.error(str(e))
    if args.json or not args.report:
        record_path = Path(args.json) if args.json else Path(args.out) / "elimination.json"
        record_path.write_text(json.dumps(record, indent=1) + "\n")
    table = report(record)
    print(table, end="")
    if args.markdown:
        Path(args.markdown).write_text(table, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
