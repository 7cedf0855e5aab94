"""Property-based fuzzing of scenario files and of the CLI (hypothesis, derandomized: the same
examples on every run). Every mangled file ends in a clear one-line message naming the file
and the field (or loads as a valid scenario), within a bounded time; never a traceback."""

import contextlib
import copy
import io
import math
import re

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from drake_nav.cli import main
from drake_nav.scenario import ScenarioError, load_scenario

BASE = {
    "time_limit": 20.0,
    "world": {
        "bounds": [0.0, 0.0, 8.0, 6.0],
        "walls": True,
        "boxes": [{"center": [4.0, 1.5], "size": [1.0, 0.6], "yaw": 0.2}],
        "cylinders": [{"center": [5.5, 4.5], "radius": 0.3}],
    },
    "robot": {"start": [1.0, 3.0, 0.0], "goal": [7.0, 3.0], "goal_tolerance": 0.25},
    "pedestrians": [
        {"waypoints": [[7.5, 3.2], [0.5, 3.2]], "speed": 1.0, "start_time": 0.5},
    ],
    "faults": {"lidar": {"invalid_fraction": 0.0}, "goal_changes": []},
    "params": {"gvo": {"p_th": 0.1}, "lidar": {"noise_std": 0.02}},
}

JUNK = st.one_of(
    st.none(),
    st.booleans(),
    st.text(max_size=6),
    st.integers(min_value=-(10**15), max_value=10**15),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([float("nan"), float("inf"), -float("inf"), -1.0, 0.0, 1e300, -1e300]),
    st.lists(st.integers(min_value=-5, max_value=5), max_size=4),
    st.lists(st.lists(st.floats(allow_nan=True), max_size=3), max_size=3),
    st.dictionaries(st.text(max_size=4), st.integers(), max_size=2),
    st.just([]),
    st.just({}),
)


def _paths(node, prefix=()):
    """Every path (tuple of keys / indices) into the nested document."""
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, (*prefix, i))


def _get(doc, path):
    for key in path:
        doc = doc[key]
    return doc


@st.composite
def mangled_text(draw) -> str | bytes:
    kind = draw(
        st.sampled_from(["mutate", "mutate", "mutate", "mutate2", "truncate", "binary", "huge"])
    )
    if kind == "binary":
        return draw(st.binary(min_size=1, max_size=300))
    if kind == "huge":
        return yaml.safe_dump(BASE) + "#" + "x" * (1_100_000)
    text = yaml.safe_dump(BASE, sort_keys=False)
    if kind == "truncate":
        cut = draw(st.integers(min_value=0, max_value=len(text) - 1))
        return text[:cut] + draw(st.sampled_from(["", ":", "[", "{", "- ", "\t", '"']))
    doc = copy.deepcopy(BASE)
    for _ in range(2 if kind == "mutate2" else 1):
        paths = [p for p in _paths(doc) if p]
        path = draw(st.sampled_from(paths))
        parent = _get(doc, path[:-1])
        op = draw(st.sampled_from(["replace", "replace", "delete", "unknown", "empty"]))
        if op == "replace":
            parent[path[-1]] = draw(JUNK)
        elif op == "delete":
            del parent[path[-1]]
        elif op == "unknown" and isinstance(parent, dict):
            parent[draw(st.text(min_size=1, max_size=8))] = draw(JUNK)
        else:
            parent[path[-1]] = [] if isinstance(parent[path[-1]], list) else {}
    return yaml.safe_dump(doc, sort_keys=False, allow_unicode=True)


def _run_cli(args) -> tuple[int, str]:
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        rc = main(args)
    return rc, err.getvalue()


@settings(
    max_examples=80,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(text=mangled_text())
def test_mangled_scenarios_fail_clearly_or_load(text, tmp_path):
    path = tmp_path / "fuzz.yaml"
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    try:
        s = load_scenario(path)
    except ScenarioError as e:
        message = str(e)
        assert message.startswith(f"{path}: "), message
        field_value, _, reason = message[len(str(path)) + 2 :].partition(": ")
        assert " = " in field_value and reason, message
        assert "\n" not in message
        valid = False
    else:
        valid = True
        assert math.isfinite(s.time_limit) and s.time_limit > 0
    # Every command that takes a scenario: exit 2 with one line naming the file, never a
    # traceback; a valid file passes `check`.
    commands = [["check"], ["plan", "--json"], ["world", "--duration", "0.1"], ["run"], ["bench"]]
    for cmd in commands if not valid else [["check"]]:
        args = [cmd[0], str(path), *cmd[1:]]
        if cmd[0] in ("run", "bench"):
            args += ["--out", str(tmp_path / "out")]
        rc, err = _run_cli(args)
        if valid:
            assert rc == 0, err
            continue
        assert rc == 2, (args, err)
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith(f"drake-nav: error: {path}: "), err
        assert "Traceback" not in err


@settings(max_examples=40, deadline=None, derandomize=True)
@given(
    argv=st.lists(
        st.one_of(
            st.sampled_from(
                [
                    "check",
                    "plan",
                    "run",
                    "world",
                    "bench",
                    "plot",
                    "list",
                    "--seed",
                    "--runs",
                    "--jobs",
                    "--methods",
                    "--out",
                    "--v",
                    "--w",
                    "--duration",
                    "--json",
                    "-1",
                    "nan",
                    "inf",
                    "1e309",
                    "head_on",
                    "gvo,astar",
                    "",
                    "--force",
                ]
            ),
            st.text(max_size=6),
        ),
        max_size=5,
    )
)
def test_random_command_lines_never_raise(argv, tmp_path_factory):
    """Arbitrary argument lists: usage errors exit 2, bad values exit 2 with a message, never
    a traceback. (Anything that would start a long run is skipped: it is a valid command.)"""
    if any(a in argv for a in ("run", "bench", "world")) and "head_on" in argv:
        return  # a valid long-running command; covered elsewhere
    if argv[:1] == ["plot"]:
        return  # writes into the named directory; covered in test_bench
    out = tmp_path_factory.mktemp("cli")
    rc, err = _run_cli([*argv, "--out", str(out / "o")] if argv[:1] == ["bench"] else argv)
    assert rc in (0, 2), (argv, rc, err)
    assert "Traceback" not in err and "internal error" not in err, (argv, err)


@pytest.mark.parametrize(
    "section,field,value,message",
    [
        ("platform", "v_max", -1.0, "must be > 0"),
        ("platform", "wheel_separation", 0.5, "must be < 2 * robot_radius"),
        ("lidar", "range_min", 20.0, "must be < range_max"),
        ("lidar", "num_beams", 10**7, "must be <= 10000"),
        ("clusterer", "map_resolution", 0.001, "must be >= 0.01"),
        ("clusterer", "log_odds_occupied", 5.0, "must be < log_odds_max"),
        ("tracker", "tentative_max_misses", 99, "must be <= tracker.max_misses"),
        ("planner", "first_density", 50.0, "must be <= density"),
        ("planner", "path_spacing", 0.9, "must be < planner.max_edge"),
        ("follower", "v_cruise", 3.0, "must be <= platform.v_max"),
        ("gvo", "t_c_th", 3.0, "must be < t_d_th"),
        ("gvo", "p_th", 1.5, "must be < 1"),
        ("gvo", "t_d_th", 0.05, "must be >= gvo.dt"),
        ("dwa", "predict_time", 0.05, "must be >= dwa.dt"),
    ],
)
def test_every_parameter_relation_is_checked_with_the_field_named(section, field, value, message):
    doc = copy.deepcopy(BASE)
    doc["params"] = {section: {field: value}}
    if (section, field) == ("gvo", "t_c_th"):
        doc["params"]["gvo"]["t_d_th"] = 2.0
    text = yaml.safe_dump(doc)
    with pytest.raises(ScenarioError, match=rf"params\.(\w+\.)?{field} = .*" + re.escape(message)):
        from drake_nav import scenario_from_string

        scenario_from_string(text)
