"""One perception switch on and off, paired, on one scenario's seeds: where its failure lives.

    python benchmarks/perception_switch.py SCENARIO SECTION.FIELD --out DIR
        [--first-seed 200] [--runs 20] [--jobs 2]
    python benchmarks/perception_switch.py SCENARIO SECTION.FIELD --out DIR --report

The closed-loop ablation (``gvo_ablation.py``) measures an addition by the suites' success and
collisions; a perception switch answers a failure of the perception (phantom walkers, ellipses
that do not hold) that those rates hardly see. This runs the scenario's seeds with the switch
on (``SECTION.FIELD=true``) and off (``SECTION.FIELD=false``), both keeping the scans
(``DIR/on/``, ``DIR/off/``: benches, resumable), scores every episode against the simulator's
truth (``perception_eval.score_episode_dir``) and prints, pooled over the episodes, each arm's
phantom rate, recall, and position-ellipse coverage (68% / 95%), with the difference off - on
and its bootstrap 95% interval over the seeds (paired: a seed's two episodes are resampled
together). A difference whose interval excludes 0 is marked ``**``.
"""

import argparse
import sys
from pathlib import Path

import numpy as np

D2_68, D2_95 = 2.2958, 5.9915  # chi-square(2) quantiles

#: The measures, each a pooled ratio over the episodes (see counts).
MEASURES = ("phantom rate", "recall", "in 68%", "in 95%")


def counts(score) -> dict:
    """An episode's score as the counts the pooled measures sum."""
    d2 = np.asarray(score.mahalanobis_d2, float)
    return {
        "phantom rate": (score.phantom_track_scans, score.moving_track_scans),
        "recall": (score.recalled_scans, score.visible_scans),
        "in 68%": (int(np.sum(d2 <= D2_68)), len(d2)),
        "in 95%": (int(np.sum(d2 <= D2_95)), len(d2)),
    }


def pooled(episodes: list, measure: str) -> float:
    num = sum(e[measure][0] for e in episodes)
    den = sum(e[measure][1] for e in episodes)
    return num / den if den else float("nan")


def paired_rate_difference(on: dict, off: dict, measure: str, draws: int = 2000, seed: int = 0):
    """(off - on, low, high): the pooled ratio's difference and its bootstrap 95% interval,
    seeds resampled with their two episodes together. on, off: {seed: counts(...)}; a seed
    may be any sortable key, e.g. (scenario, seed)."""
    seeds = sorted(set(on) & set(off))
    rng = np.random.default_rng(seed)

    def diff(idx):
        return pooled([off[s] for s in idx], measure) - pooled([on[s] for s in idx], measure)

    n = len(seeds)
    stats = [diff([seeds[i] for i in rng.integers(0, n, n)]) for _ in range(draws)]
    lo, hi = np.nanpercentile(stats, [2.5, 97.5])
    return diff(seeds), float(lo), float(hi)


def _scores(bench_dir: Path) -> dict:
    from drake_nav.perception_eval import score_episode_dir

    out = {}
    for run in sorted((bench_dir / "runs").iterdir()):
        out[int(run.name.rsplit("_", 1)[1])] = counts(score_episode_dir(run))
    return out


def report(on: dict, off: dict, title: str) -> str:
    lines = [
        f"{title}: {len(set(on) & set(off))} seeds paired",
        "",
        "| measure | on | off | off - on (pp) |",
        "|---|---:|---:|---|",
    ]
    for m in MEASURES:
        d, lo, hi = paired_rate_difference(on, off, m)
        mark = " **" if lo > 0 or hi < 0 else ""
        a, b = pooled(list(on.values()), m), pooled(list(off.values()), m)
        lines.append(
            f"| {m} | {100 * a:.1f}% | {100 * b:.1f}% "
            f"| {100 * d:+.1f} ({100 * lo:+.1f}, {100 * hi:+.1f}){mark} |"
        )
    per = ", ".join(
        f"{s}: {on[s]['phantom rate'][0]} / {off[s]['phantom rate'][0]}" for s in sorted(on)
    )
    lines += ["", f"phantom track-scans per seed (on / off): {per}"]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("scenario", help="a built-in name or a scenario file")
    p.add_argument("switch", help="SECTION.FIELD of a boolean switch, on by default")
    p.add_argument("--out", required=True)
    p.add_argument("--first-seed", type=int, default=200)
    p.add_argument("--runs", type=int, default=20)
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--report", action="store_true", help="only score an existing DIR")
    args = p.parse_args(argv)
    out = Path(args.out)
    from drake_nav.validation import ConfigError

    if not args.report:
        from drake_nav.bench import run_bench

        for arm, value in (("on", "true"), ("off", "false")):
            try:
                run_bench(
                    [args.scenario],
                    methods=["gvo_rrt"],
                    runs=args.runs,
                    jobs=args.jobs,
                    out=out / arm,
                    first_seed=args.first_seed,
                    figures=False,
                    scans=True,
                    overrides=(f"{args.switch}={value}",),
                    progress=sys.stderr.isatty(),
                )
            except ConfigError as e:
                p.error(str(e))
    for arm in ("on", "off"):
        if not (out / arm / "runs").is_dir():
            p.error(f"--out {out}: no {arm}/runs/ (run without --report first)")
    on, off = _scores(out / "on"), _scores(out / "off")
    print(report(on, off, f"{args.scenario}, {args.switch} on / off"), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
