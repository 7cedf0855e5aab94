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

import dataclasses as dc
import hashlib
import json
import os
import shutil
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

from drake_nav.backends import BACKENDS, run_jobs
from drake_nav.provenance import package_code, platform_info
from drake_nav.resources import builtin_scenario_names
from drake_nav.results_file import (
    _METRICS,
    FAULTS,
    OUTCOMES,
    RESULT_COLUMNS,
    _Appender,
    _rewrite_results,
    _write_atomic,
    read_results,
    results_header,
)
from drake_nav.scenario import load_scenario
from drake_nav.summary import summarize, wilson, write_summary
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
    # A walker who stands on or by the goal (for a while, or for good).
    "goal": tuple(n for n in builtin_scenario_names() if n.startswith("goal_")),
    # A slower walker ahead, in corridors wide enough to pass them, and one too narrow.
    "overtake": tuple(n for n in builtin_scenario_names() if n.startswith("overtake_")),
}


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
    code: str = ""  # the sha256 of the code the bench started with (provenance.package_code)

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


def _params_digest(scenario) -> str:
    """The sha256 of a configured scenario's parameters and crowd model (every field, by its
    repr): what an episode runs with beyond the scenario file, the defaults included."""
    text = repr((scenario.params, scenario.crowd_model))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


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
    if job.code:
        mine = package_code()
        if mine["sha256"] != job.code:
            return _error_row(
                job,
                f"this worker's drake_nav ({mine['path']}, code sha256 {mine['sha256'][:12]}) "
                f"is not the code the bench started with (sha256 {job.code[:12]}): another "
                "copy comes first on sys.path, or the files changed while the bench ran",
                0.0,
            )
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


def _platform_text(p: dict) -> str:
    features = " ".join(p.get("cpu_features", [])) or "unknown"
    return f"numpy {p.get('numpy')}, drake {p.get('drake')}, CPU features {features}"


def _check_manifest(
    out: Path,
    scenarios,
    methods,
    force: bool,
    profile: str = "default",
    overrides=(),
    sweep=(),
    params: dict | None = None,
    code: dict | None = None,
    platform: dict | None = None,
    stream=None,
) -> dict:
    """Check DIR/bench.json against this bench (scenario digests, profile, fixed overrides,
    the swept fields, where recorded the parameters each scenario ran with and the code; a
    sweep may gain values, not fields) and rewrite it. params: {scenario name:
    _params_digest}; code: :func:`~drake_nav.provenance.package_code`; platform:
    :func:`~drake_nav.provenance.platform_info`, added to the manifest's ``platforms``, with a
    warning on ``stream`` where DIR holds episodes run on another (the same seed may give
    another episode there)."""
    manifest_path = out / "bench.json"
    digests = {s.name: {"source": s.source, "sha256": _digest(s.source)} for s in scenarios}
    for name, digest in (params or {}).items():
        digests[name]["params_sha256"] = digest
    config = {"profile": profile, "overrides": list(overrides)}
    swept = {name: list(values) for name, values in sweep}
    old, old_config, old_sweep, old_code, old_platforms = {}, None, {}, None, []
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
            old_code = manifest.get("code")
            if old_code is not None and not isinstance(old_code, dict):
                raise TypeError("code is not a mapping")
            old_platforms = manifest.get("platforms", [])
            if not isinstance(old_platforms, list):
                raise TypeError("platforms is not a list")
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
    if not force and old and old_code and code and old_code.get("sha256") != code["sha256"]:
        raise ConfigError(
            None,
            "--out",
            str(out),
            f"holds results of other drake_nav code (sha256 {str(old_code.get('sha256'))[:12]}"
            f" from {old_code.get('path')}; this is {code['sha256'][:12]} from "
            f"{code['path']}); use --force to discard them or another --out",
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
            was = old.get(name, {}).get("params_sha256")
            if was is not None and "params_sha256" in info and was != info["params_sha256"]:
                raise ConfigError(
                    None,
                    "--out",
                    str(out),
                    f"holds results of {name!r} run with other parameter values (a default "
                    "changed since they ran); use --force to discard them or another --out",
                )
    merged = {**old, **digests}
    for name, values in old_sweep.items():  # the values ever run stay listed
        swept[name] = list(dict.fromkeys([*values, *swept.get(name, [])]))
    manifest = {"version": 3, **config, "sweep": swept, "scenarios": merged}
    if code is not None:
        manifest["code"] = code
    platforms = list(old_platforms) if old else []
    if platform is not None and platform not in platforms:
        if platforms and stream is not None:
            print(
                f"warning: {out} holds episodes run with other versions or CPU features"
                f" ({_platform_text(platforms[-1])}; this is {_platform_text(platform)}): the"
                " same seed may give another episode here, so a comparison within it pairs"
                " episodes of two machines",
                file=stream,
            )
        platforms.append(platform)
    if platforms:
        manifest["platforms"] = platforms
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
        profile: ``default``, ``paper`` or ``before_elimination`` (:mod:`drake_nav.profiles`),
            for every episode.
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
    stream = stream or sys.stderr
    methods = list(dict.fromkeys(methods))
    jobs = _check_arguments(methods, runs, first_seed, backend, address, jobs)
    loaded = expand_scenarios(scenarios)
    if not loaded:
        raise ConfigError(None, "SCENARIO", "", "name at least one scenario")
    from drake_nav.profiles import configure_scenario

    sweep = parse_sets(tuple(overrides))
    combinations = sweep.combinations()
    for s in loaded:  # a bad profile or override is an error now, not in every episode
        for combination in combinations:
            configure_scenario(s, profile, sweep.overrides(combination))
    params = {s.name: _params_digest(configure_scenario(s, profile, sweep.fixed)) for s in loaded}
    out = _prepare_out(Path(out), force)
    swept_values = tuple(zip(sweep.fields, sweep.values, strict=True))
    code = package_code()
    _check_manifest(
        out,
        loaded,
        methods,
        force,
        profile,
        sweep.fixed,
        swept_values,
        params,
        code,
        platform_info(),
        stream,
    )
    results_path = out / "results.csv"
    rows = _read_resumed(results_path, sweep.fields, stream)
    wanted = [
        BenchJob(s.name, s.source, m, seed, profile, sweep.overrides(c), c, scans, code["sha256"])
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


def _check_arguments(methods, runs, first_seed, backend, address, jobs) -> int | None:
    """Every argument of :func:`run_bench` that needs no file, checked before anything runs;
    returns the number of workers."""
    from drake_nav.navigation import METHODS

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
    return jobs


def _prepare_out(out: Path, force: bool) -> Path:
    """The bench directory, created; with ``force``, emptied of an earlier bench's files."""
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
    return out


def _read_resumed(results_path: Path, fields, stream) -> dict:
    """The rows an earlier run of this bench left in results.csv (corrupt lines set aside to
    results.rejected.csv, their episodes to run again)."""
    on_file = results_header(results_path)
    if on_file is not None and on_file != fields:
        raise ConfigError(
            str(results_path),
            "(header)",
            ",".join(on_file) or "(no swept columns)",
            f"its swept columns are not this bench's ({', '.join(fields) or 'none'}); "
            "use --force to start over or another --out",
        )
    rows, bad = read_results(results_path, warn=lambda m: stream.write(f"warning: {m}\n"))
    if bad:
        _rewrite_results(results_path, rows, bad, fields)
        stream.write(
            f"warning: {len(bad)} corrupt row(s) of {results_path} moved to "
            f"{results_path.with_name('results.rejected.csv')}; their episodes run again\n"
        )
    return rows
