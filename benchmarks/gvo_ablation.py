"""The navigation stack's additions to the paper, one at a time, in closed loop.

    python benchmarks/gvo_ablation.py --out DIR [--variants paper,default,...]
        [--suites paper,stress] [--methods gvo_rrt] [--first-seed 20] [--runs 20] [--jobs 2]
    python benchmarks/gvo_ablation.py --out DIR --report [--markdown FILE]

Each variant is a ``drake-nav bench`` of the suites under a profile and overrides:
``paper`` (Algorithms 1 and 3 as written), ``default``, and ``default`` less one addition
(``no_<name>``: its switch off, the rest at the defaults; see VARIANTS). Results go to
``DIR/<variant>/<suite>/`` (a bench directory each: resumable, ``results.csv`` per episode).
Seeds 20-39 by default: never used to choose an addition or a default. The rows of the
current default and of the variants measured against it are committed in docs/ablation/
(``--out docs/ablation --report`` makes their table).

The report, per suite, variant and method: episodes; success, collisions with the robot above
0.1 m/s at contact (``impact``: a collision the robot drove into, not one it was walked into at
rest), all collisions and timeouts, each with a Wilson 95% interval; the difference in success
and in fast collisions from ``default`` on the same scenario and seed, with a paired bootstrap
95% interval (scenarios resampled, seeds within them); time to goal over the successes (mean,
bootstrap 95% interval) and mean |dw/dt| (rad/s^2). A difference whose interval excludes 0 is
marked: there the addition (or the profile) measurably changes the outcome.
"""

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

from drake_nav.summary import wilson

#: Impact speeds (m/s) above this count as collisions the robot drove into.
FAST = 0.1

#: Variant name -> (profile, overrides). Each ``no_*`` row switches one addition off.
VARIANTS: dict[str, tuple[str, tuple[str, ...]]] = {
    "paper": ("paper", ()),
    "default": ("default", ()),
    "no_acceleration_window": ("default", ("gvo.acceleration_window=null",)),
    "no_static_map": ("default", ("gvo.static_map=false",)),
    "no_escape": ("default", ("gvo.escape_speed=null",)),
    "no_turn_away": ("default", ("gvo.turn_away=false",)),
    "no_trailing_reach": ("default", ("gvo.trailing_reach=false",)),
    "no_brake_aware_fallback": ("default", ("gvo.brake_aware_fallback=false",)),
    "no_contact_fallback": ("default", ("gvo.contact_fallback=false",)),
    "no_stale_stop": ("default", ("gvo.stale_stop=false",)),
    "no_person_margin": ("default", ("gvo.person_margin=0",)),
    "no_tracker_maneuver": ("default", ("tracker.maneuver=false",)),
    "no_tracker_reacquire": ("default", ("tracker.reacquire=false",)),
    "no_standing_berth": ("default", ("planner.standing_berth=0",)),
    "no_evidence_window": ("default", ("tracker.evidence_window=null",)),
    "paper_planner": (
        "default",
        (
            "planner.informed_rounds=1",
            "planner.geodesic_informed=false",
            "planner.geodesic_levels=false",
            "planner.steer_turn=false",
            "planner.reachable_nearest=false",
        ),
    ),
    "no_free_space_evidence": ("default", ("tracker.free_space_evidence=false",)),
    "no_pose_uncertainty": ("default", ("clusterer.pose_uncertainty=false",)),
    "no_bounded_clearing": ("default", ("clusterer.bounded_clearing=false",)),
    "no_person_escape": ("default", ("gvo.person_escape=false",)),
    "with_blocked_lookahead": ("default", ("planner.blocked_lookahead=2.0",)),
    "with_standing_goal": ("default", ("planner.standing_goal=true",)),
    "no_vacated_evidence": ("default", ("tracker.vacated_evidence=false",)),
    "with_overtake": ("default", ("planner.overtake_lookahead=4.0",)),
    "with_coast_occluded": ("default", ("tracker.coast_occluded=true",)),
    "no_free_min_view": ("default", ("clusterer.free_min_view=null",)),
    "with_path_static_range": ("default", ("gvo.path_static_range=true",)),
    "with_coast_unseen": ("default", ("tracker.coast_unseen=true",)),
    "with_start_turn": ("default", ("planner.start_turn_rate=0.75",)),
    "no_blocked_own_clearance": ("default", ("planner.blocked_own_clearance=false",)),
    "with_hit_escape": ("default", ("gvo.hit_escape=true",)),
    "with_longest_speed_cap": ("default", ("gvo.longest_speed_cap=true",)),
    "with_yield_speed": ("default", ("gvo.yield_speed=true",)),
    "with_static_range_reach": ("default", ("gvo.static_range_reach=true",)),
    "with_stop_after": ("default", ("gvo.stop_after=1.0",)),
    "with_standing_floor": ("default", ("planner.standing_floor=0.3",)),
    # not an addition's switch: the paper profile with the default's weighting of its choice
    "paper_w_w_0.3": ("paper", ("gvo.w_w=0.3",)),
    # not an addition: the tracker's process noise calibrated on the development rooms
    "accel_noise_0.9": ("default", ("tracker.accel_noise_std=0.9",)),
}

#: Rows that restore the paper where the default departs from it (the departure is the addition:
#: the default's GVO considers static obstacles over its full range along a planned path too).
PAPER_RESTORED = ("with_path_static_range",)

#: The rows whose addition showed no benefit outside its interval (seeds 20-39, docs/gvo.md).
UNPROVEN = (
    "no_turn_away",
    "no_contact_fallback",
    "no_trailing_reach",
    "no_brake_aware_fallback",
    "no_static_map",
    "no_escape",
    "no_acceleration_window",
    "no_stale_stop",
    "no_tracker_maneuver",
    "no_tracker_reacquire",
    "no_standing_berth",
)
# default less every one of them at once: the joint test of switching them off, on fresh seeds
VARIANTS["lean"] = ("default", tuple(o for name in UNPROVEN for o in VARIANTS[name][1]))


def run(args) -> None:
    from drake_nav.bench import run_bench

    for variant in args.variants:
        profile, overrides = VARIANTS[variant]
        for suite in args.suites:
            out = Path(args.out) / variant / suite
            print(f"== {variant} / {suite}: --profile {profile} {' '.join(overrides)}", flush=True)
            run_bench(
                [suite],
                methods=args.methods,
                runs=args.runs,
                jobs=args.jobs,
                out=out,
                first_seed=args.first_seed,
                figures=False,
                progress=not args.quiet,
                profile=profile,
                overrides=overrides,
            )


def read_rows(path: Path) -> list[dict]:
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def _fast(row: dict) -> bool:
    return row["outcome"] == "collision" and float(row["impact_speed"] or 0.0) > FAST


def paired_difference(a: dict, b: dict, value, rng, draws: int = 2000, strata: bool = False):
    """Mean of value(a[key]) - value(b[key]) over the keys both hold, with a bootstrap 95%
    interval. a, b: {(scenario, seed): row}. None if no pair.

    By default the bootstrap resamples scenarios, then the seeds within each (episodes of one
    scenario are not independent draws of the suite; the interval speaks for rooms like these).
    With ``strata`` the scenarios are fixed strata and only the seeds within each are
    resampled: the interval speaks for these scenarios. The first gives exactly 0 in every
    draw that picks only scenarios the change leaves alone, so an effect confined to a few
    scenarios of a suite can never lie outside it; the second sees it."""
    keys = sorted(set(a) & set(b))
    if not keys:
        return None
    by_scene: dict = {}
    for k in keys:
        by_scene.setdefault(k[0], []).append(value(a[k]) - value(b[k]))
    groups = [np.array(v, float) for v in by_scene.values()]
    mean = float(np.mean(np.concatenate(groups)))
    stats = []
    for _ in range(draws):
        pick = range(len(groups)) if strata else rng.integers(0, len(groups), len(groups))
        vals = [groups[i][rng.integers(0, len(groups[i]), len(groups[i]))] for i in pick]
        stats.append(np.mean(np.concatenate(vals)))
    return mean, float(np.percentile(stats, 2.5)), float(np.percentile(stats, 97.5))


def _bootstrap_mean(values: list, rng, draws: int = 2000):
    if not values:
        return None
    v = np.asarray(values, float)
    means = [np.mean(v[rng.integers(0, len(v), len(v))]) for _ in range(draws)]
    return float(np.mean(v)), float(np.percentile(means, 2.5)), float(np.percentile(means, 97.5))


def _pct(k: int, n: int) -> str:
    lo, hi = wilson(k, n)
    return f"{k}/{n} ({100 * lo:.0f}-{100 * hi:.0f}%)"


def _diff(d) -> str:
    if d is None:
        return "-"
    mean, lo, hi = d
    mark = " **" if lo > 0 or hi < 0 else ""
    return f"{100 * mean:+.1f} ({100 * lo:+.1f}, {100 * hi:+.1f}){mark}"


def report(out: Path, seed: int = 0, strata: bool = False) -> str:
    """The markdown table of every variant found under ``out``; ``strata``: the differences'
    intervals resample the seeds within each scenario (``paired_difference``)."""
    rng = np.random.default_rng(seed)
    found: dict = {}
    for path in sorted(out.glob("*/*/results.csv")):
        variant, suite = path.parent.parent.name, path.parent.name
        for row in read_rows(path):
            key = (suite, variant, row["method"])
            found.setdefault(key, {})[(row["scenario"], int(row["seed"]))] = row
    order = {name: i for i, name in enumerate(VARIANTS)}
    lines = [
        "| suite | variant | method | episodes | success | collision > 0.1 m/s | collision "
        "(any) | timeout | success - default (pp) | fast collisions - default (pp) "
        "| time to goal (s) | mean abs dw/dt |",
        "|---|---|---|---:|---|---|---|---|---|---|---|---:|",
    ]
    for suite, variant, method in sorted(found, key=lambda k: (k[0], order.get(k[1], 99), k[2])):
        rows = found[(suite, variant, method)]
        n = len(rows)
        vals = list(rows.values())
        succ = sum(r["outcome"] == "success" for r in vals)
        fast = sum(_fast(r) for r in vals)
        coll = sum(r["outcome"] == "collision" for r in vals)
        tout = sum(r["outcome"] == "timeout" for r in vals)
        base = found.get((suite, "default", method))
        d_succ = d_fast = None
        if base is not None and variant != "default":
            won = lambda r: r["outcome"] == "success"  # noqa: E731
            d_succ = paired_difference(rows, base, won, rng, strata=strata)
            d_fast = paired_difference(rows, base, _fast, rng, strata=strata)
        ttg = _bootstrap_mean(
            [float(r["time_to_goal"]) for r in vals if r["outcome"] == "success"], rng
        )
        dwdt = np.mean([float(r["mean_abs_dw_dt"]) for r in vals if r["mean_abs_dw_dt"]])
        ttg_text = "-" if ttg is None else f"{ttg[0]:.2f} ({ttg[1]:.2f}-{ttg[2]:.2f})"
        lines.append(
            f"| {suite} | {variant} | {method} | {n} | {_pct(succ, n)} | {_pct(fast, n)} "
            f"| {_pct(coll, n)} | {_pct(tout, n)} | {_diff(d_succ)} | {_diff(d_fast)} "
            f"| {ttg_text} | {dwdt:.2f} |"
        )
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", required=True, help="the ablation's directory")
    p.add_argument("--variants", default="paper,default", help="comma-separated (see VARIANTS)")
    p.add_argument("--suites", default="paper,stress", help="comma-separated bench suites")
    p.add_argument("--methods", default="gvo_rrt", help="comma-separated (default gvo_rrt)")
    p.add_argument("--first-seed", type=int, default=20, help="the first seed (default 20)")
    p.add_argument("--runs", type=int, default=20, help="seeds per scenario (default 20)")
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: cores)")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument("--report", action="store_true", help="only print the table of DIR")
    p.add_argument("--markdown", metavar="FILE", help="also write the table to FILE")
    p.add_argument(
        "--strata",
        action="store_true",
        help="intervals of the differences resample seeds within each scenario, the scenarios "
        "fixed (the backward elimination's), not scenarios then seeds",
    )
    args = p.parse_args(argv)
    args.variants = [v.strip() for v in args.variants.split(",") if v.strip()]
    args.suites = [v.strip() for v in args.suites.split(",") if v.strip()]
    args.methods = [v.strip() for v in args.methods.split(",") if v.strip()]
    unknown = [v for v in args.variants if v not in VARIANTS]
    if unknown:
        p.error(f"--variants: unknown {', '.join(unknown)} (known: {', '.join(VARIANTS)})")
    if not args.report:
        run(args)
    table = report(Path(args.out), strata=args.strata)
    print(table, end="")
    if args.markdown:
        Path(args.markdown).write_text(table, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
