"""Perception in clutter, closed loop: phantom walkers, recall, errors and calibration on random
cluttered rooms (never used for tuning) and the stress suite.

    python benchmarks/perception_clutter.py --out DIR [--rooms 20] [--first-seed 5000]
        [--seeds 1] [--first-episode-seed 0] [--no-stress] [--methods gvo_rrt] [--jobs 2]
        [--profile P] [--set F=V ...]
    python benchmarks/perception_clutter.py --out DIR --report [--against BASE]

Writes ``--rooms`` random rooms (``drake_nav.rooms.random_room``, seeds ``--first-seed`` on:
10 x 10 m, 6-15 blocks, 0-8 pillars, 1-5 walkers on random routes) to ``DIR/rooms/``, runs them
and the stress suite as a bench that keeps every episode's scans (``DIR/bench/``: resumable),
then scores each episode's tracks against the simulator's truth
(``perception_eval.score_episode_dir``) and prints, per scenario and pooled:

- phantom rate: moving-flagged confirmed track-scans with no person within 1 m (target <= 5%);
- recall: (person, scan) pairs where the person walks, the lidar sees them (>= 3 beams, within
  8 m) and has for 0.5 s, with a moving track within 0.5 m (target >= 95%); of the misses,
  the share where a confirmed track not flagged moving lay within 0.5 m (tracked, not flagged);
- position and velocity RMSE of those tracks (targets <= 0.10 m, <= 0.20 m/s) and the share of
  their errors inside the 68% / 95% ellipses (targets 60-76%, >= 90%), and the velocity
  errors' inside the velocity covariance's (no target; what the GVO's t^2 Sigma_v grows from);
- clusterer + tracker ms per scan (median of the per-episode p50 sums; target <= 3 ms), and
  the episode's outcome and time to goal.

With a sweep (``--set F=A,B``) each value is reported on its own, then each against the
first, paired by scenario and seed: the pooled differences with bootstrap 95% intervals
(``perception_switch.paired_rate_difference``). ``--report --against BASE`` pairs DIR's
episodes with another run's (e.g. the default in BASE, a set of overrides in DIR).
"""

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from perception_switch import MEASURES, counts, paired_rate_difference, pooled

from drake_nav.perception_eval import score_episode_dir
from drake_nav.rooms import write_room

D2_68, D2_95 = 2.2958, 5.9915


def _pool(scores):
    out = {
        "moving": sum(s.moving_track_scans for s in scores),
        "phantom": sum(s.phantom_track_scans for s in scores),
        "visible": sum(s.visible_scans for s in scores),
        "recalled": sum(s.recalled_scans for s in scores),
        "unflagged": sum(s.unflagged_scans for s in scores),
    }
    pos = np.concatenate([s.position_sq_errors for s in scores]) if scores else np.zeros(0)
    vel = np.concatenate([s.velocity_sq_errors for s in scores]) if scores else np.zeros(0)
    d2 = np.concatenate([s.mahalanobis_d2 for s in scores]) if scores else np.zeros(0)
    d2v = np.concatenate([s.velocity_mahalanobis_d2 for s in scores]) if scores else np.zeros(0)
    out["pos_rmse"] = float(np.sqrt(pos.mean())) if len(pos) else float("nan")
    out["vel_rmse"] = float(np.sqrt(vel.mean())) if len(vel) else float("nan")
    out["cov68"] = float(np.mean(d2 <= D2_68)) if len(d2) else float("nan")
    out["cov95"] = float(np.mean(d2 <= D2_95)) if len(d2) else float("nan")
    out["vcov68"] = float(np.mean(d2v <= D2_68)) if len(d2v) else float("nan")
    out["vcov95"] = float(np.mean(d2v <= D2_95)) if len(d2v) else float("nan")
    out["ms"] = float(np.median([s.ms_per_scan for s in scores])) if scores else float("nan")
    return out


def _pct(k, n):
    return f"{100 * k / n:.1f}% ({k}/{n})" if n else "-"


def _line(name, pooled, extra=""):
    p = pooled
    missed = _pct(p["unflagged"], p["visible"] - p["recalled"])
    return (
        f"| {name} | {_pct(p['phantom'], p['moving'])} | {_pct(p['recalled'], p['visible'])} "
        f"| {missed} | {p['pos_rmse']:.3f} | {p['vel_rmse']:.3f} | {100 * p['cov68']:.0f}% "
        f"| {100 * p['cov95']:.0f}% | {100 * p['vcov68']:.0f}% / {100 * p['vcov95']:.0f}% "
        f"| {p['ms']:.2f} |{extra}"
    )


def episode_groups(rows: dict, runs: Path) -> dict:
    """The bench's scored episodes by (kind, method, sweep): kind ``rooms`` or ``stress``,
    sweep the row's ((SECTION.FIELD, value), ...) of a ``--set F=A,B`` sweep (``()``
    without). Each item is (scenario, seed, row, run directory); error rows and runs without
    scans are left out."""
    from drake_nav.sweep import combination_slug

    groups: dict = {}
    for key, row in sorted(rows.items(), key=lambda kv: (kv[0][3], kv[0][0], kv[0][1], kv[0][2])):
        scen, method, seed, sweep = key
        name = f"{scen}_{method}_{seed}"
        run = runs / (f"{name}_{combination_slug(sweep)}" if sweep else name)
        if row["outcome"] == "error" or not (run / "scans.npz").is_file():
            continue
        kind = "rooms" if scen.startswith("room_") else "stress"
        groups.setdefault((kind, method, sweep), []).append((scen, seed, row, run))
    return groups


def paired_arms(groups: dict) -> str:
    """Each swept arm against the sweep's first, paired by (scenario, seed) within a kind and
    method: the pooled measures' differences (arm - first) with their bootstrap 95% intervals
    (``perception_switch.paired_rate_difference``); empty without a sweep."""
    lines = []
    for kind, method in dict.fromkeys((k, m) for k, m, _s in groups):
        arms = [(sw, items) for (k, m, sw), items in groups.items() if (k, m) == (kind, method)]
        if len(arms) < 2:
            continue
        first_sweep, first = arms[0]
        base = {(sc, seed): counts(score) for sc, seed, _r, score in first}
        name = ", ".join(f"{f}={v}" for f, v in first_sweep)
        lines += [f"\n### {kind}, {method}: each arm against {name}, paired\n"]
        lines += ["| arm | pairs | " + " | ".join(MEASURES) + " |"]
        lines += ["|---|---:|" + "---|" * len(MEASURES)]
        for sweep, items in arms[1:]:
            arm = {(sc, seed): counts(score) for sc, seed, _r, score in items}
            keys = sorted(set(base) & set(arm))
            a, b = {k: base[k] for k in keys}, {k: arm[k] for k in keys}
            cells = []
            for m in MEASURES:
                d, lo, hi = paired_rate_difference(a, b, m)
                mark = " **" if lo > 0 or hi < 0 else ""
                v = pooled(list(b.values()), m)
                cells.append(
                    f"{100 * v:.1f}%, {100 * d:+.1f} ({100 * lo:+.1f}, {100 * hi:+.1f}){mark}"
                )
            label = ", ".join(f"{f}={v}" for f, v in sweep)
            lines.append(f"| {label} | {len(keys)} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + ("\n" if lines else "")


def scored_groups(out: Path, label: tuple = ()) -> dict:
    """:func:`episode_groups` of the bench in ``out`` with each episode scored; ``label``
    ((name, value), ...) is put before each group's sweep."""
    from drake_nav.results_file import read_results

    rows, _ = read_results(out / "bench" / "results.csv")
    return {
        (kind, method, (*label, *sweep)): [
            (scen, seed, row, score_episode_dir(run)) for scen, seed, row, run in items
        ]
        for (kind, method, sweep), items in episode_groups(rows, out / "bench" / "runs").items()
    }


def report(out: Path, against: Path | None = None) -> None:
    """Print the tables of ``out``; with ``against``, that directory's episodes first (the
    base every arm is paired with), its groups labelled ``bench=against``."""
    groups = {}
    if against is not None:
        groups.update(scored_groups(against, (("bench", str(against)),)))
        groups.update(scored_groups(out, (("bench", str(out)),)))
    else:
        groups = scored_groups(out)
    head = (
        "| scenario | phantom rate | recall | misses with a still track | pos RMSE (m) "
        "| vel RMSE (m/s) | in 68% | in 95% "
        "| velocity in 68% / 95% | ms/scan |"
    )
    for (kind, method, sweep), items in groups.items():
        swept = "".join(f", {f}={v}" for f, v in sweep)
        print(f"\n### {kind}, {method}{swept}: {len(items)} episodes\n")
        print(head + " outcome | time (s) |")
        print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|")
        for scen, seed, row, s in items:
            ttg = f"{row['time_to_goal']:.1f}" if row["time_to_goal"] is not None else "-"
            name = scen if kind == "rooms" else f"{scen} {seed}"
            print(_line(name, _pool([s]), f" {row['outcome']} | {ttg} |"))
        pooled = _pool([s for *_x, s in items])
        ok = [r for _s, _d, r, _x in items if r["outcome"] == "success"]
        ttg = np.mean([r["time_to_goal"] for r in ok]) if ok else float("nan")
        print(_line("**all**", pooled, f" {len(ok)}/{len(items)} success | {ttg:.1f} |"))
    print(paired_arms(groups), end="")
    print(
        "\ntargets: phantom <= 5% (moonshot 1%), recall >= 95%, pos RMSE <= 0.10 m, vel RMSE "
        "<= 0.20 m/s, 68% ellipse 60-76%, 95% ellipse >= 90%, <= 3 ms per scan"
    )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", required=True)
    p.add_argument("--rooms", type=int, default=20)
    p.add_argument("--first-seed", type=int, default=5000)
    p.add_argument("--seeds", type=int, default=1, help="episode seeds per scenario (1)")
    p.add_argument("--first-episode-seed", type=int, default=0, help="the first episode seed")
    p.add_argument("--no-stress", dest="stress", action="store_false", help="rooms only")
    p.add_argument("--methods", default="gvo_rrt")
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--profile", default="default")
    p.add_argument("--set", action="append", default=[])
    p.add_argument("--report", action="store_true", help="only score an existing DIR")
    p.add_argument(
        "--against",
        metavar="BASE",
        help="with --report: pair DIR's episodes with those of another run of this benchmark",
    )
    args = p.parse_args()
    out = Path(args.out)
    if not args.report:
        from drake_nav.bench import run_bench

        rooms = out / "rooms"
        rooms.mkdir(parents=True, exist_ok=True)
        paths = [
            str(write_room(rooms / f"room_{s}.yaml", s))
            for s in range(args.first_seed, args.first_seed + args.rooms)
        ]
        common = dict(
            methods=args.methods.split(","),
            jobs=args.jobs,
            out=out / "bench",
            figures=False,
            scans=True,
            profile=args.profile,
            overrides=args.set,
            progress=sys.stderr.isatty(),
        )
        run_bench(
            [*paths, *(["stress"] if args.stress else [])],
            runs=args.seeds,
            first_seed=args.first_episode_seed,
            **common,
        )
    report(out, Path(args.against) if args.against else None)


if __name__ == "__main__":
    main()
