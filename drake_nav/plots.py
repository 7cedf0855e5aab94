"""The paper's figures from episode and bench outputs (matplotlib, Agg, atomic PNG writes).

- ``fig7a``: the 2D trace of one episode: the planner's spline (red), the robot's and the
  people's true trajectories over the room's static geometry (paper Fig. 7a).
- ``fig7b``: the x-y-t trace: robot and people as curves in (x, y, t) with the tracker's 68%
  position ellipses stacked at their times (paper Fig. 7b).
- ``fig8``: per scene and method, the success rate and the mean time to goal with its std over
  successes (paper Fig. 8).

``plot_run_dir(DIR)`` draws fig7a/fig7b of an episode directory (``drake-nav run --out DIR`` or
a bench's ``runs/*``); ``bench_figures`` draws a bench's fig8 and, per scenario and method, the
lowest seed's fig7a/fig7b.
"""

import csv
import json
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from drake_nav.validation import ConfigError

__all__ = [
    "ELLIPSE_68_D2",
    "bench_figures",
    "draw_static",
    "fig7a",
    "fig7b",
    "fig8",
    "load_run",
    "plot_run_dir",
    "save_figure",
]

#: Mahalanobis d^2 of the 68% ellipse of a 2D Gaussian (chi-square, 2 dof).
ELLIPSE_68_D2 = 2.2958  # -2 ln(1 - 0.6827)

_METHOD_COLOURS = {"gvo_rrt": "tab:red", "gvo": "tab:blue", "dwa": "tab:green"}


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path: "str | Path", dpi: int = 110) -> Path:
    """Save a figure as PNG atomically (temporary file, then rename) and close it."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    fig.savefig(tmp, dpi=dpi, bbox_inches="tight", format="png")
    _plt().close(fig)
    os.replace(tmp, path)
    return path


def draw_static(ax, scenario) -> None:
    """Walls, boxes and cylinders of a scenario on 2D axes; sets limits and equal aspect."""
    from matplotlib.patches import Circle, Polygon

    w = scenario.world
    x0, y0, x1, y1 = w.bounds
    if w.walls:
        ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], color="0.3", lw=3)
    for b in w.boxes:
        c, s = np.cos(b.yaw), np.sin(b.yaw)
        hx, hy = b.size[0] / 2, b.size[1] / 2
        corners = (
            np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]]) @ np.array([[c, s], [-s, c]])
            + b.center
        )
        ax.add_patch(Polygon(corners, color="0.55"))
    for cyl in w.cylinders:
        ax.add_patch(Circle(cyl.center, cyl.radius, color="0.55"))
    ax.set_aspect("equal")
    ax.set_xlim(x0 - 0.3, x1 + 0.3)
    ax.set_ylim(y0 - 0.3, y1 + 0.3)


def _ellipse_axes(cov: np.ndarray, d2: float = ELLIPSE_68_D2):
    """(semi-axis a, semi-axis b, angle rad) of the d^2 ellipse of a 2x2 covariance."""
    vals, vecs = np.linalg.eigh(0.5 * (cov + cov.T))
    vals = np.clip(vals, 0.0, None)
    a, b = np.sqrt(d2 * vals[::-1])
    angle = float(np.arctan2(vecs[1, 1], vecs[0, 1]))
    return float(a), float(b), angle


def _read_csv(path: Path, text: tuple = ()) -> tuple[list, np.ndarray, dict]:
    """(header, data, texts) of a CSV file: its numeric columns, and the columns named in
    ``text`` (where present) as {name: [value per row]}."""
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ConfigError(str(path), "(header)", "", "empty file")
    header = rows[0]
    if any(len(r) != len(header) for r in rows[1:]):
        raise ConfigError(str(path), "(rows)", "", "rows and header differ in length")
    keep = [i for i, h in enumerate(header) if h not in text]
    try:
        data = np.array([[float(r[i]) for i in keep] for r in rows[1:]], float)
    except ValueError as e:
        raise ConfigError(str(path), "(rows)", "", f"not numeric: {e}") from None
    texts = {header[i]: [r[i] for r in rows[1:]] for i in range(len(header)) if i not in keep}
    return [header[i] for i in keep], data.reshape(-1, len(keep)), texts


def load_run(run_dir: "str | Path") -> dict:
    """An episode directory's files: result, scenario, trajectory, tracks, paths.

    Raises:
        ConfigError: a missing or unreadable file, named.
    """
    from drake_nav.scenario import load_scenario

    d = Path(run_dir)
    if not (d / "result.json").is_file():
        raise ConfigError(None, "RUN_DIR", str(d), "holds no result.json (not an episode dir)")
    try:
        result = json.loads((d / "result.json").read_text(encoding="utf-8"))
    except ValueError as e:
        raise ConfigError(str(d / "result.json"), "(root)", "...", f"not JSON: {e}") from None
    if (d / "scenario.yaml").is_file():
        scenario = load_scenario(d / "scenario.yaml")
    else:
        scenario = load_scenario(result.get("scenario", ""))
    out = {"dir": d, "result": result, "scenario": scenario}
    for name in ("trajectory", "tracks", "paths"):
        f = d / f"{name}.csv"
        if not f.is_file():
            raise ConfigError(None, "RUN_DIR", str(d), f"holds no {name}.csv")
        header, data, texts = _read_csv(f, text=("source",) if name == "paths" else ())
        out[name] = (header, data)
        if name == "paths":
            out["path_sources"] = texts.get("source", [""] * len(data))
    return out


def _columns(header: list, data: np.ndarray) -> dict:
    return {h: data[:, i] for i, h in enumerate(header)}


def _title(run: dict) -> str:
    r = run["result"]
    text = f"{r['scenario']} {r['method']} seed {r['seed']}: {r['outcome']}"
    if r.get("time_to_goal") is not None:
        text += f" in {r['time_to_goal']:.1f} s"
    return text


def fig7a(run: dict, path: "str | Path") -> Path:
    """Paper Fig. 7a: spline (red), robot and people trajectories, 2D."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 6))
    draw_static(ax, run["scenario"])
    tr = _columns(*run["trajectory"])
    _ph, pdata = run["paths"]
    if len(pdata):
        plans = pdata[:, 0].astype(int)
        sources = np.asarray(run["path_sources"])
        for k in np.unique(plans):
            sel = plans == k
            last = k == plans.max()
            source = f", {sources[sel][0]}" if sources[sel][0] else ""
            ax.plot(
                pdata[sel, 2],
                pdata[sel, 3],
                color="tab:red",
                lw=2 if last else 1,
                alpha=1.0 if last else 0.35,
                label=f"path (last plan{source})"
                if last
                else ("earlier plans" if k == 0 else None),
            )
    ax.plot(tr["x"], tr["y"], color="k", lw=1.5, label="robot")
    n_ped = sum(1 for h in tr if h.startswith("ped") and h.endswith("_x"))
    for i in range(n_ped):
        ax.plot(
            tr[f"ped{i}_x"],
            tr[f"ped{i}_y"],
            color="tab:orange",
            lw=1.2,
            label="people" if i == 0 else None,
        )
        ax.plot(tr[f"ped{i}_x"][0], tr[f"ped{i}_y"][0], "o", color="tab:orange", ms=5)
    s = run["scenario"]
    ax.plot(*s.robot.start[:2], "go", ms=8, label="start")
    ax.plot(*s.robot.goal, "r*", ms=12, label="goal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(_title(run))
    ax.legend(loc="best", fontsize=8, framealpha=0.8)
    return save_figure(fig, path)


def fig7b(run: dict, path: "str | Path", ellipse_every: float = 1.0) -> Path:
    """Paper Fig. 7b: x-y-t trace with the tracker's 68% position ellipses every
    ``ellipse_every`` s, for each confirmed track that was ever flagged moving."""
    plt = _plt()
    fig = plt.figure(figsize=(8, 6.5))
    ax = fig.add_subplot(projection="3d")
    tr = _columns(*run["trajectory"])
    ax.plot(tr["x"], tr["y"], tr["t"], color="k", lw=1.5, label="robot")
    n_ped = sum(1 for h in tr if h.startswith("ped") and h.endswith("_x"))
    for i in range(n_ped):
        ax.plot(
            tr[f"ped{i}_x"],
            tr[f"ped{i}_y"],
            tr["t"],
            color="tab:orange",
            lw=1.2,
            label="people (truth)" if i == 0 else None,
        )
    th, tdata = run["tracks"]
    if len(tdata):
        tk = _columns(th, tdata)
        u = np.linspace(0, 2 * np.pi, 40)
        circle = np.stack([np.cos(u), np.sin(u)])
        first = True
        moving = tk.get("moving", np.ones_like(tk["id"]))
        for tid in np.unique(tk["id"][moving > 0]):  # people, not tracked clutter
            rows = np.flatnonzero(tk["id"] == tid)
            next_t = -np.inf
            for r in rows:
                t = tk["t"][r]
                if t < next_t:
                    continue
                next_t = t + ellipse_every
                cov = np.array([[tk["c00"][r], tk["c01"][r]], [tk["c10"][r], tk["c11"][r]]])
                a, b, ang = _ellipse_axes(cov)
                rot = np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
                pts = rot @ (np.array([[a], [b]]) * circle)
                ax.plot(
                    tk["px"][r] + pts[0],
                    tk["py"][r] + pts[1],
                    np.full(u.shape, t),
                    color="tab:purple",
                    lw=1,
                    label="track 68% ellipse" if first else None,
                )
                first = False
    x0, y0, x1, y1 = run["scenario"].world.bounds
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("t (s)")
    ax.set_title(_title(run))
    ax.legend(loc="upper left", fontsize=8)
    return save_figure(fig, path)


def fig8(summary: Sequence[dict], path: "str | Path") -> Path:
    """Paper Fig. 8: success rate and mean time to goal (± std over successes) per scene and
    method, as grouped bars."""
    plt = _plt()
    scenes = list(dict.fromkeys(s["scenario"] for s in summary))
    methods = list(dict.fromkeys(s["method"] for s in summary))
    by = {(s["scenario"], s["method"]): s for s in summary}
    many = len(scenes) > 5  # stacked, with slanted labels
    if many:
        fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(max(8, 0.9 * len(scenes) + 3), 8))
    else:
        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(max(8, 2.2 * len(scenes) + 3), 4))
    width = 0.8 / max(len(methods), 1)
    x = np.arange(len(scenes))
    for j, m in enumerate(methods):
        xs = x - 0.4 + width * (j + 0.5)
        succ = [100 * by[(sc, m)]["success_rate"] if (sc, m) in by else 0.0 for sc in scenes]
        mean = [by.get((sc, m), {}).get("time_to_goal_mean") or 0.0 for sc in scenes]
        std = [by.get((sc, m), {}).get("time_to_goal_std") or 0.0 for sc in scenes]
        colour = _METHOD_COLOURS.get(m)
        ax1.bar(xs, succ, width, label=m, color=colour)
        ax2.bar(xs, mean, width, yerr=std, capsize=3, label=m, color=colour)
        for xi, sc in zip(xs, scenes, strict=True):
            s = by.get((sc, m))
            if s is not None and s["time_to_goal_mean"] is None:
                ax2.text(xi, 0.5, "none", rotation=90, ha="center", va="bottom", fontsize=7)
    # A prefix every scene shares up to an underscore (``stress_``) goes to the title.
    first = scenes[0].split("_")[0] + "_" if "_" in scenes[0] else ""
    prefix = first if len(scenes) > 1 and all(sc.startswith(first) for sc in scenes) else ""
    labels = [sc[len(prefix) :] for sc in scenes]
    for ax in (ax1, ax2):
        if many:
            ax.set_xticks(x, labels, rotation=30, ha="right")
        else:
            ax.set_xticks(x, labels)
        ax.legend(fontsize=8)
    ax1.set_ylabel("success rate (%)")
    ax1.set_ylim(0, 105)
    ax2.set_ylabel("time to goal over successes (s)")
    runs = sorted({s["runs"] for s in summary})
    title = f"success and time to goal ({'/'.join(map(str, runs))} runs each)"
    fig.suptitle(f"{prefix.rstrip('_')}: {title}" if prefix else title)
    fig.tight_layout()
    return save_figure(fig, path)


def plot_run_dir(run_dir: "str | Path", out_dir: "str | Path | None" = None) -> list[Path]:
    """Draw fig7a.png and fig7b.png of an episode directory (into out_dir, default the same)."""
    run = load_run(run_dir)
    out = Path(out_dir) if out_dir is not None else Path(run_dir)
    out.mkdir(parents=True, exist_ok=True)
    return [fig7a(run, out / "fig7a.png"), fig7b(run, out / "fig7b.png")]


def bench_figures(bench_dir: "str | Path", rows: Sequence[dict], summary: Sequence[dict]):
    """A bench's figures: ``figures/fig8.png`` and, per scenario and method, the lowest seed's
    ``figures/fig7a_SCENARIO_METHOD.png`` / ``fig7b_...`` (when its run directory exists).
    A parameter sweep gets one such set per combination, in ``figures/COMBINATION/``
    (:func:`drake_nav.sweep.combination_slug`)."""
    from drake_nav.sweep import combination_slug

    bench_dir = Path(bench_dir)
    combos = list(dict.fromkeys(tuple(s.get("sweep", ())) for s in summary))
    written = []
    for combo in combos:
        figs = bench_dir / "figures"
        if combo:
            figs = figs / combination_slug(combo)
        figs.mkdir(parents=True, exist_ok=True)
        part = [s for s in summary if tuple(s.get("sweep", ())) == combo]
        written.append(fig8(part, figs / "fig8.png"))
        lowest: dict = {}
        for r in rows:
            if tuple(r.get("sweep", ())) != combo:
                continue
            k = (r["scenario"], r["method"])
            if r["outcome"] != "error" and (k not in lowest or r["seed"] < lowest[k]):
                lowest[k] = r["seed"]
        for (scen, method), seed in lowest.items():
            name = f"{scen}_{method}_{seed}" + (f"_{combination_slug(combo)}" if combo else "")
            run_dir = bench_dir / "runs" / name
            if (run_dir / "result.json").is_file():
                run = load_run(run_dir)
                written.append(fig7a(run, figs / f"fig7a_{scen}_{method}.png"))
                written.append(fig7b(run, figs / f"fig7b_{scen}_{method}.png"))
    return written
