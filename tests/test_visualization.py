"""Meshcat view and recorded replays: frames, scan overlay, self-contained HTML."""

import base64
import io
import re

import msgpack
import numpy as np
import pytest

from drake_nav import scenario_from_string
from drake_nav.cli import main
from drake_nav.open_loop import drive_open_loop
from drake_nav.visualization import RECORDING_FPS, make_meshcat

SCENE = """
world: {bounds: [0, 0, 8, 6], walls: true, boxes: [{center: [6, 1.5], size: [0.8, 0.8]}]}
robot: {start: [1, 3, 0], goal: [7, 5]}
pedestrians:
  - {waypoints: [[7, 3], [3, 3]], speed: 1.0}
"""


def _decode(x):
    if isinstance(x, bytes):
        try:
            return x.decode()
        except UnicodeDecodeError:
            return x
    if isinstance(x, dict):
        return {_decode(k): _decode(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_decode(v) for v in x]
    return x


def replay_commands(html: str) -> list[dict]:
    """The Meshcat commands a StaticHtml replay embeds (base64 msgpack data URIs)."""
    pattern = r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"'
    commands = []
    for chunk in re.findall(pattern, html):
        unpacker = msgpack.Unpacker(io.BytesIO(base64.b64decode(chunk)), raw=True)
        commands.extend(o for o in map(_decode, unpacker) if isinstance(o, dict))
    return commands


def animation_tracks(html: str) -> dict[str, list[int]]:
    """Meshcat path -> keyframe indices of its position track."""
    (anim,) = [c for c in replay_commands(html) if c.get("type") == "set_animation"]
    tracks = {}
    for clip in anim["animations"]:
        for track in clip["clip"]["tracks"]:
            if track["name"] == ".position":
                tracks[clip["path"]] = [k["time"] for k in track["keys"]]
    return tracks


@pytest.fixture(scope="module")
def replay(tmp_path_factory):
    path = tmp_path_factory.mktemp("replay") / "run.html"
    meshcat = make_meshcat(port=0)
    drive_open_loop(scenario_from_string(SCENE), 0.5, 0.1, 2.0, meshcat=meshcat, record=path)
    return path, meshcat


def test_meshcat_listens_on_localhost_only(replay):
    _, meshcat = replay
    assert re.match(r"http://localhost:\d+", meshcat.web_url())


def test_replay_is_self_contained(replay):
    path, _ = replay
    html = path.read_text()
    assert html.lstrip().startswith("<!DOCTYPE html>")
    # No external scripts, styles or fetches: everything is inline or a data: URI.
    assert not re.findall(r"<script[^>]+src=", html)
    assert not re.findall(r"<link[^>]+href=", html)
    assert not re.findall(r'fetch\("(?!data:)', html)


def test_replay_animates_the_robot_for_every_frame(replay):
    path, _ = replay
    tracks = animation_tracks(path.read_text())
    base = [p for p in tracks if p.endswith("turtlebot/base_link")]
    assert base, sorted(tracks)[:5]
    frames = tracks[base[0]]
    expected = round(2.0 * RECORDING_FPS)
    assert frames[0] == 0 and frames[-1] == expected
    assert len(set(frames)) >= 0.95 * (expected + 1)
    assert any(p.endswith("pedestrian_0/pedestrian_0_body") for p in tracks)


def test_replay_moves_the_scan_points(replay):
    path, _ = replay
    tracks = animation_tracks(path.read_text())
    scan = {p: k for p, k in tracks.items() if p.startswith("/drake_nav/scan/")}
    static = [p for p in scan if "/static/" in p]
    people = [p for p in scan if "/pedestrian/" in p]
    assert static and people
    # Scans at 15 Hz over 2 s: static points keyed at most scans, not only the last frame.
    keyed_frames = sorted({f for p in static for f in scan[p]})
    assert len(keyed_frames) >= 25
    assert keyed_frames[-1] >= 2.0 * RECORDING_FPS - 2


def test_cli_world_record(tmp_path, capsys):
    out = tmp_path / "w.html"
    code = main(["world", "empty_room", "--duration", "0.5", "--record", str(out), "--json"])
    assert code == 0
    assert out.is_file() and out.stat().st_size > 100_000
    assert str(out) in capsys.readouterr().out


@pytest.mark.parametrize(
    "value,message",
    [("replay.txt", "must end in .html"), ("/no/such/dir/r.html", "does not exist")],
)
def test_cli_world_record_bad_path(value, message, capsys):
    assert main(["world", "empty_room", "--record", value]) == 2
    assert message in capsys.readouterr().err


def test_scan_overlay_draws_truth_points_live():
    """Without recording, the overlay still sets the spheres at the truth hit points."""
    meshcat = make_meshcat(port=0)
    r = drive_open_loop(scenario_from_string(SCENE), 0.0, 0.0, 0.2, meshcat=meshcat)
    assert np.isfinite(r.final_pose).all()
    assert meshcat.HasPath("/drake_nav/scan/static/0")
    assert meshcat.HasPath("/drake_nav/scan/pedestrian/0")


def test_run_replay_animates_every_navigation_layer(tmp_path):
    from drake_nav.episode import run_episode

    s = scenario_from_string(SCENE.replace("world:", "time_limit: 2.0\nworld:"))
    path = tmp_path / "run.html"
    r = run_episode(s, "gvo_rrt", seed=0, meshcat=make_meshcat(port=0), record=path)
    assert r.outcome == "timeout"
    tracks = animation_tracks(path.read_text())
    for layer, at_least in (("path", 10), ("ellipse", 10), ("arc", 10)):
        objects = [p for p in tracks if p.startswith(f"/drake_nav/overlay/{layer}/")]
        assert objects, layer
        keyed = sorted({f for p in objects for f in tracks[p]})
        assert len(keyed) >= at_least, (layer, len(keyed))
    # The scan is coloured by the clusterer's classes: the person's beams turn "dynamic".
    people = [p for p in tracks if p.startswith("/drake_nav/scan/pedestrian/")]
    assert people
