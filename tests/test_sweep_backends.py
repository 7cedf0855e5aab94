"""`drake-nav bench` sweeps (`--set F=V1,V2`) and backends (`process`, `ray`): the grid, its
columns and resume rules; a worker lost mid-episode; Ctrl-C; the same rows on both backends."""

import csv
import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from drake_nav.bench import _error_row, run_bench
from drake_nav.cli import main
from drake_nav.profiles import OverrideError
from drake_nav.results_file import read_results
from drake_nav.sweep import combination_slug, parse_sets

#: Columns that depend on the machine's load, not on the episode.
WALL_CLOCK = ("wall_time_s", "control_p50_ms", "control_p99_ms", "planner_max_ms")


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


# --- runners for the backend tests (module level: the workers import them by name) ----------


def _fake_row(job) -> dict:
    """A finished episode's row without the episode: the bench's own row for the job."""
    row = _error_row(job, "", 0.0)
    row.update(outcome="success", sim_time_s=float(job.seed))
    return row


def dies_once(job, runs_dir):
    """Kills its worker the first time each odd seed runs (a marker file beside the scenario
    remembers), then returns a row."""
    marker = Path(job.source).parent / f"died_{job.method}_{job.seed}"
    if job.seed % 2 and not marker.exists():
        marker.write_text(str(os.getpid()))
        os._exit(9)
    time.sleep(0.05)
    return _fake_row(job)


def seed_3_always_dies(job, runs_dir):
    if job.seed == 3:
        (Path(job.source).parent / f"death_{time.monotonic_ns()}").write_text("")
        os._exit(9)
    time.sleep(0.05)
    return _fake_row(job)


@dataclasses.dataclass(frozen=True)
class _KeyJob:
    """A job of run_jobs with nothing but its key."""

    key: str


def echo_key(job, runs_dir):
    return {"key": job.key}


#: Runs 40 jobs of 8 kB keys on two workers: 320 kB of start announcements, five times what a
#: pipe holds, and prints how many rows came back.
_MANY_STARTS = """
import test_sweep_backends as t
from drake_nav.backends import run_jobs
rows = []
jobs = [t._KeyJob(f"{i:04d}" + "k" * 8000) for i in range(40)]
run_jobs(jobs, t.echo_key, lambda job, row: rows.append(row["key"]), None, jobs=2)
print(len(rows), len(set(rows)))
"""


# --- sweeps ---------------------------------------------------------------------------------


def test_parse_sets_splits_fixed_from_swept_and_writes_values_one_way():
    sweep = parse_sets(["gvo.n_actions=100", "gvo.p_th=0.10,.1,0.2", "gvo.escape_speed=null,~"])
    assert sweep.fixed == ("gvo.n_actions=100",)
    assert sweep.fields == ("gvo.p_th", "gvo.escape_speed")
    assert sweep.values == (("0.1", "0.2"), ("null",))  # 0.10 and .1 are one value
    combos = sweep.combinations()
    assert combos == [
        (("gvo.p_th", "0.1"), ("gvo.escape_speed", "null")),
        (("gvo.p_th", "0.2"), ("gvo.escape_speed", "null")),
    ]
    assert sweep.overrides(combos[1]) == (
        "gvo.n_actions=100",
        "gvo.p_th=0.2",
        "gvo.escape_speed=null",
    )
    assert combination_slug(combos[0]) == "gvo.p_th=0.1_gvo.escape_speed=null"
    assert parse_sets([]).combinations() == [()]


@pytest.mark.parametrize(
    "sets, message",
    [
        (["gvo.p_th=0.1,"], r"--set gvo.p_th=0.1,: value 2 of the list is empty"),
        (["gvo.p_th=0.1,abc"], r"--set gvo.p_th=abc: must be a number"),
        (["gvo.p_th=0.1", "gvo.p_th=0.2,0.3"], r"gvo.p_th is set twice"),
        (["gvo.nope=1,2"], r"unknown field 'nope' of gvo"),
        (["p_th=1,2"], r"expected SECTION.FIELD"),
    ],
)
def test_parse_sets_names_the_bad_value(sets, message):
    with pytest.raises(OverrideError, match=message):
        parse_sets(sets)


def test_a_sweep_is_for_bench_only(capsys):
    assert main(["run", "scene1", "--set", "gvo.p_th=0.1,0.2"]) == 2
    assert "a list of values is a sweep: only drake-nav bench runs one" in capsys.readouterr().err


@pytest.mark.slow
def test_a_sweep_runs_the_grid_with_a_column_per_swept_field(small, tmp_path):
    """2 seeds x 2 values: 4 rows per method, each carrying its value; the summary and figures
    per combination; resumed, nothing runs; a new value runs only its episodes; a sweep over
    other fields is refused."""
    out = tmp_path / "bench"
    sets = ["gvo.n_actions=100", "gvo.p_th=0.1,0.3"]
    args = dict(runs=2, jobs=2, out=out, progress=False)
    report = run_bench([str(small)], ["gvo", "dwa"], overrides=sets, **args)
    assert report["ran"] == 8
    rows = _rows(out / "results.csv")
    assert list(rows[0])[-1] == "gvo.p_th"
    got = sorted((r["method"], r["seed"], r["gvo.p_th"]) for r in rows)
    assert got == sorted(
        (m, str(s), v) for m in ("gvo", "dwa") for s in (0, 1) for v in ("0.1", "0.3")
    )
    for r in rows:  # the value reached the episode: result.json records the overrides
        run = out / "runs" / f"small_{r['method']}_{r['seed']}_gvo.p_th={r['gvo.p_th']}"
        result = json.loads((run / "result.json").read_text())
        assert result["overrides"] == ["gvo.n_actions=100", f"gvo.p_th={r['gvo.p_th']}"]
    summary = _rows(out / "summary.csv")
    assert sorted((s["method"], s["gvo.p_th"], s["runs"]) for s in summary) == sorted(
        (m, v, "2") for m in ("gvo", "dwa") for v in ("0.1", "0.3")
    )
    text = (out / "summary.md").read_text()
    assert "Swept: gvo.p_th over 0.1, 0.3" in text and "| gvo.p_th=0.3 |" in text
    for v in ("0.1", "0.3"):
        assert (out / "figures" / f"gvo.p_th={v}" / "fig8.png").is_file()
        assert (out / "figures" / f"gvo.p_th={v}" / "fig7a_small_gvo.png").is_file()
    manifest = json.loads((out / "bench.json").read_text())
    assert manifest["sweep"] == {"gvo.p_th": ["0.1", "0.3"]}
    assert manifest["overrides"] == ["gvo.n_actions=100"]
    # Resumed: nothing to do. A third value: only its 4 episodes.
    args["figures"] = False
    assert run_bench([str(small)], ["gvo", "dwa"], overrides=sets, **args)["ran"] == 0
    more = ["gvo.n_actions=100", "gvo.p_th=0.1,0.3,0.5"]
    again = run_bench([str(small)], ["gvo", "dwa"], overrides=more, **args)
    assert again["ran"] == 4 and len(again["rows"]) == 12
    rows, bad = read_results(out / "results.csv")
    assert not bad and len(rows) == 12
    assert json.loads((out / "bench.json").read_text())["sweep"]["gvo.p_th"] == [
        "0.1",
        "0.3",
        "0.5",
    ]
    # Other swept fields, or none: refused (the columns would differ).
    with pytest.raises(Exception, match=r"holds a sweep over gvo.p_th, not over gvo.t_c_th"):
        run_bench([str(small)], ["gvo"], overrides=["gvo.n_actions=100", "gvo.t_c_th=1,2"], **args)
    with pytest.raises(Exception, match=r"holds a sweep over gvo.p_th, not over nothing"):
        run_bench([str(small)], ["gvo"], overrides=["gvo.n_actions=100"], **args)


@pytest.mark.slow
def test_plot_redraws_a_sweeps_figures(small, tmp_path):
    out = tmp_path / "bench"
    run_bench(
        [str(small)], ["gvo"], runs=1, jobs=1, out=out, figures=False, progress=False,
        overrides=["gvo.p_th=0.1,0.3"],
    )  # fmt: skip
    assert main(["plot", str(out)]) == 0
    assert (out / "figures" / "gvo.p_th=0.3" / "fig8.png").is_file()


# --- backends -------------------------------------------------------------------------------


@pytest.mark.slow
def test_a_worker_lost_mid_episode_runs_it_again(small, tmp_path):
    """Every odd seed kills its worker once: each episode still has exactly one row, none an
    error (the ones that died ran again, and so did those their death took down)."""
    out = tmp_path / "bench"
    report = run_bench(
        [str(small)], ["gvo"], runs=6, jobs=2, out=out, figures=False, progress=False,
        runner=dies_once,
    )  # fmt: skip
    rows, bad = read_results(out / "results.csv")
    assert not bad
    assert sorted(k[2] for k in rows) == list(range(6))
    assert len(_rows(out / "results.csv")) == 6  # none written twice
    assert {r["outcome"] for r in rows.values()} == {"success"}
    assert sorted(p.name for p in small.parent.glob("died_*")) == [
        f"died_gvo_{s}" for s in (1, 3, 5)
    ]
    assert report["ran"] == 6


@pytest.mark.slow
def test_an_episode_that_always_kills_its_worker_becomes_an_error_row(small, tmp_path):
    out = tmp_path / "bench"
    run_bench(
        [str(small)], ["gvo"], runs=5, jobs=2, out=out, figures=False, progress=False,
        runner=seed_3_always_dies,
    )  # fmt: skip
    rows, _ = read_results(out / "results.csv")
    outcomes = {k[2]: r["outcome"] for k, r in rows.items()}
    assert outcomes == {0: "success", 1: "success", 2: "success", 3: "error", 4: "success"}
    assert "its worker process died 3 times" in rows[("small", "gvo", 3, ())]["error"]
    # At least the 3 deaths alone; at most one more from the first, shared, pool.
    assert 3 <= len(list(small.parent.glob("death_*"))) <= 4


@pytest.mark.slow
@pytest.mark.parametrize(
    "sig, status, word", [(signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "terminated")]
)
def test_ctrl_c_or_kill_stops_the_bench_and_its_workers(small, tmp_path, sig, status, word):
    """Ctrl-C (SIGINT) or ``kill`` (SIGTERM) of the bench's process stops its workers too."""
    out = tmp_path / "bench"
    cmd = [sys.executable, "-m", "drake_nav.cli", "bench", str(small), "--methods", "gvo,dwa"]
    cmd += ["--runs", "20", "--jobs", "2", "--out", str(out), "--no-figures", "--quiet"]
    proc = subprocess.Popen(cmd, start_new_session=True, stderr=subprocess.PIPE, text=True)
    results = out / "results.csv"
    deadline = time.monotonic() + 240
    while not (results.exists() and len(results.read_text().splitlines()) >= 2):
        assert proc.poll() is None and time.monotonic() < deadline, "no row was written"
        time.sleep(0.05)
    os.kill(proc.pid, sig)
    _out, err = proc.communicate(timeout=60)
    assert proc.returncode == status, err
    assert word in err

    def running():  # the session's processes that are not zombies (exited, not yet reaped)
        ps = subprocess.run(
            ["ps", "-o", "pid=,stat=,args=", "-s", str(proc.pid)], capture_output=True, text=True
        )
        return [line for line in ps.stdout.splitlines() if line.split()[1][0] != "Z"]

    deadline = time.monotonic() + 10  # the resource tracker exits once it sees its parent gone
    while running() and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not running(), f"workers left running: {running()}"
    rows, bad = read_results(results)
    assert not bad and 1 <= len(rows) < 40


@pytest.mark.slow
def test_many_episodes_never_fill_the_workers_announcement_pipe():
    """The workers announce each start to the parent on a pipe (about 64 kB): read only at the
    end, a bench of some 700 episodes stopped for good, every worker blocked writing to it."""
    proc = subprocess.Popen(
        [sys.executable, "-c", _MANY_STARTS],
        cwd=Path(__file__).parent,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        out, err = proc.communicate(timeout=600)  # a hang, not a time: it runs in seconds
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        pytest.fail("run_jobs hung with 320 kB of start announcements")
    assert proc.returncode == 0, err
    assert out.split() == ["40", "40"]


def test_the_ray_backend_needs_ray_and_says_how_to_install_it(monkeypatch, capsys, tmp_path):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray -> ImportError
    assert main(["bench", "scene1", "--backend", "ray", "--out", str(tmp_path / "b")]) == 2
    assert "pip install 'drake-nav[distributed]'" in capsys.readouterr().err
    assert not (tmp_path / "b").exists()
    assert main(["bench", "scene1", "--address", "auto", "--out", str(tmp_path / "b")]) == 2
    assert "--address = 'auto': is for --backend ray" in capsys.readouterr().err


@pytest.mark.slow
def test_ray_gives_the_rows_of_the_process_backend(small, tmp_path):
    """A 2-seed x 2-value sweep on one scene: the same 4 rows per method on both backends
    (every column but the wall-clock ones), the run files back in the parent's DIR/runs/."""
    pytest.importorskip("ray")
    sets = ["gvo.n_actions=100", "gvo.p_th=0.1,0.3"]
    args = dict(runs=2, jobs=2, figures=False, progress=False, overrides=sets)
    run_bench([str(small)], ["gvo_rrt", "gvo"], out=tmp_path / "p", backend="process", **args)
    run_bench([str(small)], ["gvo_rrt", "gvo"], out=tmp_path / "r", backend="ray", **args)

    def table(d):
        rows = _rows(d / "results.csv")
        return {
            (r["method"], r["seed"], r["gvo.p_th"]): {
                c: v for c, v in r.items() if c not in WALL_CLOCK
            }
            for r in rows
        }

    p, r = table(tmp_path / "p"), table(tmp_path / "r")
    assert len(p) == 8 and p == r
    names = sorted(d.name for d in (tmp_path / "r" / "runs").iterdir())
    assert names == sorted(d.name for d in (tmp_path / "p" / "runs").iterdir())
    for name in names:
        a = tmp_path / "p" / "runs" / name / "trajectory.csv"
        b = tmp_path / "r" / "runs" / name / "trajectory.csv"
        assert a.read_bytes() == b.read_bytes()


@pytest.mark.slow
def test_ray_runs_a_lost_episode_again(small, tmp_path):
    ray = pytest.importorskip("ray")
    # Ray's workers do not have tests/ on their path: send this module's runner by value.
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    out = tmp_path / "bench"
    run_bench(
        [str(small)], ["gvo"], runs=4, jobs=2, out=out, figures=False, progress=False,
        backend="ray", runner=dies_once,
    )  # fmt: skip
    rows, bad = read_results(out / "results.csv")
    assert not bad and len(_rows(out / "results.csv")) == 4
    assert {r["outcome"] for r in rows.values()} == {"success"}
    assert len(list(small.parent.glob("died_*"))) == 2  # seeds 1 and 3 died once each
