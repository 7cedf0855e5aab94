"""Planning on a scenario's known static geometry: what ``drake-nav plan`` does.

``plan_on_scenario`` rasterises the scenario's walls, boxes and cylinders (5 cm cells), plans
with the paper's Algorithm 1 from the robot's start to its goal, and measures the result against
the exact geometry: the smoothed path's clearance is checked analytically every 1 cm.
``plot_plan`` draws the paper's Fig. 3: the trees, the informed ellipse, the tree's path and the
smoothed one, labelled with where the path came from.
"""

import dataclasses as dc
import time

import numpy as np

from drake_nav.algorithms.clearance import sample_distance
from drake_nav.algorithms.rrt_problem import PlanResult
from drake_nav.algorithms.rrt_star import plan_path
from drake_nav.scenario import Scenario, static_distance
from drake_nav.seeding import rng_for

__all__ = ["PlanReport", "plan_on_scenario", "plot_plan"]


@dc.dataclass
class PlanReport:
    """A plan and its figures (the keys of ``drake-nav plan --json``)."""

    result: PlanResult
    status: str
    planning_time_s: float
    first_path_time_s: float | None
    path_length: float | None  # m, of the smoothed path
    raw_path_length: float | None  # m, of the tree's path
    min_clearance: float | None  # m, from the spline (1 cm samples) to the nearest surface
    max_curvature: float | None  # 1/m

    @property
    def source(self) -> str:
        """Where the path came from (messages.PATH_SOURCES; "" unless ok)."""
        return self.result.source

    def summary(self) -> dict:
        keys = (
            "status",
            "source",
            "planning_time_s",
            "first_path_time_s",
            "path_length",
            "raw_path_length",
            "min_clearance",
            "max_curvature",
        )
        out = {k: getattr(self, k) for k in keys}
        out["reason"] = self.result.reason
        return out


def plan_on_scenario(scenario: Scenario, seed: int = 0, resolution: float = 0.05) -> PlanReport:
    """Plan once from the scenario's start to its goal on its known static geometry."""
    p = scenario.params
    cmap = sample_distance(
        lambda pts: static_distance(scenario, pts), scenario.world.bounds, resolution
    )
    rng = rng_for(seed + p.planner.seed, "planner", 0)
    start = time.perf_counter()
    result = plan_path(
        np.array(scenario.robot.start, float),
        np.array(scenario.robot.goal, float),
        cmap,
        p.planner,
        robot_radius=p.platform.robot_radius,
        kappa_max=p.platform.w_max / p.follower.v_cruise,
        rng=rng,
        bounds=np.array(scenario.world.bounds, float),
    )
    total = time.perf_counter() - start
    if result.status != "ok":
        return PlanReport(
            result, result.status, total, result.first_path_time, None, None, None, None
        )
    sm = result.smooth
    raw_len = float(np.sum(np.linalg.norm(np.diff(result.raw, axis=0), axis=1)))
    fine = _fine_points(sm)
    return PlanReport(
        result,
        "ok",
        total,
        result.first_path_time,
        float(sm["s"][-1]),
        raw_len,
        float(np.min(static_distance(scenario, fine))),
        float(np.max(np.abs(sm["curvature"]))),
    )


def _fine_points(smooth: dict, spacing: float = 0.01) -> np.ndarray:
    s = np.arange(0.0, smooth["s"][-1], spacing)
    return np.column_stack(
        [np.interp(s, smooth["s"], smooth["x"]), np.interp(s, smooth["s"], smooth["y"])]
    )


def plot_plan(report: PlanReport, scenario: Scenario, path) -> None:
    """Draw the trees, the informed ellipse, the raw path, the spline and the people's routes
    to a PNG (atomic)."""
    import os
    from pathlib import Path

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Ellipse

    from drake_nav.plots import draw_static

    fig, ax = plt.subplots(figsize=(8, 6.5))
    draw_static(ax, scenario)  # walls, boxes, cylinders; equal aspect and the room's limits
    r = report.result
    # The first pass's tree in grey, the informed passes' in blue (the last one darkest).
    for i, tree in enumerate(r.trees):
        child = np.arange(1, tree.n)
        seg = np.stack([tree.nodes[tree.parent[child]], tree.nodes[child]], axis=1)
        colour = "0.7" if i == 0 else "tab:blue"
        alpha = 0.7 if i == 0 or i == len(r.trees) - 1 else 0.25
        label = "first pass" if i == 0 else ("informed passes" if i == 1 else None)
        ax.add_collection(LineCollection(seg, colors=colour, lw=0.5, alpha=alpha, label=label))
    if r.ellipse is not None:
        centre, a, b, ang = r.ellipse
        ax.add_patch(
            Ellipse(
                centre,
                2 * a,
                2 * b,
                angle=np.rad2deg(ang),
                fill=False,
                ls="--",
                color="tab:purple",
                label="informed ellipse",
            )
        )
    if len(r.raw):
        raw_label = "grid route (shortcut)" if r.source == "grid" else f"tree path ({r.source})"
        ax.plot(r.raw[:, 0], r.raw[:, 1], "k.-", lw=1, ms=3, label=raw_label)
    if r.smooth is not None:
        ax.plot(r.smooth["x"], r.smooth["y"], color="tab:red", lw=2, label="smoothed path")
    for i, ped in enumerate(scenario.pedestrians):
        wp = np.asarray(ped.waypoints, float).reshape(-1, 2)
        if len(wp) == 0:  # behavior random: its walk is drawn per seed
            continue
        ax.plot(
            wp[:, 0],
            wp[:, 1],
            "--",
            color="tab:orange",
            lw=1.5,
            label="person's route" if i == 0 else None,
        )
        ax.plot(*wp[0], "o", color="tab:orange", ms=6)
    ax.plot(*scenario.robot.start[:2], "go", ms=8, label="start")
    ax.plot(*scenario.robot.goal, "r*", ms=12, label="goal")
    title = f"{scenario.name}: {report.status}"
    if report.path_length is not None:
        title += (
            f", {report.path_length:.2f} m from {report.source},"
            f" {1e3 * report.planning_time_s:.0f} ms"
        )
    ax.set_title(title)
    ax.legend(loc="best", fontsize=8, framealpha=0.8)
    out = Path(path)
    tmp = out.with_name(out.name + ".tmp.png")
    fig.savefig(tmp, dpi=110, bbox_inches="tight")
    plt.close(fig)
    os.replace(tmp, out)
