"""Episode videos: ``drake-nav render DIR --out FILE.gif|FILE.mp4`` (and ``run --video``).

A top-down animation of an episode directory in the style of paper Fig. 7a: the room's static
geometry, the robot (its footprint and heading) with the trace it has driven, the people at
their true positions, the planner's current path, the tracker's confirmed tracks with their
68% position ellipses (moving ones purple, standing ones grey) and, optionally, the lidar's
returns (``scans.npz``, kept by ``drake-nav run --scans``), with the simulated time as a clock.

Frames are drawn at ``fps`` frames per simulated second and played at the simulation's own
speed. GIF goes through matplotlib and Pillow, on one fixed palette (so Pillow stores each
frame as its change from the one before); MP4 (H.264) through ``imageio-ffmpeg``, an optional
extra (``pip install 'drake-nav[video]'``).
"""

import os
import sys
import time
from pathlib import Path

import numpy as np

from drake_nav.plots import ELLIPSE_68_D2, _columns, _ellipse_axes, _plt, draw_static, load_run
from drake_nav.validation import ConfigError

__all__ = ["VIDEO_SUFFIXES", "check_video_path", "render_run"]

#: The formats ``render`` writes, by file suffix.
VIDEO_SUFFIXES = (".gif", ".mp4")

_COLOURS = {
    "robot": "#1f1f1f",
    "trace": "#4d4d4d",
    "person": "#ff7f0e",
    "path": "#d62728",
    "moving": "#9467bd",
    "standing": "#8c8c8c",
    "scan": "#1f77b4",
    "goal": "#d62728",
    "start": "#2ca02c",
    "static": "#8c8c8c",
    "wall": "#4d4d4d",
}


def _rgb(hex_colour: str) -> np.ndarray:
    return np.array([int(hex_colour[i : i + 2], 16) for i in (1, 3, 5)], float)


def _palette() -> list[int]:
    """One GIF palette for every frame: each drawing colour blended over white and over the
    static grey at 8 levels (anti-aliased edges), plus greys; 256 entries."""
    entries = {(255, 255, 255), (0, 0, 0)}
    backgrounds = [np.full(3, 255.0), _rgb(_COLOURS["static"])]
    for c in _COLOURS.values():
        for bg in backgrounds:
            for a in np.linspace(0.0, 1.0, 9):
                entries.add(tuple(round(v) for v in a * _rgb(c) + (1 - a) * bg))
    for g in np.linspace(0, 255, 24):
        entries.add((int(g),) * 3)
    flat = [v for e in sorted(entries)[:256] for v in e]
    return flat + [0] * (768 - len(flat))


def _durations_ms(n: int, fps: float) -> list[int]:
    """GIF frame durations (whole 10 ms ticks) whose running sum keeps to ``k / fps``."""
    ends = np.round(np.arange(1, n + 1) * 100.0 / fps) * 10  # ms, on the 10 ms grid
    return list(np.diff(np.concatenate([[0.0], ends])).astype(int))


class _Writer:
    """Frames (H, W, 3) uint8 to a GIF (Pillow) or an MP4 (imageio-ffmpeg)."""

    def __init__(self, path: Path, fps: float, size: tuple[int, int]):
        self.path, self.fps, self.size = path, fps, size
        self.tmp = path.with_name(path.name + ".tmp" + path.suffix)
        self.frames: list = []
        self.gen = None
        if path.suffix == ".mp4":
            import imageio_ffmpeg

            self.gen = imageio_ffmpeg.write_frames(
                str(self.tmp),
                size,
                fps=fps,
                codec="libx264",
                pix_fmt_out="yuv420p",
                quality=6,
                macro_block_size=2,
                ffmpeg_log_level="error",
            )
            self.gen.send(None)
        else:
            from PIL import Image

            self._pal = Image.new("P", (1, 1))
            self._pal.putpalette(_palette())

    def add(self, frame: np.ndarray) -> None:
        if self.gen is not None:
            self.gen.send(np.ascontiguousarray(frame))
            return
        from PIL import Image

        img = Image.fromarray(frame, "RGB")
        self.frames.append(img.quantize(palette=self._pal, dither=Image.Dither.NONE))

    def close(self) -> None:
        if self.gen is not None:
            self.gen.close()
        else:
            first, *rest = self.frames
            first.save(
                self.tmp,
                format="GIF",
                save_all=True,
                append_images=rest,
                duration=_durations_ms(len(self.frames), self.fps),
                loop=0,
                optimize=False,
                disposal=1,
            )
        os.replace(self.tmp, self.path)

    def abort(self) -> None:
        if self.gen is not None:
            try:
                self.gen.close()
            except Exception:  # ffmpeg already gone
                pass
        self.tmp.unlink(missing_ok=True)


def check_video_path(path: "str | Path") -> Path:
    """``path`` as a Path when its suffix names a format this machine can write.

    Raises:
        ConfigError: another suffix, or ``.mp4`` without imageio-ffmpeg (naming the extra).
    """
    path = Path(path)
    if path.suffix.lower() not in VIDEO_SUFFIXES:
        raise ConfigError(
            None, "--out", str(path), f"must end in {' or '.join(VIDEO_SUFFIXES)} (the format)"
        )
    if path.suffix.lower() == ".mp4":
        try:
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            raise ConfigError(
                None,
                "--out",
                str(path),
                "MP4 needs imageio-ffmpeg, which is not installed: "
                "pip install 'drake-nav[video]' (or write a .gif)",
            ) from None
    return path


def _last_at(times: np.ndarray, t: float) -> int:
    """Index of the last time <= t (-1: none yet)."""
    return int(np.searchsorted(times, t + 1e-9, side="right")) - 1


def _load_scans(run_dir) -> dict:
    """The directory's scans.npz (``t``, ``ranges``, ``angles``)."""
    f = Path(run_dir) / "scans.npz"
    if not f.is_file():
        raise ConfigError(
            None,
            "--scan",
            str(run_dir),
            "the directory holds no scans.npz: run the episode with drake-nav run --scans",
        )
    with np.load(f) as z:
        return {k: np.asarray(z[k]) for k in ("t", "ranges", "angles")}


def _draw_ellipses(ax, ellipses: list, tracks, rows) -> None:
    """The 68% ellipses of the tracks in ``rows`` (one scan's), reusing the patches drawn
    before (``ellipses`` grows as needed); the rest hidden."""
    from matplotlib.patches import Ellipse

    shown = 0
    for r in rows:
        cov = np.array(
            [
                [tracks["c00"][r], tracks["c01"][r]],
                [tracks["c10"][r], tracks["c11"][r]],
            ]
        )
        a, b, ang = _ellipse_axes(cov, ELLIPSE_68_D2)
        if shown == len(ellipses):
            ellipses.append(ax.add_patch(Ellipse((0, 0), 1, 1, fc="none", zorder=8)))
        e = ellipses[shown]
        moving = tracks["moving"][r] > 0 if "moving" in tracks else True
        e.set_center((tracks["px"][r], tracks["py"][r]))
        e.set_width(max(2 * a, 0.05))
        e.set_height(max(2 * b, 0.05))
        e.set_angle(np.degrees(ang))
        e.set_edgecolor(_COLOURS["moving" if moving else "standing"])
        e.set_linewidth(1.5 if moving else 0.8)
        e.set_visible(True)
        shown += 1
    for e in ellipses[shown:]:
        e.set_visible(False)


def _frame(scenario, result: dict, dpi: int, robot_r: float, radii):
    """The figure of one video frame: the room, start and goal, and the artists each frame
    moves (path, trace, scan, robot body and heading, people, clock)."""
    from matplotlib.patches import Circle

    plt = _plt()
    x0, y0, x1, y1 = scenario.world.bounds
    width_in = 6.4
    height_in = width_in * (y1 - y0 + 0.6) / (x1 - x0 + 0.6) + 0.5
    fig = plt.figure(figsize=(width_in, height_in), dpi=dpi)
    w_px, h_px = (round(v * dpi) // 2 * 2 for v in (width_in, height_in))
    fig.set_size_inches(w_px / dpi, h_px / dpi)
    ax = fig.add_axes((0.08, 0.07, 0.9, 0.86))
    draw_static(ax, scenario)
    ax.plot(*scenario.robot.start[:2], "o", color=_COLOURS["start"], ms=6)
    ax.plot(*scenario.robot.goal, "*", color=_COLOURS["goal"], ms=12)
    ax.set_xlabel("x (m)", fontsize=8)
    ax.set_ylabel("y (m)", fontsize=8)
    ax.tick_params(labelsize=7)
    title = f"{result.get('scenario')} {result.get('method')} seed {result.get('seed')}"
    ax.set_title(f"{title}: {result.get('outcome')}", fontsize=9)
    (path_line,) = ax.plot([], [], color=_COLOURS["path"], lw=1.5, zorder=3)
    (trace,) = ax.plot([], [], color=_COLOURS["trace"], lw=1.0, zorder=4)
    (scan_pts,) = ax.plot([], [], ".", color=_COLOURS["scan"], ms=1.5, zorder=5)
    body = Circle((0, 0), robot_r, fc="none", ec=_COLOURS["robot"], lw=1.5, zorder=7)
    ax.add_patch(body)
    (heading,) = ax.plot([], [], color=_COLOURS["robot"], lw=1.5, zorder=7)
    persons = [
        ax.add_patch(Circle((0, 0), r, fc=_COLOURS["person"], ec="none", zorder=6)) for r in radii
    ]
    clock = ax.text(
        0.01, 0.99, "", transform=ax.transAxes, va="top", fontsize=9, family="monospace",
        bbox=dict(fc="white", ec="0.6", alpha=0.9),
    )  # fmt: skip
    artists = dict(path=path_line, trace=trace, scan=scan_pts, body=body, heading=heading)
    artists.update(persons=persons, clock=clock)
    return fig, (w_px, h_px), ax, artists


def render_run(
    run_dir: "str | Path",
    out: "str | Path",
    *,
    fps: float = 15.0,
    scan: bool = False,
    dpi: int = 90,
    progress: bool = True,
    stream=None,
) -> Path:
    """Render an episode directory to ``out`` (``.gif`` or ``.mp4``); returns the path.

    Args:
        run_dir: an episode directory (``drake-nav run --out DIR``, or a bench's ``runs/*``).
        out: the video file; its suffix chooses the format.
        fps: frames per simulated second (played back at the simulation's speed); 1-60.
        scan: draw the lidar's returns (needs the directory's ``scans.npz``).
        dpi: pixels per inch of the 6.4 in wide frame (90: 576 px).
        progress: a progress bar on a terminal (``stream``, default stderr).

    Raises:
        ConfigError: a bad ``fps``, ``out`` suffix, a missing MP4 encoder, a directory that is
            not an episode's, or ``scan`` without ``scans.npz``.
    """

    from drake_nav.pedestrians import scenario_for_seed

    if not (isinstance(fps, (int, float)) and np.isfinite(fps) and 1 <= fps <= 60):
        raise ConfigError(None, "--fps", fps, "must be a number from 1 to 60")
    if not (isinstance(dpi, int) and 20 <= dpi <= 400):
        raise ConfigError(None, "--dpi", dpi, "must be an integer from 20 to 400")
    out = check_video_path(out)
    run = load_run(run_dir)
    scans = _load_scans(run_dir) if scan else None
    stream = stream or sys.stderr
    scenario = run["scenario"]
    result = run["result"]
    people = scenario_for_seed(scenario, int(result.get("seed", 0))).pedestrians
    tr = _columns(*run["trajectory"])
    t_traj = tr["t"]
    n_ped = sum(1 for h in tr if h.startswith("ped") and h.endswith("_x"))
    radii = [people[i].radius if i < len(people) else 0.3 for i in range(n_ped)]
    robot_r = scenario.params.platform.robot_radius

    th, tdata = run["tracks"]
    tracks = _columns(th, tdata) if len(tdata) else None
    track_times = np.unique(tracks["t"]) if tracks is not None else np.zeros(0)
    _ph, pdata = run["paths"]
    plan_times = (
        np.array([pdata[pdata[:, 0] == k][0, 1] for k in np.unique(pdata[:, 0])])
        if len(pdata)
        else np.zeros(0)
    )
    plan_ids = np.unique(pdata[:, 0]) if len(pdata) else np.zeros(0)

    fig, (w_px, h_px), ax, art = _frame(scenario, result, dpi, robot_r, radii)
    path_line, trace, scan_pts, body = art["path"], art["trace"], art["scan"], art["body"]
    heading, persons, clock = art["heading"], art["persons"], art["clock"]
    ellipses: list = []

    t_end = float(t_traj[-1]) if len(t_traj) else 0.0
    times = np.arange(0.0, t_end + 1e-9, 1.0 / fps)
    fig.canvas.draw()
    writer = _Writer(out, float(fps), (w_px, h_px))
    tty = progress and hasattr(stream, "isatty") and stream.isatty()
    start = time.perf_counter()
    try:
        for k, t in enumerate(times):
            i = min(_last_at(t_traj, t), len(t_traj) - 1)
            x, y, yaw = tr["x"][i], tr["y"][i], tr["yaw"][i]
            body.center = (x, y)
            heading.set_data([x, x + robot_r * np.cos(yaw)], [y, y + robot_r * np.sin(yaw)])
            trace.set_data(tr["x"][: i + 1], tr["y"][: i + 1])
            for j, c in enumerate(persons):
                c.center = (tr[f"ped{j}_x"][i], tr[f"ped{j}_y"][i])
            p = _last_at(plan_times, t)
            if p >= 0:
                sel = pdata[:, 0] == plan_ids[p]
                path_line.set_data(pdata[sel, 2], pdata[sel, 3])
            q = _last_at(track_times, t)
            rows = np.flatnonzero(tracks["t"] == track_times[q]) if q >= 0 else []
            _draw_ellipses(ax, ellipses, tracks, rows)
            if scans is not None:
                s = _last_at(scans["t"], t)
                if s >= 0:
                    from drake_nav.algorithms.clustering import scan_points_world

                    m = min(_last_at(t_traj, float(scans["t"][s])), len(t_traj) - 1)
                    pose = np.array([tr["x"][m], tr["y"][m], tr["yaw"][m]])
                    _idx, pts = scan_points_world(scans["ranges"][s], scans["angles"], pose)
                    scan_pts.set_data(pts[:, 0], pts[:, 1])
            clock.set_text(f"t = {t:5.1f} s")
            fig.canvas.draw()
            frame = np.asarray(fig.canvas.buffer_rgba())[:h_px, :w_px, :3]
            writer.add(frame)
            if tty:
                frac = (k + 1) / len(times)
                bar = "#" * int(24 * frac) + "-" * (24 - int(24 * frac))
                stream.write(
                    f"\r\x1b[2K[{bar}] frame {k + 1}/{len(times)} "
                    f"({time.perf_counter() - start:.0f} s)"
                )
                stream.flush()
        writer.close()
    except BaseException:
        writer.abort()
        raise
    finally:
        _plt().close(fig)
        if tty:
            stream.write("\n")
    return out
