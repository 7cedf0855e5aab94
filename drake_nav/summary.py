"""The bench's summary: per (scenario, method, swept values) the outcome rates with Wilson 95%
intervals and the metrics' statistics, written to ``summary.md`` and ``summary.csv``.
"""

import csv
import io
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from drake_nav.results_file import OUTCOMES, _fmt, _write_atomic
from drake_nav.sweep import combination_label

__all__ = [
    "STATISTICS",
    "SUMMARY_COLUMNS",
    "summarize",
    "summary_markdown",
    "wilson",
    "write_summary",
]


#: The summary's statistics of each metric: (metric, statistic, over which episodes). Means
#: skip missing values; ``successes``: the episodes that reached the goal; ``all``: every
#: episode (the metric is missing where it does not apply); ``finished``: those that did
#: not error.
STATISTICS = (
    ("time_to_goal", "mean", "successes"),
    ("time_to_goal", "std", "successes"),
    ("path_length", "mean", "finished"),
    ("min_pedestrian_distance", "mean", "finished"),
    ("min_pedestrian_distance", "min", "finished"),
    ("personal_space_time", "mean", "finished"),
    ("danger_rate", "mean", "finished"),
    ("impact_speed", "max", "finished"),
    ("mean_abs_dw_dt", "mean", "finished"),
    ("path_efficiency", "mean", "all"),
    ("personal_zone_time", "mean", "finished"),
    ("min_time_to_collision", "min", "finished"),
    ("stalled_time", "mean", "finished"),
    ("mean_abs_jerk", "mean", "finished"),
    ("control_p99_ms", "max", "finished"),
    ("planner_max_ms", "max", "finished"),
)

_RATES = tuple(f"{o}_rate" for o in OUTCOMES)
_INTERVALS = tuple(f"{o}_ci_{end}" for o in OUTCOMES[:3] for end in ("low", "high"))

SUMMARY_COLUMNS = (
    "scenario",
    "method",
    "runs",
    *_RATES,
    *_INTERVALS,
    "robot_fault_collisions",
    *(f"{metric}_{stat}" for metric, stat, _over in STATISTICS),
)


def _mean(values) -> float | None:
    v = [x for x in values if x is not None and math.isfinite(x)]
    return float(np.mean(v)) if v else None


def wilson(k: int, n: int) -> tuple[float, float]:
    """Wilson's 95% interval of a rate k / n (scipy's ``binomtest``)."""
    from scipy.stats import binomtest

    if n == 0:
        return (0.0, 1.0)
    ci = binomtest(k, n).proportion_ci(0.95, method="wilson")
    return float(ci.low), float(ci.high)


def summarize(rows: Sequence[dict]) -> list[dict]:
    """Per (scenario, method, swept values), in first-seen order: outcome rates with Wilson 95%
    intervals and metric statistics (``sweep``: the group's ((SECTION.FIELD, value), ...)).

    ``time_to_goal`` mean and std (population, ddof 0) and ``path_efficiency`` are over
    successes; path length and the comfort metrics over episodes that did not error;
    ``min_pedestrian_distance_min`` is the closest any episode came to a person,
    ``min_time_to_collision_min`` the least time to contact; ``robot_fault_collisions``
    counts the collisions the robot drove into (``at_fault`` robot).
    """
    groups: dict = {}
    for r in rows:
        groups.setdefault((r["scenario"], r["method"], tuple(r.get("sweep", ()))), []).append(r)
    out = []
    for (scen, method, sweep), rs in groups.items():
        n = len(rs)
        over = {
            "all": rs,
            "finished": [r for r in rs if r["outcome"] != "error"],
            "successes": [r for r in rs if r["outcome"] == "success"],
        }
        s = {"scenario": scen, "method": method, "sweep": sweep, "runs": n}
        for o in OUTCOMES:
            s[f"{o}_rate"] = sum(r["outcome"] == o for r in rs) / n
        for o in OUTCOMES[:3]:
            s[f"{o}_ci_low"], s[f"{o}_ci_high"] = wilson(sum(r["outcome"] == o for r in rs), n)
        s["robot_fault_collisions"] = sum(r.get("at_fault") == "robot" for r in rs)
        for metric, stat, population in STATISTICS:
            values = [r.get(metric) for r in over[population]]
            s[f"{metric}_{stat}"] = _STAT[stat](values)
        out.append(s)
    return out


def _present(values) -> list:
    return [v for v in values if v is not None]


_STAT = {
    "mean": lambda values: _mean(values),
    "std": lambda values: float(np.std(_present(values))) if _present(values) else None,
    "min": lambda values: min(_present(values)) if _present(values) else None,
    "max": lambda values: max(_present(values)) if _present(values) else None,
}


def _md(v, digits=2) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.{digits}f}"
    return str(v)


def summary_markdown(summary: Sequence[dict]) -> str:
    """The summary as a Markdown table (rates in %, times in s, distances in m)."""
    head = (
        "| scenario | method | runs | success | collision (robot's fault) | timeout | error "
        "| time to goal (s) | path (m) | path efficiency | min dist to person (m) mean / min "
        "| intimate / personal zone (s) | min TTC (s) | stalled (s) | impact (m/s) "
        "| control p99 (ms) |\n"
        "|---|---|---:|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n"
    )

    def rate(s, key):
        lo, hi = s[f"{key}_ci_low"], s[f"{key}_ci_high"]
        return f"{100 * s[f'{key}_rate']:.0f}% ({100 * lo:.0f}-{100 * hi:.0f})"

    swept = any(s.get("sweep") for s in summary)
    if swept:
        head = head.replace("| method |", "| method | parameters |", 1).replace(
            "|---|---|", "|---|---|---|", 1
        )
    lines = []
    for s in summary:
        params = f" {combination_label(s['sweep'])} |" if swept else ""
        ttg = (
            f"{s['time_to_goal_mean']:.2f} ± {s['time_to_goal_std']:.2f}"
            if s["time_to_goal_mean"] is not None
            else "-"
        )
        lines.append(
            f"| {s['scenario']} | {s['method']} |{params} {s['runs']} "
            f"| {rate(s, 'success')} | {rate(s, 'collision')} ({s['robot_fault_collisions']}) "
            f"| {rate(s, 'timeout')} | {100 * s['error_rate']:.0f}% | {ttg} "
            f"| {_md(s['path_length_mean'])} | {_md(s['path_efficiency_mean'])} "
            f"| {_md(s['min_pedestrian_distance_mean'])} "
            f"/ {_md(s['min_pedestrian_distance_min'])} "
            f"| {_md(s['personal_space_time_mean'])} / {_md(s['personal_zone_time_mean'])} "
            f"| {_md(s['min_time_to_collision_min'])} | {_md(s['stalled_time_mean'])} "
            f"| {_md(s['impact_speed_max'])} | {_md(s['control_p99_ms_max'], 1)} |"
        )
    return head + "\n".join(lines) + "\n"


def write_summary(
    summary: Sequence[dict],
    out: "str | Path",
    runs: int | None = None,
    profile: str = "default",
    overrides: Sequence[str] = (),
) -> None:
    """Write ``summary.md`` and ``summary.csv`` (atomically) to the bench directory."""
    out = Path(out)
    fields = list(dict.fromkeys(f for s in summary for f, _v in s.get("sweep", ())))
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow((*SUMMARY_COLUMNS[:2], *fields, *SUMMARY_COLUMNS[2:]))
    for s in summary:
        values = dict(s.get("sweep", ()))
        w.writerow(
            [_fmt(s[c]) for c in SUMMARY_COLUMNS[:2]]
            + [values.get(f, "") for f in fields]
            + [_fmt(s[c]) for c in SUMMARY_COLUMNS[2:]]
        )
    _write_atomic(out / "summary.csv", buf.getvalue())
    swept_text = ""
    if fields:
        over = {f: dict.fromkeys(dict(s["sweep"]).get(f) for s in summary) for f in fields}
        swept_text = (
            "Swept: "
            + "; ".join(f"{f} over {', '.join(v for v in vs if v)}" for f, vs in over.items())
            + " (every combination). "
        )
    intro = (
        "# drake-nav bench summary\n\n"
        f"Profile {profile}{''.join(f' --set {o}' for o in overrides)}. {swept_text}"
        "Rates over all runs with Wilson 95% intervals; collision (n): n of them the robot's "
        "fault (its speed toward the person above 0.1 m/s at contact); time to goal: mean ± "
        "std over successes; path efficiency: the shortest collision-free path over the path "
        "driven (successes); distances surface to surface; zones: time within 0.45 m "
        "(intimate) / 1.2 m (personal) of a person; min TTC: the least time to contact at "
        "constant velocities; impact: the largest speed of the robot (not of the person) at a "
        "collision.\n\n"
    )
    _write_atomic(out / "summary.md", intro + summary_markdown(summary))
