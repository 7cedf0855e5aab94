"""`drake-nav bench` and `drake-nav plot`: results, resume, corrupt rows, summary, figures."""

import csv
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from conftest import SMALL
from scipy.stats import chi2

from drake_nav.bench import run_bench
from drake_nav.cli import main
from drake_nav.plots import ELLIPSE_68_D2, _ellipse_axes
from drake_nav.results_file import RESULT_COLUMNS, read_results
from drake_nav.summary import SUMMARY_COLUMNS, summarize


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _keys(rows):
    return sorted((r["scenario"], r["method"], int(r["seed"])) for r in rows)


@pytest.mark.slow
def test_bench_writes_results_summary_and_figures(small, tmp_path):
    out = tmp_path / "bench"
    report = run_bench([str(small)], ["gvo", "dwa"], runs=2, jobs=2, out=out, progress=False)
    assert report["ran"] == 4
    with open(out / "results.csv") as f:
        assert f.readline().strip().split(",") == list(RESULT_COLUMNS)
    rows = _rows(out / "results.csv")
    assert _keys(rows) == [("small", m, s) for m in ("dwa", "gvo") for s in (0, 1)]
    for r in rows:
        result = json.loads(
            (out / "runs" / f"small_{r['method']}_{r['seed']}" / "result.json").read_text()
        )
        assert r["outcome"] == result["outcome"] in ("success", "collision", "timeout")
        assert float(r["sim_time_s"]) == pytest.approx(result["sim_time_s"], rel=1e-5)
        assert float(r["sim_time_s"]) <= 10.0 + 0.02
    # The summary, recomputed here from the rows.
    summary = _rows(out / "summary.csv")
    assert list(summary[0]) == list(SUMMARY_COLUMNS)
    for s in summary:
        mine = [r for r in rows if r["method"] == s["method"]]
        assert int(s["runs"]) == 2
        for outcome in ("success", "collision", "timeout"):
            rate = sum(r["outcome"] == outcome for r in mine) / 2
            assert float(s[f"{outcome}_rate"]) == pytest.approx(rate)
        times = [float(r["time_to_goal"]) for r in mine if r["outcome"] == "success"]
        if times:
            assert float(s["time_to_goal_mean"]) == pytest.approx(np.mean(times), rel=1e-5)
            assert float(s["time_to_goal_std"]) == pytest.approx(np.std(times), abs=1e-5)
    md = (out / "summary.md").read_text()
    assert "| small | gvo | 2 |" in md and "| small | dwa | 2 |" in md
    for name in ("fig8.png", "fig7a_small_gvo.png", "fig7b_small_dwa.png"):
        data = (out / "figures" / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000
    assert not list(out.rglob("*.tmp"))


@pytest.mark.slow
def test_bench_is_deterministic_across_workers(small, tmp_path):
    """The same seed gives the same episode in a worker process and in this one."""
    a = run_bench(
        [str(small)], ["gvo"], runs=2, jobs=2, out=tmp_path / "a", progress=False, figures=False
    )
    b = run_bench(
        [str(small)], ["gvo"], runs=2, jobs=1, out=tmp_path / "b", progress=False, figures=False
    )
    skip = {"wall_time_s", "control_p50_ms", "control_p99_ms", "planner_max_ms"}
    for ra, rb in zip(a["rows"], b["rows"], strict=True):
        assert {k: v for k, v in ra.items() if k not in skip} == {
            k: v for k, v in rb.items() if k not in skip
        }
    ta = (tmp_path / "a" / "runs" / "small_gvo_1" / "trajectory.csv").read_bytes()
    tb = (tmp_path / "b" / "runs" / "small_gvo_1" / "trajectory.csv").read_bytes()
    assert ta == tb


@pytest.mark.slow
def test_bench_resumes_and_reports_a_torn_line(small, tmp_path, capsys):
    out = tmp_path / "bench"
    assert run_bench([str(small)], ["gvo"], runs=1, jobs=1, out=out, figures=False)["ran"] == 1
    # More seeds later: only the missing ones run.
    assert run_bench([str(small)], ["gvo"], runs=3, jobs=1, out=out, figures=False)["ran"] == 2
    assert "resuming: 1 of 3" in capsys.readouterr().err
    # A write cut by a kill: the last row lacks its end; it is reported, set aside and rerun.
    text = (out / "results.csv").read_text()
    (out / "results.csv").write_text(text[: len(text) - 25])
    report = run_bench([str(small)], ["gvo"], runs=3, jobs=1, out=out, figures=False)
    err = capsys.readouterr().err
    assert report["ran"] == 1
    assert "results.csv:4: corrupt row (incomplete last line" in err
    assert "moved to" in err and (out / "results.rejected.csv").is_file()
    rows = _rows(out / "results.csv")
    assert _keys(rows) == [("small", "gvo", s) for s in range(3)]
    # Nothing left to do.
    assert run_bench([str(small)], ["gvo"], runs=3, jobs=1, out=out, figures=False)["ran"] == 0


def test_a_corrupt_middle_row_is_reported_not_dropped(small, tmp_path, capsys):
    out = tmp_path / "bench"
    run_bench([str(small)], ["gvo"], runs=2, jobs=1, out=out, figures=False, progress=False)
    lines = (out / "results.csv").read_text().splitlines(keepends=True)
    fields = lines[1].split(",")
    fields[RESULT_COLUMNS.index("outcome")] = "sucess"
    bad = ",".join(fields)
    (out / "results.csv").write_text(lines[0] + bad + lines[2])
    rows, corrupt = read_results(out / "results.csv")
    assert len(rows) == 1 and corrupt[0][0] == 2 and "outcome" in corrupt[0][2]
    assert main(["plot", str(out)]) == 0
    assert "results.csv:2: corrupt row (outcome = " in capsys.readouterr().err


def test_bench_refuses_a_changed_scenario_unless_forced(small, tmp_path):
    out = tmp_path / "bench"
    run_bench([str(small)], ["gvo"], runs=1, jobs=1, out=out, figures=False, progress=False)
    small.write_text(SMALL.format(limit=6.0))
    with pytest.raises(Exception, match="holds results of a different scenario 'small'"):
        run_bench([str(small)], ["gvo"], runs=1, jobs=1, out=out, progress=False)
    report = run_bench(
        [str(small)], ["gvo"], runs=1, jobs=1, out=out, force=True, figures=False, progress=False
    )
    assert report["ran"] == 1 and float(report["rows"][0]["sim_time_s"]) <= 6.02


@pytest.mark.slow
def test_bench_killed_and_restarted_completes_the_set(small, tmp_path):
    """SIGKILL the CLI bench once two rows are in, restart it: no duplicate, none missing."""
    out = tmp_path / "bench"
    cmd = [
        sys.executable,
        "-m",
        "drake_nav.cli",
        "bench",
        str(small),
        "--methods",
        "gvo",
        "--runs",
        "4",
        "--jobs",
        "1",
        "--out",
        str(out),
        "--no-figures",
        "--quiet",
    ]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if (out / "results.csv").exists() and len(_rows(out / "results.csv")) >= 2:
            break
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    done = len(_rows(out / "results.csv"))
    assert 2 <= done < 4
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert _keys(_rows(out / "results.csv")) == [("small", "gvo", s) for s in range(4)]
    assert f"ran {4 - done} episode(s)" in res.stdout


@pytest.mark.parametrize(
    "args,message",
    [
        (["nowhere"], "no built-in scenario of that name"),
        (["scene1", "--methods", "gvo,astar"], "--methods = 'astar': must be one of"),
        (["scene1", "--runs", "0"], "--runs = 0: must be an integer >= 1"),
        (["scene1", "--jobs", "0"], "--jobs = 0: must be an integer >= 1"),
        (["scene1", "--first-seed", "-1"], "--first-seed = -1: must be an integer >= 0"),
    ],
)
def test_bench_bad_input(args, message, capsys, tmp_path):
    assert main(["bench", *args, "--out", str(tmp_path / "b")]) == 2
    assert message in capsys.readouterr().err


@pytest.mark.slow
def test_plot_an_episode_dir_and_bad_dirs(tmp_path, capsys):
    run = tmp_path / "run"
    assert main(["run", "crossing", "--method", "gvo_rrt", "--out", str(run)]) == 0
    paths = _rows(run / "paths.csv")
    assert paths and int(paths[-1]["plan"]) >= 0  # gvo_rrt records its plans
    assert {row["source"] for row in paths} <= {"rrt_first", "rrt_informed"}  # the RRT*'s
    assert main(["plot", str(run)]) == 0
    for name in ("fig7a.png", "fig7b.png"):
        assert (run / name).read_bytes()[:4] == b"\x89PNG"
    assert main(["plot", str(tmp_path / "none")]) == 2
    assert "DIR = " in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    assert main(["plot", str(tmp_path / "empty")]) == 2
    assert "holds neither results.csv" in capsys.readouterr().err


def test_ellipse_of_a_covariance_is_the_68_percent_region():
    assert chi2.ppf(0.6827, 2) == pytest.approx(ELLIPSE_68_D2, abs=2e-3)
    a, b, ang = _ellipse_axes(np.diag([4.0, 1.0]))
    assert (a, b) == pytest.approx((2 * np.sqrt(ELLIPSE_68_D2), np.sqrt(ELLIPSE_68_D2)))
    assert np.cos(ang) ** 2 == pytest.approx(1.0)
    r = np.array([[np.cos(0.5), -np.sin(0.5)], [np.sin(0.5), np.cos(0.5)]])
    a, b, ang = _ellipse_axes(r @ np.diag([9.0, 0.25]) @ r.T)
    assert (a, b) == pytest.approx((3 * np.sqrt(ELLIPSE_68_D2), 0.5 * np.sqrt(ELLIPSE_68_D2)))
    assert np.tan(ang) == pytest.approx(np.tan(0.5))


def test_summary_rates_and_times():
    rows = [
        {
            "scenario": "s",
            "method": "m",
            "seed": i,
            "outcome": o,
            "time_to_goal": t,
            "path_length": 1.0,
            "min_pedestrian_distance": d,
            "min_static_clearance": 0.5,
            "personal_space_time": 0.0,
            "danger_rate": 0.0,
            "impact_speed": None,
            "mean_abs_dw_dt": 0.1,
            "control_p99_ms": 5.0,
            "planner_max_ms": None,
        }
        for i, (o, t, d) in enumerate(
            [
                ("success", 10.0, 0.5),
                ("success", 12.0, 0.3),
                ("timeout", None, 1.0),
                ("collision", None, 0.0),
            ]
        )
    ]
    (s,) = summarize(rows)
    assert (s["success_rate"], s["timeout_rate"], s["collision_rate"]) == (0.5, 0.25, 0.25)
    assert (s["time_to_goal_mean"], s["time_to_goal_std"]) == (11.0, 1.0)
    assert s["min_pedestrian_distance_min"] == 0.0
    assert s["min_pedestrian_distance_mean"] == pytest.approx(0.45)


@pytest.mark.slow
def test_bench_killed_at_random_points_several_times_completes_the_set(small, tmp_path):
    """SIGKILL the bench (process group: parent and workers) at seeded random moments, four
    times, restarting each time: in the end every episode is in results.csv exactly once and
    every row parses (a torn last line is reported and redone, never kept or lost).

    The moments are tied to the bench's progress, not the clock (a fast machine finishes a
    small bench before any fixed delay): each round waits for a random number of new rows
    (none: a kill during start-up or the first episodes), then a random fraction of a second.
    """
    out = tmp_path / "bench"
    total = 8
    cmd = [
        sys.executable,
        "-m",
        "drake_nav.cli",
        "bench",
        str(small),
        "--methods",
        "gvo,dwa",
        "--runs",
        str(total // 2),
        "--jobs",
        "2",
        "--out",
        str(out),
        "--no-figures",
        "--quiet",
    ]

    def rows_written() -> int:
        path = out / "results.csv"
        return max(len(path.read_bytes().splitlines()) - 1, 0) if path.exists() else 0

    rng = np.random.default_rng(11)
    kills = 0
    for _ in range(4):
        have = min(rows_written(), total - 1)
        target = int(rng.integers(have, total))  # < total: at least one episode left to cut
        proc = subprocess.Popen(
            cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
        )
        deadline = time.monotonic() + 120.0
        if target == have:
            time.sleep(rng.uniform(0.5, 3.0))
        else:
            while rows_written() < target and proc.poll() is None:
                assert time.monotonic() < deadline, "the bench made no progress"
                time.sleep(0.02)
            time.sleep(rng.uniform(0.0, 0.5))
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            kills += 1
        proc.wait()
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert kills >= 2
    rows, bad = read_results(out / "results.csv")
    assert not bad
    expected = [("small", m, s, ()) for m in ("gvo", "dwa") for s in range(total // 2)]
    assert sorted(rows) == sorted(expected)
    assert len(_rows(out / "results.csv")) == total  # no duplicates


def test_bench_records_its_profile_and_refuses_to_mix_profiles(small, tmp_path):
    """Rows carry the profile, bench.json the profile and overrides, summary.md says both;
    a resume under another profile or other overrides is refused, --force starts over."""
    out = tmp_path / "bench"
    args = dict(runs=1, jobs=1, out=out, figures=False, progress=False)
    sets = ["gvo.n_actions=100"]
    run_bench([str(small)], ["gvo"], profile="paper", overrides=sets, **args)
    rows = _rows(out / "results.csv")
    assert [r["profile"] for r in rows] == ["paper"]
    manifest = json.loads((out / "bench.json").read_text())
    assert manifest["profile"] == "paper" and manifest["overrides"] == sets
    assert "Profile paper --set gvo.n_actions=100." in (out / "summary.md").read_text()
    with pytest.raises(Exception, match=r"holds results of --profile paper --set gvo\.n_actions"):
        run_bench([str(small)], ["gvo"], profile="default", **args)
    with pytest.raises(Exception, match="not of --profile paper;"):
        run_bench([str(small)], ["gvo"], profile="paper", **args)
    again = run_bench([str(small)], ["gvo"], profile="paper", overrides=sets, **args)
    assert again["ran"] == 0  # same profile and overrides: resumed, nothing to run
    report = run_bench([str(small)], ["gvo"], force=True, **args)
    assert report["ran"] == 1 and report["rows"][0]["profile"] == "default"


def _row_without_an_episode(job, runs_dir):
    """The bench's own row for the job, a success, without simulating anything."""
    from drake_nav.bench import _error_row

    row = _error_row(job, "", 0.0)
    row.update(outcome="success", sim_time_s=1.0)
    return row


def test_bench_refuses_to_resume_rows_run_with_other_defaults(small, tmp_path, monkeypatch):
    """bench.json records the digest of the parameters each scenario ran with; where a default
    changed since (the default profile made to flip the turn away, as a changed default
    in params.py would), a resume under the same profile and overrides is refused, naming
    the scenario; the old default restored, it resumes with nothing to run."""
    import drake_nav.profiles as profiles
    from drake_nav.params import GVOParams

    out = tmp_path / "bench"
    args = dict(runs=2, jobs=1, out=out, figures=False, progress=False)
    run_bench([str(small)], ["gvo"], runner=_row_without_an_episode, **args)
    recorded = json.loads((out / "bench.json").read_text())["scenarios"]["small"]
    assert len(recorded["params_sha256"]) == 64
    flipped = not GVOParams().turn_away
    monkeypatch.setitem(profiles.PROFILES, "default", {"gvo": {"turn_away": flipped}})
    with pytest.raises(Exception, match="holds results of 'small' run with other parameter"):
        run_bench([str(small)], ["gvo"], runner=_row_without_an_episode, **args)
    monkeypatch.setitem(profiles.PROFILES, "default", {})
    again = run_bench([str(small)], ["gvo"], runner=_row_without_an_episode, **args)
    assert again["ran"] == 0


def test_bench_with_a_bad_override_exits_2_before_running(tmp_path, capsys):
    out = tmp_path / "b"
    before = signal.getsignal(signal.SIGTERM)
    assert main(["bench", "scene1", "--set", "gvo.p_th=abc", "--out", str(out)]) == 2
    assert "--set gvo.p_th=abc: must be a number" in capsys.readouterr().err
    assert not (out / "results.csv").exists()
    assert signal.getsignal(signal.SIGTERM) == before  # the bench's SIGTERM handler is undone


def test_results_of_an_earlier_version_are_named_as_such(tmp_path):
    path = tmp_path / "results.csv"
    path.write_text(",".join(c for c in RESULT_COLUMNS if c != "profile") + "\n")
    with pytest.raises(Exception, match="written by an earlier drake-nav"):
        read_results(path)


def test_the_code_digest_covers_every_file_name_and_byte_in_either_layout(tmp_path):
    """code_digest changes with a byte or a name, not with compiled files; the package's
    digest is the same where the models sit inside it (an installed wheel) as beside it (the
    source tree), by a copy made here in the installed layout."""
    import shutil

    from drake_nav.provenance import PACKAGE, _files, code_digest, package_code
    from drake_nav.resources import models_dir

    tree = tmp_path / "tree"
    (tree / "sub" / "__pycache__").mkdir(parents=True)
    (tree / "a.py").write_text("x = 1\n")
    (tree / "sub" / "b.yaml").write_text("k: v\n")
    base = code_digest(_files(tree))
    (tree / "sub" / "__pycache__" / "b.cpython-311.pyc").write_bytes(b"\0")
    assert code_digest(_files(tree)) == base
    (tree / "a.py").write_text("x = 2\n")
    assert code_digest(_files(tree)) != base
    (tree / "a.py").write_text("x = 1\n")
    assert code_digest(_files(tree)) == base
    (tree / "a.py").rename(tree / "c.py")
    assert code_digest(_files(tree)) != base

    installed = tmp_path / "site" / "drake_nav"
    shutil.copytree(PACKAGE, installed, ignore=shutil.ignore_patterns("__pycache__"))
    if not (installed / "models").exists():
        shutil.copytree(models_dir(), installed / "models")
    assert code_digest(_files(installed)) == package_code()["sha256"]


def test_bench_records_its_code_and_refuses_to_resume_with_other_code(
    small, tmp_path, monkeypatch
):
    """bench.json records the digest and path of the drake_nav code the bench ran; a resume
    with other code (the digest made to differ, as an edited file would) is refused, naming
    both; --force starts over with the new code."""
    import drake_nav.bench as bench
    from drake_nav.provenance import package_code

    out = tmp_path / "bench"
    args = dict(runs=1, jobs=1, out=out, figures=False, progress=False)
    run_bench([str(small)], ["gvo"], runner=_row_without_an_episode, **args)
    assert json.loads((out / "bench.json").read_text())["code"] == package_code()
    other = {"path": "/elsewhere/drake_nav", "sha256": "f" * 64}
    monkeypatch.setattr(bench, "package_code", lambda: other)
    with pytest.raises(Exception, match=r"holds results of other drake_nav code .*ffffffffffff"):
        run_bench([str(small)], ["gvo"], runner=_row_without_an_episode, **args)
    again = run_bench([str(small)], ["gvo"], runner=_row_without_an_episode, force=True, **args)
    assert again["ran"] == 1
    assert json.loads((out / "bench.json").read_text())["code"] == other


def test_bench_records_its_platform_and_warns_on_a_resume_on_another(small, tmp_path, monkeypatch):
    """bench.json lists the versions and CPU features the bench ran with; a resume where they
    differ (numpy's kernels, and so the last bits, depend on them) still runs, says so, and
    adds the new one to the list; a resume on the same one says nothing."""
    import io

    import numpy as np

    import drake_nav.bench as bench
    from drake_nav.provenance import platform_info

    out = tmp_path / "bench"
    args = dict(jobs=1, out=out, figures=False, progress=False)
    run_bench([str(small)], ["gvo"], runs=1, runner=_row_without_an_episode, **args)
    here = platform_info()
    assert here["numpy"] == np.__version__
    assert json.loads((out / "bench.json").read_text())["platforms"] == [here]
    quiet = io.StringIO()
    run_bench([str(small)], ["gvo"], runs=1, runner=_row_without_an_episode, stream=quiet, **args)
    assert "warning" not in quiet.getvalue()
    other = {**here, "cpu_features": ["NOT_A_CPU"]}
    monkeypatch.setattr(bench, "platform_info", lambda: other)
    said = io.StringIO()
    again = run_bench(
        [str(small)], ["gvo"], runs=2, runner=_row_without_an_episode, stream=said, **args
    )
    assert again["ran"] == 1
    assert "holds episodes run with other versions or CPU features" in said.getvalue()
    assert "this is numpy" in said.getvalue() and "CPU features NOT_A_CPU)" in said.getvalue()
    assert json.loads((out / "bench.json").read_text())["platforms"] == [here, other]


def test_a_worker_whose_code_is_not_the_benchs_runs_no_episode(small):
    """The episode runner compares the worker's code with the bench's first: a worker that
    imported another copy (or files that changed since the bench started) gives an error
    row saying so, and simulates nothing."""
    from drake_nav.bench import BenchJob, _run_job
    from drake_nav.provenance import package_code

    job = BenchJob("small", str(small), "gvo", 0, code="0" * 64)
    row = _run_job(job, None)
    assert row["outcome"] == "error" and row["sim_time_s"] is None
    assert "is not the code the bench started with" in row["error"]
    assert package_code()["path"] in row["error"]
