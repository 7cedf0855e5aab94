"""`drake-nav render` and `run --video`: an episode directory as a GIF or MP4."""

import sys

import numpy as np
import pytest
from conftest import SMALL

from drake_nav.cli import main
from drake_nav.episode import run_episode, write_episode
from drake_nav.render import _COLOURS, _durations_ms, _rgb, render_run
from drake_nav.scenario import load_scenario


@pytest.fixture(scope="module")
def episode(tmp_path_factory):
    """A short gvo_rrt episode with its scans kept, written to a directory."""
    d = tmp_path_factory.mktemp("render")
    (d / "small.yaml").write_text(SMALL.format(limit=10.0))
    result = run_episode(load_scenario(d / "small.yaml"), "gvo_rrt", 0, scans=True)
    assert result.outcome == "success" and result.scans
    write_episode(result, d / "run")
    return d / "run", result


def _frames(path):
    from PIL import Image

    im = Image.open(path)
    frames, durations = [], []
    for k in range(im.n_frames):
        im.seek(k)
        durations.append(im.info["duration"])
        frames.append(np.asarray(im.convert("RGB")))
    return frames, durations


def _has(frame, colour, tol=6):
    return bool(np.any(np.all(np.abs(frame.astype(int) - _rgb(_COLOURS[colour])) <= tol, -1)))


@pytest.mark.slow
def test_gif_frames_follow_the_simulated_clock(episode, tmp_path):
    """One frame per 1/fps simulated s from 0 to the episode's end, the durations adding up to
    the simulated time; the people, the robot's path and (only with --scan) the scan drawn."""
    run_dir, result = episode
    out = render_run(run_dir, tmp_path / "e.gif", fps=10, progress=False)
    frames, durations = _frames(out)
    t_end = float(result.trajectory[-1, 0])
    assert len(frames) == int(np.floor(t_end * 10 + 1e-9)) + 1
    assert abs(sum(durations[1:]) - 1000 * (len(frames) - 1) / 10) <= 10
    h, w, _ = frames[0].shape
    assert h % 2 == 0 and w % 2 == 0
    last = frames[-1]
    assert _has(last, "person") and _has(last, "path") and not _has(last, "scan", tol=0)
    assert not np.array_equal(frames[0], last)  # the robot moved
    scan = render_run(run_dir, tmp_path / "s.gif", fps=2, scan=True, progress=False)
    assert _has(_frames(scan)[0][-1], "scan", tol=0)


def test_durations_keep_to_the_clock():
    d = _durations_ms(30, 15.0)  # 66.7 ms a frame on GIF's 10 ms grid
    assert set(d) <= {60, 70} and abs(np.cumsum(d)[-1] - 2000) <= 5
    assert _durations_ms(4, 10.0) == [100, 100, 100, 100]


def test_mp4_through_imageio_ffmpeg(episode, tmp_path):
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
    run_dir, result = episode
    out = render_run(run_dir, tmp_path / "e.mp4", fps=10, progress=False)
    assert out.read_bytes()[4:8] == b"ftyp"
    n, _secs = imageio_ffmpeg.count_frames_and_secs(str(out))
    assert n == int(np.floor(float(result.trajectory[-1, 0]) * 10 + 1e-9)) + 1


@pytest.mark.slow
def test_run_video_shortcut(tmp_path, capsys):
    (tmp_path / "small.yaml").write_text(SMALL.format(limit=10.0))
    video = tmp_path / "v.gif"
    args = ["run", str(tmp_path / "small.yaml"), "--out", str(tmp_path / "r")]
    assert main([*args, "--video", str(video), "--scans"]) == 0
    assert "video       " in capsys.readouterr().out
    assert (tmp_path / "r" / "scans.npz").is_file()
    frames, _ = _frames(video)
    assert len(frames) > 10 and _has(frames[-1], "scan", tol=0)


def test_render_bad_input(episode, tmp_path, monkeypatch, capsys):
    run_dir, _ = episode
    cases = [
        (["--out", str(tmp_path / "a.avi")], "must end in .gif or .mp4"),
        (["--out", str(tmp_path / "a.gif"), "--fps", "0"], "--fps = 0.0: must be a number"),
        (["--out", str(tmp_path / "a.gif"), "--dpi", "5"], "--dpi = 5: must be an integer"),
    ]
    for extra, message in cases:
        assert main(["render", str(run_dir), *extra]) == 2
        assert message in capsys.readouterr().err
    assert main(["render", str(tmp_path), "--out", str(tmp_path / "a.gif")]) == 2
    assert "holds no result.json" in capsys.readouterr().err
    (tmp_path / "b.gif").write_bytes(b"x")
    assert main(["render", str(run_dir), "--out", str(tmp_path / "b.gif")]) == 2
    assert "exists: use --force" in capsys.readouterr().err
    bare = tmp_path / "bare"
    bare.mkdir()
    for f in run_dir.iterdir():
        if f.name != "scans.npz":
            (bare / f.name).write_bytes(f.read_bytes())
    assert main(["render", str(bare), "--out", str(tmp_path / "c.gif"), "--scan"]) == 2
    assert "no scans.npz: run the episode with drake-nav run --scans" in capsys.readouterr().err
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)
    assert main(["render", str(run_dir), "--out", str(tmp_path / "d.mp4")]) == 2
    assert "pip install 'drake-nav[video]'" in capsys.readouterr().err
    assert not list(tmp_path.glob("*.tmp*"))
