"""drake_nav's RRT* (paper Algorithm 1) against OMPL's InformedRRTstar, side by side.

    pip install '.[bench]'        # OMPL (the `ompl` wheel on PyPI)
    python benchmarks/planner_vs_ompl.py [--maps 10] [--first-map 0] [--seeds 5] [--ompl-time 0.25]
                                         [--ompl-runs 5] [--resolution 0.05]

Maps: 10 x 10 m, 15 random boxes, no walls, start (0.5, 0.5), goal (9.5, 9.5); clearance 0.3 m
(drake_nav: robot radius 0.2 + margin 0.1), range / largest edge 0.6 m. OMPL's state validity
is the exact clearance to the boxes; drake_nav plans on a map of them (`sample_distance`: the
exact distance at each cell centre less 0.71 cells, 3.5 cm at the default --resolution of
5 cm). A second OMPL reference ("OMPL grid") plans on that same map, to tell the planner's
quality from the map's conservatism (its paths are checked only on the map). Both paths are
checked against the exact boxes every 1 cm. Prints per map: time to first path, total planning
time, raw and smoothed lengths, clearance violations, max curvature; then the ratios to the
targets (total <= 250 ms, smoothed length <= 1.03 x OMPL's after --ompl-time seconds).

OMPL's length after a fixed time is a random variable (its sampler, and how many samples the
time buys): on one map it ranged 13.4-16.9 m between runs. The reference is therefore the
median of --ompl-runs runs per map (OMPL's global seed is set once, to 1; a time budget still
leaves the runs machine-dependent), printed with their range. drake_nav is run with --seeds
planner seeds per map (deterministic per seed): its median lengths and times are printed, and
its slowest run is the one held to the time target (medians over the seeds that found a path;
a seed that failed is listed).
"""

import argparse
import dataclasses as dc
import time

import numpy as np

from drake_nav.algorithms.rrt_star import plan_path, sample_distance
from drake_nav.params import PlannerParams
from drake_nav.scenario import scenario_from_string, static_distance
from drake_nav.seeding import rng_for

CLEARANCE = 0.3
ROBOT_RADIUS = 0.2
START, GOAL = np.array([0.5, 0.5]), np.array([9.5, 9.5])


def random_map(seed: int):
    rng = np.random.default_rng(seed)
    boxes = []
    while len(boxes) < 15:
        c = rng.uniform(1.0, 9.0, 2)
        size = rng.uniform(0.4, 1.6, 2)
        if min(np.linalg.norm(c - START), np.linalg.norm(c - GOAL)) < 1.5:
            continue
        boxes.append(
            f"{{center: [{c[0]:.3f}, {c[1]:.3f}], size: [{size[0]:.3f}, "
            f"{size[1]:.3f}], yaw: {rng.uniform(0, np.pi):.3f}}}"
        )
    text = (
        f"world: {{bounds: [0, 0, 10, 10], walls: false, boxes: [{', '.join(boxes)}]}}\n"
        "robot: {start: [0.5, 0.5, 0.785], goal: [9.5, 9.5]}\n"
    )
    return scenario_from_string(text, f"boxes{seed}")


def path_length(xy: np.ndarray) -> float:
    return float(np.sum(np.linalg.norm(np.diff(xy, axis=0), axis=1)))


def violations(scenario, xy: np.ndarray) -> int:
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))])
    fine = np.arange(0.0, s[-1], 0.01)
    pts = np.column_stack([np.interp(fine, s, xy[:, 0]), np.interp(fine, s, xy[:, 1])])
    return int(np.sum(static_distance(scenario, pts) <= CLEARANCE))


def run_ours(scenario, seed: int, resolution: float):
    params = dc.replace(PlannerParams(), clearance_margin=CLEARANCE - ROBOT_RADIUS)
    cmap = grid_map(scenario, resolution)
    start = time.perf_counter()
    r = plan_path(
        np.array([*START, np.pi / 4]),
        GOAL,
        cmap,
        params,
        robot_radius=ROBOT_RADIUS,
        kappa_max=np.pi / 0.8,
        rng=rng_for(seed, "planner", 0),
        bounds=np.array([0, 0, 10, 10.0]),
    )
    total = time.perf_counter() - start
    if r.status != "ok":
        return dict(status=r.status, total=total)
    xy = np.column_stack([r.smooth["x"], r.smooth["y"]])
    return dict(
        status="ok",
        first=r.first_path_time,
        total=total,
        raw=path_length(r.raw),
        smooth=path_length(xy),
        violations=violations(scenario, xy),
        curvature=float(np.max(np.abs(r.smooth["curvature"]))),
    )


def grid_map(scenario, resolution: float):
    """The clearance map drake_nav plans on: the boxes' exact distance sampled at the cell
    centres (conservative by 0.71 cells, 3.5 cm at 5 cm)."""
    return sample_distance(lambda p: static_distance(scenario, p), [0, 0, 10, 10], resolution, 0.5)


def run_ompl(scenario, budget_s: float, cmap=None):
    """OMPL's InformedRRTstar; states valid by exact clearance to the boxes, or (cmap given)
    by the clearance drake_nav's grid map gives (the same map, the same conservatism)."""
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LogLevel.LOG_WARN)
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0.0)
    bounds.setHigh(10.0)
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)

    # Exact clearance to the boxes in plain Python (a numpy call per state would be slower
    # than OMPL itself): box frames precomputed.
    boxes = [
        (b.center[0], b.center[1], np.cos(b.yaw), np.sin(b.yaw), b.size[0] / 2, b.size[1] / 2)
        for b in scenario.world.boxes
    ]
    c2 = CLEARANCE * CLEARANCE

    def valid_on_grid(state):
        return cmap.clearance_at(state[0], state[1]) > CLEARANCE

    def valid(state):
        x, y = state[0], state[1]
        for cx, cy, c, s, hx, hy in boxes:
            dx, dy = x - cx, y - cy
            qx = abs(c * dx + s * dy) - hx
            qy = abs(-s * dx + c * dy) - hy
            if qx < CLEARANCE and qy < CLEARANCE:
                ox, oy = max(qx, 0.0), max(qy, 0.0)
                if ox * ox + oy * oy <= c2:
                    return False
        return True

    ss.setStateValidityChecker(valid if cmap is None else valid_on_grid)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(0.01 / space.getMaximumExtent())
    start, goal = space.allocState(), space.allocState()
    start[0], start[1] = START
    goal[0], goal[1] = GOAL
    ss.setStartAndGoalStates(start, goal)
    objective = ob.PathLengthOptimizationObjective(si)
    ss.setOptimizationObjective(objective)
    planner = og.InformedRRTstar(si)
    planner.setRange(0.6)
    ss.setPlanner(planner)
    ss.setup()
    # Time to a first solution: OMPL's RRT* reports a solution only when solve() returns, so
    # it is run in 2 ms slices (the tree carries over between calls) until one is exact; then
    # the rest of the budget in one call.
    t0 = time.perf_counter()
    first = None
    while time.perf_counter() - t0 < budget_s - 0.002:
        ss.solve(0.002)
        if ss.haveExactSolutionPath():
            first = time.perf_counter() - t0
            break
    remaining = budget_s - (time.perf_counter() - t0)
    if remaining > 0:
        ss.solve(remaining)
    if not ss.haveExactSolutionPath():
        return dict(status="no_path")
    path = ss.getSolutionPath()
    xy = np.array(
        [[path.getState(i)[0], path.getState(i)[1]] for i in range(path.getStateCount())]
    )
    return dict(
        status="ok",
        first=first,
        total=budget_s,
        length=path_length(xy),
        violations=violations(scenario, xy),
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--maps", type=int, default=10)
    parser.add_argument("--first-map", type=int, default=0, help="seed of the first map")
    parser.add_argument("--ompl-time", type=float, default=0.25, help="s given to OMPL")
    parser.add_argument("--seeds", type=int, default=5, help="drake_nav planner seeds per map")
    parser.add_argument(
        "--ompl-runs", type=int, default=5, help="OMPL runs per map (the median is the reference)"
    )
    parser.add_argument(
        "--resolution", type=float, default=0.05, help="m, cell size of drake_nav's map"
    )
    args = parser.parse_args()
    if not 0.005 <= args.resolution <= 0.2:
        parser.error(f"--resolution: {args.resolution} m is outside [0.005, 0.2]")
    try:
        from ompl import util as ou
    except ImportError:
        raise SystemExit("OMPL is not installed: pip install '.[bench]'") from None
    ou.RNG.setSeed(1)
    print(
        f"{'map':>4} | {'ours first ms':>13} {'total ms':>8} {'max ms':>6} {'raw m':>6} "
        f"{'smooth m':>8} "
        f"{'viol':>4} {'kappa':>5} | {'OMPL first ms':>13} {'median m':>8} {'range m':>11} "
        f"{'viol':>4} | "
        f"{'ratio':>5} | {'OMPL grid m':>11} {'ratio':>5}"
    )
    ratios, grid_ratios, totals, failures = [], [], [], []
    for k in range(args.first_map, args.first_map + args.maps):
        scenario = random_map(k)
        runs_ours = [run_ours(scenario, seed, args.resolution) for seed in range(args.seeds)]
        failed = [seed for seed, r in enumerate(runs_ours) if r["status"] != "ok"]
        failures += [(k, seed, runs_ours[seed]["status"]) for seed in failed]
        mine = [r for r in runs_ours if r["status"] == "ok"]
        if not mine:
            print(f"{k:>4} | ours failed on every seed: {runs_ours[0]['status']}")
            continue
        ours = {
            key: float(np.median([r[key] for r in mine])) for key in ("first", "raw", "smooth")
        }
        ours["total"] = max(r["total"] for r in runs_ours)
        ours["total_median"] = float(np.median([r["total"] for r in mine]))
        ours["violations"] = sum(r["violations"] for r in mine)
        ours["curvature"] = max(r["curvature"] for r in mine)
        runs = [run_ompl(scenario, args.ompl_time) for _ in range(args.ompl_runs)]
        solved = [r for r in runs if r["status"] == "ok"]
        if not solved:
            print(f"{k:>4} | OMPL solved 0/{len(runs)}")
            continue
        lengths = [r["length"] for r in solved]
        firsts = [r["first"] for r in solved if r["first"] is not None]
        theirs = dict(
            length=float(np.median(lengths)),
            first=float(np.median(firsts)) if firsts else None,
            violations=sum(r["violations"] for r in solved),
            span=f"{min(lengths):.2f}-{max(lengths):.2f}",
        )
        ratio = ours["smooth"] / theirs["length"]
        ratios.append(ratio)
        cmap = grid_map(scenario, args.resolution)
        on_grid = [run_ompl(scenario, args.ompl_time, cmap) for _ in range(args.ompl_runs)]
        grid_lengths = [r["length"] for r in on_grid if r["status"] == "ok"]
        grid_length = float(np.median(grid_lengths)) if grid_lengths else np.nan
        grid_ratios.append(ours["smooth"] / grid_length)
        totals.append(ours["total"])
        print(
            f"{k:>4} | {ours['first'] * 1e3:13.1f} {ours['total_median'] * 1e3:8.1f} "
            f"{ours['total'] * 1e3:6.0f} {ours['raw']:6.2f} {ours['smooth']:8.2f} "
            f"{ours['violations']:4d} "
            f"{ours['curvature']:5.2f} | {(theirs['first'] or np.nan) * 1e3:13.1f} "
            f"{theirs['length']:8.2f} {theirs['span']:>11} {theirs['violations']:4d} | "
            f"{ratio:5.3f} | {grid_length:11.2f} {grid_ratios[-1]:5.3f}"
            + (f"  (ours failed on seeds {failed})" if failed else "")
        )
    if ratios:
        print(
            f"total planning: max {max(totals) * 1e3:.0f} ms over every seed (target <= 250 ms, "
            f"ratio "
            f"{max(totals) / 0.25:.2f}); smoothed / OMPL length: mean {np.mean(ratios):.3f}, "
            f"max {max(ratios):.3f} (target <= 1.03); against OMPL on drake_nav's grid map: "
            f"mean {np.nanmean(grid_ratios):.3f}, max {np.nanmax(grid_ratios):.3f}"
        )
    runs = args.maps * args.seeds
    print(
        f"ours: {len(failures)} of {runs} runs failed"
        + "".join(f"; map {k} seed {seed}: {status}" for k, seed, status in failures)
    )


if __name__ == "__main__":
    main()
