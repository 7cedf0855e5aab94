"""Scenario loading and validation: every error names the file, the field and the value."""

import math
import re
import textwrap

import pytest

from drake_nav import ScenarioError, load_scenario, scenario_from_string
from drake_nav.resources import builtin_scenario_names

GOOD = textwrap.dedent(
    """\
    name: sample
    time_limit: 40.0
    world:
      bounds: [0.0, 0.0, 10.0, 8.0]
      walls: true
      boxes:     [{center: [3.0, 2.0], size: [1.0, 0.5], yaw: 0.0}]
      cylinders: [{center: [5.0, 5.5], radius: 0.3}]
    robot:
      start: [1.0, 4.0, 0.0]
      goal: [8.5, 4.0]
      goal_tolerance: 0.25
    pedestrians:
      - waypoints: [[9.5, 4.0], [0.5, 4.0]]
        speed: 1.0
        start_time: 0.0
        radius: 0.3
    """
)


def write(tmp_path, text, name="scn.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_good_file_loads_every_key(tmp_path):
    s = load_scenario(write(tmp_path, GOOD))
    assert s.name == "sample"
    assert s.time_limit == 40.0
    assert s.world.bounds == [0.0, 0.0, 10.0, 8.0]
    assert s.world.boxes[0].size == [1.0, 0.5]
    assert s.world.boxes[0].height == 1.0  # default
    assert s.world.cylinders[0].radius == 0.3
    assert s.robot.goal == [8.5, 4.0]
    assert s.pedestrians[0].waypoints == [[9.5, 4.0], [0.5, 4.0]]
    assert s.start_goal_distance == pytest.approx(7.5)
    # Parameters keep the paper's defaults (Table I) when not overridden.
    assert s.params.platform.v_max == 1.6
    assert s.params.platform.w_max == pytest.approx(math.pi)
    assert s.params.lidar.num_beams == 811
    assert s.params.lidar.resolution_deg == pytest.approx(1 / 3)


def test_name_defaults_to_file_stem(tmp_path):
    s = load_scenario(write(tmp_path, GOOD.replace("name: sample\n", ""), "my_room.yaml"))
    assert s.name == "my_room"


def test_optional_keys_default(tmp_path):
    text = "world: {bounds: [0, 0, 5, 5]}\nrobot: {start: [1, 1, 0], goal: [4, 4]}\n"
    s = load_scenario(write(tmp_path, text))
    assert s.robot.goal_tolerance == 0.25
    assert s.world.walls is True
    assert s.pedestrians == []


def test_params_override(tmp_path):
    text = GOOD + "params:\n  platform: {v_max: 1.0}\n  planner: {density: 10.0}\n"
    s = load_scenario(write(tmp_path, text))
    assert s.params.platform.v_max == 1.0
    assert s.params.platform.w_max == pytest.approx(math.pi)  # untouched
    assert s.params.planner.density == 10.0
    assert s.params.planner.max_edge == 0.6


@pytest.mark.parametrize("name", ["empty_room", "head_on", "crossing"])
def test_builtin_scenarios_load_by_name(name):
    assert name in builtin_scenario_names()
    s = load_scenario(name)
    assert s.name == name
    assert s.source.endswith(f"{name}.yaml")


# (description, text transform, field in the message, value in the message)
BAD = [
    (
        "start outside",
        lambda t: t.replace("start: [1.0, 4.0, 0.0]", "start: [11.0, 4.0, 0.0]"),
        "robot.start",
        "[11.0, 4.0, 0.0]",
    ),
    (
        "goal outside",
        lambda t: t.replace("goal: [8.5, 4.0]", "goal: [8.5, -1.0]"),
        "robot.goal",
        "[8.5, -1.0]",
    ),
    (
        "goal in box",
        lambda t: t.replace("goal: [8.5, 4.0]", "goal: [3.1, 2.1]"),
        "robot.goal",
        "[3.1, 2.1]",
    ),
    (
        "goal near cylinder",
        lambda t: t.replace("goal: [8.5, 4.0]", "goal: [5.0, 5.1]"),
        "robot.goal",
        "[5.0, 5.1]",
    ),
    (
        "start in wall",
        lambda t: t.replace("start: [1.0, 4.0, 0.0]", "start: [0.1, 4.0, 0.0]"),
        "robot.start",
        "[0.1, 4.0, 0.0]",
    ),
    (
        "negative box size",
        lambda t: t.replace("size: [1.0, 0.5]", "size: [1.0, -0.5]"),
        "world.boxes[0].size",
        "[1.0, -0.5]",
    ),
    (
        "zero radius",
        lambda t: t.replace("radius: 0.3}]", "radius: 0.0}]"),
        "world.cylinders[0].radius",
        "0.0",
    ),
    ("zero speed", lambda t: t.replace("speed: 1.0", "speed: 0"), "pedestrians[0].speed", "0.0"),
    (
        "negative time limit",
        lambda t: t.replace("time_limit: 40.0", "time_limit: -5"),
        "time_limit",
        "-5.0",
    ),
    ("nan", lambda t: t.replace("time_limit: 40.0", "time_limit: .nan"), "time_limit", "nan"),
    (
        "inf in a list",
        lambda t: t.replace("goal: [8.5, 4.0]", "goal: [.inf, 4.0]"),
        "robot.goal[0]",
        "inf",
    ),
    (
        "short list",
        lambda t: t.replace("start: [1.0, 4.0, 0.0]", "start: [1.0, 4.0]"),
        "robot.start",
        "[1.0, 4.0]",
    ),
    (
        "long bounds",
        lambda t: t.replace("bounds: [0.0, 0.0, 10.0, 8.0]", "bounds: [0.0, 0.0, 10.0, 8.0, 1.0]"),
        "world.bounds",
        "[0.0, 0.0, 10.0, 8.0, 1.0]",
    ),
    (
        "inverted bounds",
        lambda t: t.replace("bounds: [0.0, 0.0, 10.0, 8.0]", "bounds: [10.0, 0.0, 0.0, 8.0]"),
        "world.bounds",
        "[10.0, 0.0, 0.0, 8.0]",
    ),
    (
        "no waypoints",
        lambda t: t.replace("waypoints: [[9.5, 4.0], [0.5, 4.0]]", "waypoints: []"),
        "pedestrians[0].waypoints",
        "[]",
    ),
    (
        "3-value waypoint",
        lambda t: t.replace("[[9.5, 4.0], [0.5, 4.0]]", "[[9.5, 4.0], [0.5, 4.0, 1.0]]"),
        "pedestrians[0].waypoints[1]",
        "[0.5, 4.0, 1.0]",
    ),
    (
        "waypoint outside",
        lambda t: t.replace("[[9.5, 4.0], [0.5, 4.0]]", "[[9.5, 4.0], [0.5, 9.0]]"),
        "pedestrians[0].waypoints[1]",
        "[0.5, 9.0]",
    ),
    ("unknown top key", lambda t: t + "colour: red\n", "colour", "'red'"),
    (
        "unknown nested key",
        lambda t: t.replace("yaw: 0.0}", "yaw: 0.0, hieght: 2}"),
        "world.boxes[0].hieght",
        "2",
    ),
    (
        "unknown params key",
        lambda t: t + "params:\n  platform: {vmax: 2}\n",
        "params.platform.vmax",
        "2",
    ),
    (
        "bad param value",
        lambda t: t + "params:\n  platform: {v_max: -1.0}\n",
        "params.platform.v_max",
        "-1.0",
    ),
    (
        "param relation",
        lambda t: t + "params:\n  lidar: {range_min: 12.0}\n",
        "params.lidar.range_min",
        "12.0",
    ),
    (
        "string for number",
        lambda t: t.replace("speed: 1.0", "speed: fast"),
        "pedestrians[0].speed",
        "'fast'",
    ),
    (
        "bool for number",
        lambda t: t.replace("speed: 1.0", "speed: true"),
        "pedestrians[0].speed",
        "True",
    ),
    ("number for bool", lambda t: t.replace("walls: true", "walls: 3"), "world.walls", "3"),
    (
        "missing start",
        lambda t: t.replace("  start: [1.0, 4.0, 0.0]\n", ""),
        "robot.start",
        "None",
    ),
    ("missing speed", lambda t: t.replace("    speed: 1.0\n", ""), "pedestrians[0].speed", "None"),
    ("missing world", lambda t: t[t.index("robot:") :], "world", "None"),
    (
        "unknown behavior",
        lambda t: t.replace("radius: 0.3\n", "radius: 0.3\n    behavior: dance\n"),
        "pedestrians[0].behavior",
        "'dance'",
    ),
    (
        "list for mapping",
        lambda t: t[: t.index("world:")] + "world: [1, 2]\n" + t[t.index("robot:") :],
        "world",
        "[1, 2]",
    ),
    (
        "unknown fault",
        lambda t: t + "faults: {lidar_dropout: 0.5}\n",
        "faults.lidar_dropout",
        "0.5",
    ),
]


@pytest.mark.parametrize("what,transform,field,value", BAD, ids=[b[0] for b in BAD])
def test_bad_scenario_names_file_field_value(tmp_path, what, transform, field, value):
    text = transform(GOOD)
    assert text != GOOD, "the transform must change the file"
    path = write(tmp_path, text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    message = str(info.value)
    assert message.startswith(f"{path}: {field} = {value}: "), message
    assert info.value.field == field
    assert info.value.file == str(path)


def test_broken_yaml_names_file_and_line(tmp_path):
    path = write(tmp_path, "time_limit: [1\nworld: {")
    with pytest.raises(
        ScenarioError,
        match=rf"^{re.escape(str(path))}: \(root\) = .*line \d+.*"
        r"not valid YAML",
    ):
        load_scenario(path)


def test_empty_and_binary_files(tmp_path):
    with pytest.raises(ScenarioError, match="the file is empty"):
        load_scenario(write(tmp_path, ""))
    junk = tmp_path / "junk.yaml"
    junk.write_bytes(b"\xff\xfe\x00\x01binary")
    with pytest.raises(ScenarioError, match=r"junk.yaml: \(root\) = .*not a UTF-8 text file"):
        load_scenario(junk)
    big = tmp_path / "big.yaml"
    big.write_text("# " + "x" * 2_000_000)
    with pytest.raises(ScenarioError, match="file too large"):
        load_scenario(big)


def test_missing_file_and_unknown_name(tmp_path):
    missing = tmp_path / "nope.yaml"
    with pytest.raises(ScenarioError, match=r"nope.yaml: \(root\) = .*no such file"):
        load_scenario(missing)
    with pytest.raises(ScenarioError, match=r"built-in: .*head_on"):
        load_scenario("no_such_builtin")


def test_scalar_root_is_rejected():
    with pytest.raises(ScenarioError, match=r"^<string>: \(root\) = \[1, 2\]: expected a mapping"):
        scenario_from_string("[1, 2]")
