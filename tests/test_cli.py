"""The drake-nav command line: exit codes and messages, no tracebacks."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from drake_nav.cli import main


def run_cli(*args):
    """Run the console script installed beside this interpreter, in a subprocess."""
    exe = Path(sys.executable).parent / "drake-nav"
    assert exe.exists(), f"the drake-nav console script is not installed beside {sys.executable}"
    cmd = [str(exe), *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


def test_check_builtin_prints_summary():
    out = run_cli("check", "head_on")
    assert out.returncode == 0, out.stderr
    assert "head_on" in out.stdout
    assert "10.00 x 8.00 m" in out.stdout
    assert "1 boxes, 1 cylinders" in out.stdout
    assert "7.50 m straight line" in out.stdout  # |(8.5, 4) - (1, 4)|


def test_check_json(capsys):
    assert main(["check", "crossing", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["name"] == "crossing"
    assert info["size"] == [10.0, 8.0]
    assert info["boxes"] == 2 and info["pedestrians"] == 1
    assert info["start_goal_distance"] == pytest.approx(8.0)


def test_check_bad_file_exits_2_with_message_and_no_traceback(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("world: {bounds: [0, 0, 5, 5]}\nrobot: {start: [1, 1, 0], goal: [9, 9]}\n")
    out = run_cli("check", str(bad))
    assert out.returncode == 2
    assert out.stderr.strip() == (
        f"drake-nav: error: {bad}: robot.goal = [9.0, 9.0]: outside world.bounds "
        "[0.0, 0.0, 5.0, 5.0]"
    )
    assert "Traceback" not in out.stderr and out.stdout == ""


def test_unknown_scenario_and_bad_usage(capsys):
    assert main(["check", "no_such_scenario"]) == 2
    assert "no built-in scenario of that name" in capsys.readouterr().err
    assert main(["frobnicate"]) == 2  # usage errors are a status, not an exception
    assert main(["check"]) == 2


@pytest.mark.parametrize(
    "command", [[], ["check"], ["list"], ["world"], ["plan"], ["run"], ["bench"], ["plot"]]
)
def test_help_for_every_command(command, capsys):
    assert main([*command, "--help"]) == 0
    assert "usage: drake-nav" in capsys.readouterr().out


def test_list_names_builtins(capsys):
    assert main(["list"]) == 0
    names = capsys.readouterr().out.split()
    assert {"empty_room", "head_on", "crossing"} <= set(names)


def test_world_json_keys_and_values(capsys):
    assert (
        main(["world", "empty_room", "--v", "0.5", "--w", "0", "--duration", "2", "--json"]) == 0
    )
    info = json.loads(capsys.readouterr().out)
    assert set(info) == {"final_pose", "sim_time_s", "wall_time_s", "real_time_factor"}
    assert info["sim_time_s"] == pytest.approx(2.0)
    x, y, yaw = info["final_pose"]
    # From (1, 4) heading +x: 2 s at 0.5 m/s less half the 0.25 s ramp at a_max = 2 m/s^2.
    assert x == pytest.approx(1.0 + 0.5 * 2.0 - 0.5 * 0.25 / 2, abs=0.01)
    assert y == pytest.approx(4.0, abs=1e-3) and yaw == pytest.approx(0.0, abs=1e-3)
    assert info["real_time_factor"] > 0


@pytest.mark.parametrize(
    "args,message",
    [
        (["--v", "nan"], "--v = nan: must be a finite number"),
        (["--w", "inf"], "--w = inf: must be a finite number"),
        (["--duration", "0"], "--duration = 0.0: must be > 0"),
        (["--seed", "-1"], "--seed = -1: must be >= 0"),
    ],
)
def test_world_bad_arguments(args, message, capsys):
    assert main(["world", "empty_room", *args]) == 2
    assert capsys.readouterr().err.strip() == f"drake-nav: error: {message}"


def test_world_bad_argument_type_is_a_usage_error(capsys):
    assert main(["world", "empty_room", "--v", "fast"]) == 2
    assert "invalid float value: 'fast'" in capsys.readouterr().err


def test_outputs_are_never_silently_overwritten(tmp_path, capsys):
    out = tmp_path / "run"
    out.mkdir()
    (out / "result.json").write_text("{}")
    assert main(["run", "empty_room", "--out", str(out)]) == 2
    assert "exists and is not empty: use --force" in capsys.readouterr().err
    assert (out / "result.json").read_text() == "{}"
    plot = tmp_path / "plan.png"
    plot.write_bytes(b"mine")
    assert main(["plan", "empty_room", "--plot", str(plot)]) == 2
    assert "--plot = " in capsys.readouterr().err and plot.read_bytes() == b"mine"
    assert main(["plan", "empty_room", "--plot", str(plot), "--force"]) == 0
    assert plot.read_bytes()[:4] == b"\x89PNG"
    record = tmp_path / "w.html"
    record.write_text("mine")
    assert main(["world", "empty_room", "--duration", "0.1", "--record", str(record)]) == 2
    assert record.read_text() == "mine"


@pytest.mark.parametrize("command", ["run", "plan", "bench"])
@pytest.mark.parametrize(
    "override,message",
    [
        ("gvo.p_th=abc", "must be a number"),
        ("crowd_model.kind=orka", "crowd_model.kind = 'orka': unknown crowd model"),
    ],
)
def test_a_bad_override_exits_2_naming_it(command, override, message, tmp_path, capsys):
    args = [command, "scene1", "--set", override]
    if command != "plan":
        args += ["--out", str(tmp_path / "out")]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert f"--set {override}: {message}" in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_plan_json_reports_the_profile_and_the_paper_planner(capsys):
    """--profile paper plans with Algorithm 1 as written (one informed pass: the path comes
    from the first pass or that pass); --set on top of it is recorded."""
    assert (
        main(["plan", "scene2", "--profile", "paper", "--set", "planner.density=6", "--json"]) == 0
    )
    info = json.loads(capsys.readouterr().out)
    assert info["profile"] == "paper" and info["overrides"] == ["planner.density=6"]
    assert info["status"] == "ok" and info["source"] in ("rrt_first", "rrt_informed")
    assert main(["plan", "scene2", "--set", "planner.grid_route=true", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["source"] == "grid"


@pytest.mark.slow
def test_run_records_profile_and_overrides_in_result_json(tmp_path, capsys):
    out = tmp_path / "run"
    argv = ["run", "head_on", "--method", "gvo", "--profile", "paper", "--out", str(out)]
    assert main([*argv, "--set", "gvo.n_actions=200"]) == 0
    assert "profile     paper --set gvo.n_actions=200" in capsys.readouterr().out
    result = json.loads((out / "result.json").read_text())
    assert result["profile"] == "paper" and result["overrides"] == ["gvo.n_actions=200"]
    import numpy as np

    assert result["platform"]["numpy"] == np.__version__  # what decides the last bits
    assert isinstance(result["platform"]["cpu_features"], list)
