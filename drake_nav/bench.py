"""Benchmarks over scenarios, methods and seeds: ``run_bench`` (``drake-nav bench``).

Every (scenario, method, seed) episode runs in a worker process (spawned, one BLAS thread each).
The parent alone writes ``DIR/results.csv``: one row per finished episode, appended with a
single ``write`` on an ``O_APPEND`` descriptor and fsync'ed, so a killed bench leaves at most one
torn last line. Restarted with the same arguments, a bench reads ``results.csv`` back, reports
and sets aside any corrupt line (to ``results.rejected.csv``; its episode runs again), and runs
only the episodes that are missing. ``DIR/bench.json`` records each scenario's file digest: a
scenario whose file changed since its rows were written makes the bench refuse (``--force``
starts over). Each episode's files go to ``DIR/runs/SCENARIO_METHOD_SEED/``; the summary
(``summary.md``, ``summary.csv``) and figures (``figures/``) are rewritten at the end.
"""

import csv
import dataclasses as dc
import hashlib
import io
import json
import math
import os
import re
import shutil
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from drake_nav.backends import BACKENDS, run_jobs
from drake_nav.metrics import SOCIAL_METRICS
from drake_nav.resources import builtin_scenario_names
from drake_nav.scenario import load_scenario
from drake_nav.sweep import combination_label, combination_slug, parse_sets
from drake_nav.validation import ConfigError

__all__ = [
    "FAULTS",
    "OUTCOMES",
    "RESULT_COLUMNS",
    "SUITES",
    "BenchJob",
    "expand_scenarios",
    "read_results",
    "run_bench",
    "summarize",
    "wilson",
    "write_summary",
]

#: Named sets of built-in scenarios (``drake-nav bench paper``).
SUITES: dict[str, tuple[str, ...]] = {
    "paper": ("scene1", "scene2", "scene3", "scene4"),
    # Faults and pedestrian behaviours (the robustness suite): every built-in stress_* scenario.
    "stress": tuple(n for n in builtin_scenario_names() if n.startswith("stress_")),
    # CrowdNav's standard sets (Chen et al. 2019): ORCA people drawn per seed.
    "crowdnav": ("circle_crossing", "circle_crossing_invisible", "square_crossing"),
    # The scenarios of Francis et al. 2023 (social-force people who see the robot).
    "social": tuple(n for n in builtin_scenario_names() if n.startswith("social_")),
}

#: Episode outcomes in results.csv; ``error`` is an episode whose simulation raised.
OUTCOMES = ("success", "collision", "timeout", "error")

_METRICS = (
    "time_to_goal",
    "path_length",
    "min_pedestrian_distance",
    "min_static_clearance",
    "personal_space_time",
    "danger_rate",
    "impact_speed",
    "mean_abs_dw_dt",
    *(m for m in SOCIAL_METRICS if m != "at_fault"),  # at_fault: a text column, below
)

#: Values of the at_fault column (empty: no collision with a person).
FAULTS = ("robot", "person")

#: Columns of results.csv (floats; empty = not applicable, e.g. time_to_goal of a collision).
RESULT_COLUMNS = (
    "scenario",
    "method",
    "profile",
    "seed",
    "outcome",
    *_METRICS,
    "control_p50_ms",
    "control_p99_ms",
    "planner_max_ms",
    "sim_time_s",
    "wall_time_s",
    "at_fault",
    "error",
)

#: The numeric columns of results.csv (empty: not applicable).
_NUMBER_COLUMNS = tuple(c for c in RESULT_COLUMNS[5:] if c not in ("at_fault", "error"))


@dc.dataclass(frozen=True)
class BenchJob:
    """One episode of a bench."""

    scenario: str  # the scenario's name (its key in results.csv)
    source: str  # the path it loads from
    method: str
    seed: int
    profile: str = "default"  # the parameter profile (drake_nav.profiles)
    overrides: tuple = ()  # SECTION.FIELD=VALUE strings applied after it (fixed and swept)
    sweep: tuple = ()  # this episode's combination of swept values: ((field, value), ...)
    scans: bool = False  # keep the episode's lidar scans (runs/.../scans.npz)

    @property
    def key(self) -> tuple:
        return (self.scenario, self.method, self.seed, self.sweep)

    @property
    def run_dir_name(self) -> str:
        name = f"{self.scenario}_{self.method}_{self.seed}"
        return f"{name}_{combination_slug(self.sweep)}" if self.sweep else name


def expand_scenarios(names: Sequence[str]) -> list:
    """Load the scenarios named (built-in names, YAML paths or suite names), in order, once each.

    Raises:
        ConfigError: an unknown name or a bad file (the loader's message), or two different files
            with one scenario name.
    """
    out, seen = [], {}
    for name in names:
        for item in SUITES.get(name, (name,)):
            s = load_scenario(item)
            if s.name in seen:
                if Path(seen[s.name]).resolve() != Path(s.source).resolve():
                    raise ConfigError(
                        None,
                        "SCENARIO",
                        item,
                        f"its name {s.name!r} is also the name of {seen[s.name]}",
                    )
                continue
            seen[s.name] = s.source
            out.append(s)
    return out


def _digest(path: str) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _fmt(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.6g}"
    return str(v)


def _row_from_result(job: BenchJob, result) -> dict:
    d = result.to_dict()
    comp = d["compute_ms"]
    planner = comp.get("per_component", {}).get("planner", {})
    row = {
        "scenario": job.scenario,
        "method": job.method,
        "profile": job.profile,
        "seed": job.seed,
    }
    row["outcome"] = d["outcome"]
    for k in _METRICS:
        row[k] = d[k]
    row["control_p50_ms"] = comp["p50"]
    row["control_p99_ms"] = comp["p99"]
    row["planner_max_ms"] = planner.get("max") if planner.get("calls") else None
    row["sim_time_s"] = d["sim_time_s"]
    row["wall_time_s"] = d["wall_time_s"]
    row["at_fault"] = d["at_fault"]
    row["error"] = ""
    row["sweep"] = job.sweep
    return row


def _error_row(job: BenchJob, message: str, wall: float) -> dict:
    row = dict.fromkeys(RESULT_COLUMNS)
    row.update(
        scenario=job.scenario,
        method=job.method,
        profile=job.profile,
        seed=job.seed,
        outcome="error",
    )
    row.update(wall_time_s=wall, error=message.replace("\n", " ")[:500], sweep=job.sweep)
    return row


def _run_job(job: BenchJob, runs_dir: str | None) -> dict:
    """Run one episode (in a worker); never raises: a failure becomes an ``error`` row."""
    from drake_nav.episode import run_episode, write_episode

    start = time.perf_counter()
    try:
        scenario = load_scenario(job.source)
        result = run_episode(
            scenario,
            job.method,
            job.seed,
            profile=job.profile,
            overrides=job.overrides,
            scans=job.scans and runs_dir is not None,
        )
        if runs_dir is not None:
            write_episode(result, Path(runs_dir) / job.run_dir_name)
        return _row_from_result(job, result)
    except Exception as e:  # reported in the row, counted as an `error` outcome
        return _error_row(job, f"{type(e).__name__}: {e}", time.perf_counter() - start)


# ---------------------------------------------------------------------------------------------
# results.csv


def _header(swept: Sequence[str] = ()) -> str:
    """results.csv's header: RESULT_COLUMNS, then one column per swept SECTION.FIELD."""
    return ",".join((*RESULT_COLUMNS, *swept))


def _csv_line(row: dict, swept: Sequence[str] = ()) -> str:
    values = dict(row.get("sweep", ()))
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow(
        [_fmt(row.get(c)) for c in RESULT_COLUMNS] + [values.get(f, "") for f in swept]
    )
    return buf.getvalue()


_SWEPT_COLUMN = re.compile(r"^[a-z_]+\.[a-z_0-9]+$")


def results_header(path: "str | Path") -> tuple[str, ...] | None:
    """The swept SECTION.FIELD columns of a results.csv (after RESULT_COLUMNS), or None when
    the file is missing or empty."""
    path = Path(path)
    if not path.exists():
        return None
    with open(path, encoding="utf-8", errors="replace") as f:
        head = f.readline().rstrip("\n")
    names = head.split(",")
    if not head or names[: len(RESULT_COLUMNS)] != list(RESULT_COLUMNS):
        return None
    return tuple(names[len(RESULT_COLUMNS) :])


def _parse_row(fields: list, swept: Sequence[str] = ()) -> dict:
    """One results.csv record as a typed row; ValueError says what is wrong."""
    n = len(RESULT_COLUMNS) + len(swept)
    if len(fields) != n:
        raise ValueError(f"{len(fields)} fields, expected {n}")
    raw = dict(zip(RESULT_COLUMNS, fields[: len(RESULT_COLUMNS)], strict=True))
    if not raw["scenario"] or not raw["method"]:
        raise ValueError("empty scenario or method")
    row: dict = {"scenario": raw["scenario"], "method": raw["method"], "profile": raw["profile"]}
    try:
        row["seed"] = int(raw["seed"])
    except ValueError:
        raise ValueError(f"seed = {raw['seed']!r} is not an integer") from None
    if raw["outcome"] not in OUTCOMES:
        raise ValueError(f"outcome = {raw['outcome']!r} is not one of {', '.join(OUTCOMES)}")
    row["outcome"] = raw["outcome"]
    for c in _NUMBER_COLUMNS:
        if raw[c] == "":
            row[c] = None
            continue
        try:
            row[c] = float(raw[c])
        except ValueError:
            raise ValueError(f"{c} = {raw[c]!r} is not a number") from None
    if row["outcome"] != "error" and row["sim_time_s"] is None:
        raise ValueError("sim_time_s is empty")
    if raw["at_fault"] not in ("", *FAULTS):
        raise ValueError(f"at_fault = {raw['at_fault']!r} is not one of {', '.join(FAULTS)}")
    row["at_fault"] = raw["at_fault"] or None
    row["error"] = raw["error"]
    values = fields[len(RESULT_COLUMNS) :]
    if any(not v for v in values):
        raise ValueError("a swept parameter's column is empty")
    row["sweep"] = tuple(zip(swept, values, strict=True))
    return row


def read_results(path: "str | Path", *, warn: Callable[[str], None] | None = None):
    """Read results.csv: (rows keyed by (scenario, method, seed, sweep), corrupt (line
    number, text, reason) list). ``sweep`` is the row's ((SECTION.FIELD, value), ...) of a
    parameter sweep, ``()`` without one. A duplicate key keeps the first row and counts the
    rest as corrupt."""
    path = Path(path)
    rows: dict = {}
    bad: list = []
    if not path.exists():
        return rows, bad
    data = path.read_bytes()
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        text = data.decode("utf-8", errors="replace")
    lines = text.split("\n")
    torn = lines[-1] != ""  # the last write did not finish its line
    if not torn:
        lines = lines[:-1]
    swept = results_header(path) or ()
    if any(not _SWEPT_COLUMN.match(name) for name in swept):
        raise ConfigError(
            str(path), "(header)", lines[0][:80], "columns after error must be SECTION.FIELD"
        )
    if lines and lines[0] != _header(swept) and lines[0].startswith("scenario,method,"):
        raise ConfigError(
            str(path),
            "(header)",
            lines[0][:80],
            "written by an earlier drake-nav (other columns): use --force to start over or "
            "another --out",
        )
    if not lines or lines[0] != _header(swept):
        head = lines[0] if lines else ""
        raise ConfigError(
            str(path),
            "(header)",
            head[:80],
            f"not a drake-nav results file (expected {','.join(RESULT_COLUMNS[:4])},...)",
        )
    for number, line in enumerate(lines[1:], start=2):
        try:
            if torn and number == len(lines):
                raise ValueError("incomplete last line (the bench was interrupted mid-write)")
            fields = next(csv.reader([line]))
            row = _parse_row(fields, swept)
            key = (row["scenario"], row["method"], row["seed"], row["sweep"])
            if key in rows:
                raise ValueError(f"duplicate of an earlier row for {key}")
            rows[key] = row
        except (ValueError, csv.Error, StopIteration) as e:
            bad.append((number, line, str(e) or type(e).__name__))
            if warn is not None:
                warn(f"{path}:{number}: corrupt row ({e}): {line[:60]!r}")
    return rows, bad


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _rewrite_results(path: Path, rows: dict, bad: list, swept: Sequence[str] = ()) -> None:
    """Set corrupt lines aside in results.rejected.csv and rewrite results.csv without them."""
    rejected = path.with_name("results.rejected.csv")
    with open(rejected, "a", encoding="utf-8") as f:
        for number, line, reason in bad:
            f.write(f"# line {number}: {reason}\n{line}\n")
    body = "".join(_csv_line(r, swept) for r in rows.values())
    _write_atomic(path, _header(swept) + "\n" + body)


class _Appender:
    """Appends rows to results.csv: one ``os.write`` per row on O_APPEND, then fsync."""

    def __init__(self, path: Path, swept: Sequence[str] = ()):
        self._swept = tuple(swept)
        if not path.exists():
            _write_atomic(path, _header(self._swept) + "\n")
        self._fd = os.open(path, os.O_WRONLY | os.O_APPEND)

    def append(self, row: dict) -> None:
        os.write(self._fd, _csv_line(row, self._swept).encode("utf-8"))
        os.fsync(self._fd)

    def close(self) -> None:
        os.close(self._fd)


# ---------------------------------------------------------------------------------------------
# progress


class _Progress:
    """A one-line progress bar on a terminal; one line per episode otherwise."""

    def __init__(self, total: int, done: int, stream=None, enabled: bool = True):
        self.total, self.done, self.stream = total, done, stream or sys.stderr
        self.enabled = enabled
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.start = time.perf_counter()
        self.started_at = done
        if enabled and done:
            self.stream.write(f"resuming: {done} of {total} episodes already in results.csv\n")

    def update(self, row: dict) -> None:
        self.done += 1
        if not self.enabled:
            return
        elapsed = time.perf_counter() - self.start
        ran = self.done - self.started_at
        eta = elapsed / ran * (self.total - self.done) if ran else 0.0
        frac = self.done / max(self.total, 1)
        bar = "#" * int(24 * frac) + "-" * (24 - int(24 * frac))
        what = f"{row['scenario']} {row['method']} seed {row['seed']}"
        if row.get("sweep"):
            what += f" {combination_label(row['sweep'])}"
        what += f": {row['outcome']}"
        text = (
            f"[{bar}] {self.done}/{self.total} {100 * frac:3.0f}% "
            f"{_clock(elapsed)} elapsed, eta {_clock(eta)}  {what}"
        )
        if self.tty:
            self.stream.write("\r\x1b[2K" + text)
            if self.done == self.total:
                self.stream.write("\n")
        else:
            self.stream.write(text + "\n")
        self.stream.flush()


def _clock(seconds: float) -> str:
    m, s = divmod(round(seconds), 60)
    return f"{m}:{s:02d}"


# ---------------------------------------------------------------------------------------------
# the bench


def _check_manifest(
    out: Path, scenarios, methods, force: bool, profile: str = "default", overrides=(), sweep=()
) -> dict:
    """Check DIR/bench.json against this bench (scenario digests, profile, fixed overrides and
    the swept fields; a sweep may gain values, not fields) and rewrite it."""
    manifest_path = out / "bench.json"
    digests = {s.name: {"source": s.source, "sha256": _digest(s.source)} for s in scenarios}
    config = {"profile": profile, "overrides": list(overrides)}
    swept = {name: list(values) for name, values in sweep}
    old, old_config, old_sweep = {}, None, {}
    if manifest_path.exists():
        try:
            manifest = json.loads(manifest_path.read_text(encoding="utf-8"))
            old = manifest["scenarios"]
            if not isinstance(old, dict):
                raise TypeError("scenarios is not a mapping")
            old_config = {
                "profile": manifest.get("profile", "default"),
                "overrides": manifest.get("overrides", []),
            }
            old_sweep = manifest.get("sweep", {})
            if not isinstance(old_sweep, dict):
                raise TypeError("sweep is not a mapping")
        except (ValueError, KeyError, TypeError) as e:
            raise ConfigError(
                str(manifest_path),
                "(root)",
                "...",
                f"unreadable bench manifest ({e}); use --force to start over",
            ) from None
    if not force and old_config is not None and old and old_config != config:
        raise ConfigError(
            None,
            "--out",
            str(out),
            f"holds results of --profile {old_config['profile']}"
            + "".join(f" --set {o}" for o in old_config["overrides"])
            + f", not of --profile {profile}"
            + "".join(f" --set {o}" for o in overrides)
            + "; use --force to discard them or another --out",
        )
    if not force and old and list(old_sweep) != list(swept):
        was = ", ".join(old_sweep) or "nothing"
        now = ", ".join(swept) or "nothing"
        raise ConfigError(
            None,
            "--out",
            str(out),
            f"holds a sweep over {was}, not over {now}; use --force to discard it or "
            "another --out",
        )
    if not force:
        for name, info in digests.items():
            if name in old and old[name].get("sha256") != info["sha256"]:
                raise ConfigError(
                    None,
                    "--out",
                    str(out),
                    f"holds results of a different scenario {name!r} (its file changed since: "
                    f"{old[name].get('source')}); use --force to discard them or another --out",
                )
    merged = {**old, **digests}
    for name, values in old_sweep.items():  # the values ever run stay listed
        swept[name] = list(dict.fromkeys([*values, *swept.get(name, [])]))
    manifest = {"version": 3, **config, "sweep": swept, "scenarios": merged}
    _write_atomic(manifest_path, json.dumps(manifest, indent=2) + "\n")
    return merged


def run_bench(
    scenarios: Sequence[str],
    methods: Sequence[str] = ("gvo_rrt", "gvo", "dwa"),
    runs: int = 10,
    jobs: int | None = None,
    out: "str | Path" = "out/bench",
    *,
    first_seed: int = 0,
    force: bool = False,
    figures: bool = True,
    keep_runs: bool = True,
    progress: bool = True,
    stream=None,
    profile: str = "default",
    overrides: Sequence[str] = (),
    backend: str = "process",
    address: str | None = None,
    runner: Callable | None = None,
    scans: bool = False,
) -> dict:
    """Run every (scenario, method, seed[, swept values]) episode not yet in
    ``out/results.csv``, then write the summary and figures. Returns
    ``{"rows": ..., "ran": n, "summary": ...}``.

    Args:
        scenarios: built-in names, YAML paths or suite names (``paper``).
        methods: navigation methods (``gvo_rrt``, ``gvo``, ``dwa``).
        runs: seeds per (scenario, method): first_seed ... first_seed + runs - 1.
        jobs: worker processes (default: the machine's cores); 1 runs in this process. With
            ``backend="ray"``: the local Ray's CPUs, or with ``address`` the most episodes in
            flight (default: as many as the cluster takes).
        out: the bench directory (created; an existing one is resumed).
        force: discard the directory's earlier results first.
        figures: write the PNG figures.
        keep_runs: write every episode's files to ``out/runs/``.
        profile: ``default`` or ``paper`` (:mod:`drake_nav.profiles`), for every episode.
        overrides: ``SECTION.FIELD=VALUE`` strings applied after the profile; a
            ``SECTION.FIELD=V1,V2,...`` is swept: the bench runs every combination of the
            swept fields' values (:mod:`drake_nav.sweep`).
        backend: ``process`` (local worker processes) or ``ray`` (:mod:`drake_nav.backends`).
        address: the Ray cluster to join (``ray`` only; default: a local Ray for the bench).
        runner: the episode function ``runner(job, runs_dir) -> row`` (a module-level
            function; default: run the episode with :func:`drake_nav.episode.run_episode`).
        scans: keep every episode's lidar scans and their true labels
            (``runs/.../scans.npz``, about 1.5 MB per 17 s; for ``render --scan`` and
            perception scoring).
    """
    from drake_nav.navigation import METHODS

    stream = stream or sys.stderr
    methods = list(dict.fromkeys(methods))
    if not methods:
        raise ConfigError(None, "--methods", "", "name at least one method")
    for m in methods:
        if m not in METHODS:
            raise ConfigError(None, "--methods", m, f"must be one of {', '.join(METHODS)}")
    if not isinstance(runs, int) or runs < 1:
        raise ConfigError(None, "--runs", runs, "must be an integer >= 1")
    if not isinstance(first_seed, int) or first_seed < 0:
        raise ConfigError(None, "--first-seed", first_seed, "must be an integer >= 0")
    if backend not in BACKENDS:
        raise ConfigError(None, "--backend", backend, f"must be one of {', '.join(BACKENDS)}")
    if address is not None and backend != "ray":
        raise ConfigError(None, "--address", address, "is for --backend ray")
    if jobs is None and not (backend == "ray" and address is not None):
        jobs = os.cpu_count() or 1
    if jobs is not None and (not isinstance(jobs, int) or jobs < 1):
        raise ConfigError(None, "--jobs", jobs, "must be an integer >= 1")
    if backend == "ray":
        from drake_nav.backends import import_ray

        import_ray()  # not installed: the install command, before anything runs
    loaded = expand_scenarios(scenarios)
    if not loaded:
        raise ConfigError(None, "SCENARIO", "", "name at least one scenario")
    from drake_nav.profiles import configure_params

    sweep = parse_sets(tuple(overrides))
    combinations = sweep.combinations()
    for s in loaded:  # a bad profile or override is an error now, not in every episode
        for combination in combinations:
            configure_params(s.params, profile, sweep.overrides(combination))
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ConfigError(None, "--out", str(out), "exists and is not a directory")
    if force and out.exists():
        for name in (
            "results.csv",
            "results.rejected.csv",
            "bench.json",
            "summary.md",
            "summary.csv",
        ):
            (out / name).unlink(missing_ok=True)
        for name in ("runs", "figures"):
            shutil.rmtree(out / name, ignore_errors=True)
    out.mkdir(parents=True, exist_ok=True)
    swept_values = tuple(zip(sweep.fields, sweep.values, strict=True))
    _check_manifest(out, loaded, methods, force, profile, sweep.fixed, swept_values)
    results_path = out / "results.csv"
    on_file = results_header(results_path)
    if on_file is not None and on_file != sweep.fields:
        raise ConfigError(
            str(results_path),
            "(header)",
            ",".join(on_file) or "(no swept columns)",
            f"its swept columns are not this bench's ({', '.join(sweep.fields) or 'none'}); "
            "use --force to start over or another --out",
        )
    rows, bad = read_results(results_path, warn=lambda m: stream.write(f"warning: {m}\n"))
    if bad:
        _rewrite_results(results_path, rows, bad, sweep.fields)
        stream.write(
            f"warning: {len(bad)} corrupt row(s) of {results_path} moved to "
            f"{results_path.with_name('results.rejected.csv')}; their episodes run again\n"
        )
    wanted = [
        BenchJob(s.name, s.source, m, seed, profile, sweep.overrides(c), c, scans)
        for c in combinations
        for seed in range(first_seed, first_seed + runs)
        for s in loaded
        for m in methods
    ]
    todo = [j for j in wanted if j.key not in rows]
    bar = _Progress(len(wanted), len(wanted) - len(todo), stream, progress)
    runs_dir = str(out / "runs") if keep_runs else None
    appender = _Appender(results_path, sweep.fields)

    def on_row(job: BenchJob, row: dict) -> None:
        appender.append(row)
        rows[job.key] = row
        bar.update(row)

    try:
        run_jobs(
            todo,
            runner or _run_job,
            on_row,
            _error_row,
            backend=backend,
            jobs=jobs,
            runs_dir=runs_dir,
            address=address,
        )
    finally:
        appender.close()
    selected = [rows[j.key] for j in wanted]
    summary = summarize(selected)
    write_summary(summary, out, runs=runs, profile=profile, overrides=sweep.fixed)
    if figures:
        from drake_nav.plots import bench_figures

        bench_figures(out, selected, summary)
    return {"rows": selected, "ran": len(todo), "summary": summary}


# ---------------------------------------------------------------------------------------------
# summary

SUMMARY_COLUMNS = (
    "scenario",
    "method",
    "runs",
    "success_rate",
    "collision_rate",
    "timeout_rate",
    "error_rate",
    "success_ci_low",
    "success_ci_high",
    "collision_ci_low",
    "collision_ci_high",
    "timeout_ci_low",
    "timeout_ci_high",
    "robot_fault_collisions",
    "time_to_goal_mean",
    "time_to_goal_std",
    "path_length_mean",
    "min_pedestrian_distance_mean",
    "min_pedestrian_distance_min",
    "personal_space_time_mean",
    "danger_rate_mean",
    "impact_speed_max",
    "mean_abs_dw_dt_mean",
    "path_efficiency_mean",
    "personal_zone_time_mean",
    "min_time_to_collision_min",
    "stalled_time_mean",
    "mean_abs_jerk_mean",
    "control_p99_ms_max",
    "planner_max_ms_max",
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
        rate = {o: sum(r["outcome"] == o for r in rs) / n for o in OUTCOMES}
        ok = [r for r in rs if r["outcome"] != "error"]
        ttg = [r["time_to_goal"] for r in rs if r["outcome"] == "success"]
        ttg = [t for t in ttg if t is not None]
        dmin = [
            r["min_pedestrian_distance"] for r in ok if r["min_pedestrian_distance"] is not None
        ]
        impact = [r["impact_speed"] for r in ok if r["impact_speed"] is not None]
        p99 = [r["control_p99_ms"] for r in ok if r["control_p99_ms"] is not None]
        pmax = [r["planner_max_ms"] for r in ok if r["planner_max_ms"] is not None]
        ci = {o: wilson(sum(r["outcome"] == o for r in rs), n) for o in OUTCOMES}
        ttc = [r.get("min_time_to_collision") for r in ok]
        ttc = [x for x in ttc if x is not None]
        out.append(
            {
                "scenario": scen,
                "method": method,
                "sweep": sweep,
                "runs": n,
                "success_rate": rate["success"],
                "collision_rate": rate["collision"],
                "timeout_rate": rate["timeout"],
                "error_rate": rate["error"],
                "success_ci_low": ci["success"][0],
                "success_ci_high": ci["success"][1],
                "collision_ci_low": ci["collision"][0],
                "collision_ci_high": ci["collision"][1],
                "timeout_ci_low": ci["timeout"][0],
                "timeout_ci_high": ci["timeout"][1],
                "robot_fault_collisions": sum(r.get("at_fault") == "robot" for r in rs),
                "time_to_goal_mean": float(np.mean(ttg)) if ttg else None,
                "time_to_goal_std": float(np.std(ttg)) if ttg else None,
                "path_length_mean": _mean(r["path_length"] for r in ok),
                "min_pedestrian_distance_mean": _mean(dmin),
                "min_pedestrian_distance_min": min(dmin) if dmin else None,
                "personal_space_time_mean": _mean(r["personal_space_time"] for r in ok),
                "danger_rate_mean": _mean(r["danger_rate"] for r in ok),
                "impact_speed_max": max(impact) if impact else None,
                "mean_abs_dw_dt_mean": _mean(r["mean_abs_dw_dt"] for r in ok),
                "path_efficiency_mean": _mean(r.get("path_efficiency") for r in rs),
                "personal_zone_time_mean": _mean(r.get("personal_zone_time") for r in ok),
                "min_time_to_collision_min": min(ttc) if ttc else None,
                "stalled_time_mean": _mean(r.get("stalled_time") for r in ok),
                "mean_abs_jerk_mean": _mean(r.get("mean_abs_jerk") for r in ok),
                "control_p99_ms_max": max(p99) if p99 else None,
                "planner_max_ms_max": max(pmax) if pmax else None,
            }
        )
    return out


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
