"""drake_nav's RRT* (paper Algorithm 1) against OMPL's InformedRRTstar, side by side.

    pip install '.[bench]'        # OMPL (the `ompl` wheel on PyPI)
    python benchmarks/planner_vs_ompl.py [--maps 40] [--first-map 0] [--seeds 5]
        [--ompl-time 0.25] [--ompl-runs 5] [--resolution 0.05] [--ompl-on-map] [--json FILE]
        [--set FIELD=VALUE ...]
    python benchmarks/planner_vs_ompl.py --report FILE.json   # the table of a --json run

Maps: 10 x 10 m, 15 random boxes, no walls, start (0.5, 0.5) heading (9.5, 9.5), goal
(9.5, 9.5); clearance 0.3 m (drake_nav: robot radius 0.2 + margin 0.1), range / largest edge
0.6 m. drake_nav plans with its default PlannerParams (``--set`` overrides a field, e.g.
``--set informed_rounds=1``) on a map of the boxes (``sample_distance``: the exact distance at
each cell centre less 0.71 cells, 3.5 cm at the default --resolution of 5 cm); OMPL's state
validity is the exact clearance to the boxes. Every path is checked against the exact boxes
every 1 cm.

Per map it prints, for drake_nav: where its paths came from (``rrt_first``, ``rrt_informed``,
``grid``: the RRT*'s paths are the first two), the median time to its first path and to the
whole plan, the slowest plan, the median smoothed length, clearance violations and the largest
curvature; for OMPL: its time to a first path and its median length (with their range); the
grid reference: the shortest grid routes (Dijkstra on drake_nav's map, ``grid_plan``) shortcut
and smoothed like the tree's paths, a near-lower bound on what any planner on that map can
return, as a reference only; then the ratios. ``--ompl-on-map`` adds OMPL planning on
drake_nav's map (the same conservatism), to tell the planner's quality from the map's.

OMPL's length after a fixed time is a random variable (its sampler, and how many samples the
time buys): the reference is the median of --ompl-runs runs per map (OMPL's global seed is set
once, to 1; a time budget still leaves the runs machine-dependent). drake_nav runs --seeds
planner seeds per map (deterministic per seed); its medians are over the seeds that found a
path (a seed that failed is listed). OMPL's time to a first path is measured by running it in
2 ms slices (it reports a solution only when ``solve`` returns); its validity check is a Python
callback.
"""

import argparse
import dataclasses as dc
import time

import numpy as np

from drake_nav.algorithms.clearance import sample_distance
from drake_nav.algorithms.rrt_star import grid_plan, plan_path
from drake_nav.params import PlannerParams
from drake_nav.scenario import scenario_from_string, static_distance
from drake_nav.seeding import rng_for
from drake_nav.validation import ConfigError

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


POSE = np.array([*START, np.pi / 4])
BOUNDS = np.array([0, 0, 10, 10.0])
KAPPA = np.pi / 0.8


def planner_params(overrides: dict) -> PlannerParams:
    return dc.replace(PlannerParams(), clearance_margin=CLEARANCE - ROBOT_RADIUS, **overrides)


def _measured(scenario, r) -> dict:
    xy = np.column_stack([r.smooth["x"], r.smooth["y"]])
    return dict(
        smooth=path_length(xy),
        violations=violations(scenario, xy),
        curvature=float(np.max(np.abs(r.smooth["curvature"]))),
    )


def run_ours(scenario, seed: int, resolution: float, overrides: dict):
    cmap = grid_map(scenario, resolution)
    start = time.perf_counter()
    r = plan_path(
        POSE,
        GOAL,
        cmap,
        planner_params(overrides),
        robot_radius=ROBOT_RADIUS,
        kappa_max=KAPPA,
        rng=rng_for(seed, "planner", 0),
        bounds=BOUNDS,
    )
    total = time.perf_counter() - start
    if r.status != "ok":
        return dict(status=r.status, total=total, source="")
    return dict(
        status="ok",
        source=r.source,
        first=r.first_path_time,
        total=total,
        raw=path_length(r.raw),
        **_measured(scenario, r),
    )


def run_grid(scenario, resolution: float, overrides: dict):
    """The grid reference: the shortest grid routes, shortcut and smoothed like the tree's."""
    r = grid_plan(
        POSE,
        GOAL,
        grid_map(scenario, resolution),
        planner_params(overrides),
        robot_radius=ROBOT_RADIUS,
        kappa_max=KAPPA,
        bounds=BOUNDS,
    )
    return _measured(scenario, r) if r.status == "ok" else None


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


def report(path: str) -> str:
    """A Markdown table and summary of a ``--json`` file (docs/planner.md's, made by this)."""
    import json

    with open(path, encoding="utf-8") as f:
        data = json.load(f)
    rows = data["maps"]
    lines = [
        "| map | paths from the RRT* | first path (ms) | plan (ms), median / max | length (m) "
        "| OMPL (m), median (range) | grid reference (m) | / OMPL | / grid |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(
            f"| {r['map']} | {r['rrt_share']:.0%} | {r['first_ms']:.0f} | "
            f"{r['median_ms']:.0f} / {r['max_ms']:.0f} | {r['length']:.2f} | "
            f"{r['ompl_length']:.2f} ({r['ompl_range']}) | {r['grid_length']:.2f} | "
            f"{r['vs_ompl']:.3f} | {r['vs_grid']:.3f} |"
        )
    vs_ompl = np.array([r["vs_ompl"] for r in rows], float)
    vs_grid = np.array([r["vs_grid"] for r in rows], float)
    n = sum(data["sources"].values())
    rrt = data["sources"].get("rrt_first", 0) + data["sources"].get("rrt_informed", 0)
    lines += [
        "",
        f"{len(rows)} maps x {data['seeds']} seeds: {rrt} of {n} paths from the RRT* "
        f"({', '.join(f'{k} {v}' for k, v in sorted(data['sources'].items()))}), "
        f"{len(data['failures'])} plans failed; planning median {data['median_ms']:.0f} ms, "
        f"slowest {data['max_ms']:.0f} ms; length / OMPL's median mean "
        f"{np.nanmean(vs_ompl):.3f}, max {np.nanmax(vs_ompl):.3f} "
        f"({int(np.sum(vs_ompl > 1.03))} maps above 1.03); / the grid reference mean "
        f"{np.nanmean(vs_grid):.3f}, max {np.nanmax(vs_grid):.3f} "
        f"({int(np.sum(vs_grid > 1.03))} maps above 1.03).",
    ]
    return "\n".join(lines)


def _overrides(items) -> dict:
    """--set FIELD=VALUE pairs as PlannerParams fields (validated by PlannerParams)."""
    fields = {f.name: f for f in dc.fields(PlannerParams)}
    out = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or key not in fields:
            raise SystemExit(f"--set {item}: must be FIELD=VALUE with FIELD a PlannerParams field")
        default = getattr(PlannerParams(), key)
        try:
            if isinstance(default, bool):
                if text.lower() not in ("true", "false"):
                    raise ValueError("must be true or false")
                value = text.lower() == "true"
            else:
                value = type(default)(text)
        except ValueError as e:
            raise SystemExit(f"--set {item}: {e}") from None
        out[key] = value
    try:
        planner_params(out)
    except ConfigError as e:
        raise SystemExit(f"--set: {e}") from None
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--maps", type=int, default=40)
    parser.add_argument("--first-map", type=int, default=0, help="seed of the first map")
    parser.add_argument("--ompl-time", type=float, default=0.25, help="s given to OMPL")
    parser.add_argument("--seeds", type=int, default=5, help="drake_nav planner seeds per map")
    parser.add_argument(
        "--ompl-runs", type=int, default=5, help="OMPL runs per map (the median is the reference)"
    )
    parser.add_argument(
        "--resolution", type=float, default=0.05, help="m, cell size of drake_nav's map"
    )
    parser.add_argument(
        "--ompl-on-map", action="store_true", help="also run OMPL on drake_nav's map"
    )
    parser.add_argument("--json", metavar="FILE", help="write every map's figures to FILE")
    parser.add_argument(
        "--report", metavar="FILE", help="print a --json FILE as a Markdown table, and stop"
    )
    parser.add_argument(
        "--set", action="append", default=[], metavar="FIELD=VALUE", help="a PlannerParams field"
    )
    args = parser.parse_args()
    if args.report:
        print(report(args.report))
        return
    if not 0.005 <= args.resolution <= 0.2:
        parser.error(f"--resolution: {args.resolution} m is outside [0.005, 0.2]")
    overrides = _overrides(args.set)
    try:
        from ompl import util as ou
    except ImportError:
        raise SystemExit("OMPL is not installed: pip install '.[bench]'") from None
    ou.RNG.setSeed(1)
    print(
        f"{'map':>4} | {'sources':>9} {'first ms':>8} {'ms':>5} {'max ms':>6} {'smooth m':>8} "
        f"{'viol':>4} {'kappa':>5} | {'OMPL first ms':>13} {'median m':>8} {'range m':>11} "
        f"{'viol':>4} | {'grid m':>6} | {'/OMPL':>5} {'/grid':>5}"
        + (f" | {'OMPL map m':>10} {'/OMPL map':>9}" if args.ompl_on_map else "")
    )
    rows, failures, sources, totals = [], [], {}, []
    for k in range(args.first_map, args.first_map + args.maps):
        scenario = random_map(k)
        runs_ours = [
            run_ours(scenario, seed, args.resolution, overrides) for seed in range(args.seeds)
        ]
        totals += [r["total"] for r in runs_ours]
        failed = [seed for seed, r in enumerate(runs_ours) if r["status"] != "ok"]
        failures += [(k, seed, runs_ours[seed]["status"]) for seed in failed]
        mine = [r for r in runs_ours if r["status"] == "ok"]
        for r in mine:
            sources[r["source"]] = sources.get(r["source"], 0) + 1
        if not mine:
            print(f"{k:>4} | ours failed on every seed: {runs_ours[0]['status']}")
            continue
        ours = {key: float(np.median([r[key] for r in mine])) for key in ("first", "smooth")}
        ours["total"] = float(np.median([r["total"] for r in mine]))
        ours["total_max"] = max(r["total"] for r in runs_ours)
        ours["violations"] = sum(r["violations"] for r in mine)
        ours["curvature"] = max(r["curvature"] for r in mine)
        rrt = sum(r["source"] in ("rrt_first", "rrt_informed") for r in mine)
        runs = [run_ompl(scenario, args.ompl_time) for _ in range(args.ompl_runs)]
        solved = [r for r in runs if r["status"] == "ok"]
        lengths = [r["length"] for r in solved]
        firsts = [r["first"] for r in solved if r["first"] is not None]
        theirs = dict(
            length=float(np.median(lengths)) if lengths else np.nan,
            first=float(np.median(firsts)) if firsts else None,
            violations=sum(r["violations"] for r in solved),
            span=f"{min(lengths):.2f}-{max(lengths):.2f}" if lengths else "none solved",
        )
        grid = run_grid(scenario, args.resolution, overrides)
        grid_length = grid["smooth"] if grid else np.nan
        row = dict(
            map=k,
            rrt_share=rrt / len(mine),
            sources={s: sum(r["source"] == s for r in mine) for s in {r["source"] for r in mine}},
            first_ms=ours["first"] * 1e3,
            median_ms=ours["total"] * 1e3,
            max_ms=ours["total_max"] * 1e3,
            length=ours["smooth"],
            violations=ours["violations"],
            curvature=ours["curvature"],
            ompl_first_ms=(theirs["first"] or np.nan) * 1e3,
            ompl_length=theirs["length"],
            ompl_range=theirs["span"],
            ompl_violations=theirs["violations"],
            grid_length=grid_length,
            vs_ompl=ours["smooth"] / theirs["length"],
            vs_grid=ours["smooth"] / grid_length,
            failed_seeds=failed,
        )
        line = (
            f"{k:>4} | {rrt:>3}/{len(mine)} rrt {row['first_ms']:8.1f} {row['median_ms']:5.0f} "
            f"{row['max_ms']:6.0f} {row['length']:8.2f} {row['violations']:4d} "
            f"{row['curvature']:5.2f} | {row['ompl_first_ms']:13.1f} {row['ompl_length']:8.2f} "
            f"{row['ompl_range']:>11} {row['ompl_violations']:4d} | {grid_length:6.2f} | "
            f"{row['vs_ompl']:5.3f} {row['vs_grid']:5.3f}"
        )
        if args.ompl_on_map:
            cmap = grid_map(scenario, args.resolution)
            on_map = [run_ompl(scenario, args.ompl_time, cmap) for _ in range(args.ompl_runs)]
            map_lengths = [r["length"] for r in on_map if r["status"] == "ok"]
            row["ompl_map_length"] = float(np.median(map_lengths)) if map_lengths else np.nan
            line += (
                f" | {row['ompl_map_length']:10.2f} {ours['smooth'] / row['ompl_map_length']:9.3f}"
            )
        rows.append(row)
        print(line + (f"  (ours failed on seeds {failed})" if failed else ""), flush=True)
    if rows:
        vs_ompl = np.array([r["vs_ompl"] for r in rows if np.isfinite(r["vs_ompl"])])
        vs_grid = np.array([r["vs_grid"] for r in rows])
        n_ok = sum(sources.values())
        rrt = sources.get("rrt_first", 0) + sources.get("rrt_informed", 0)
        print(
            f"sources: {rrt}/{n_ok} paths from the RRT* ({sources}); planning: median "
            f"{np.median(totals) * 1e3:.0f} ms, slowest {max(totals) * 1e3:.0f} ms over every "
            f"run (targets <= 250 and <= 400 ms: ratios {np.median(totals) / 0.25:.2f}, "
            f"{max(totals) / 0.4:.2f})"
        )
        print(
            f"smoothed length / OMPL's: mean {vs_ompl.mean():.3f}, max {vs_ompl.max():.3f}, "
            f"{np.sum(vs_ompl > 1.03)} of the {len(vs_ompl)} maps OMPL solved above 1.03 "
            f"(target: none); "
            f"/ the grid reference: mean {np.nanmean(vs_grid):.3f}, max {np.nanmax(vs_grid):.3f}, "
            f"{np.sum(vs_grid > 1.03)} maps above 1.03 (moonshot: none)"
        )
    runs = args.maps * args.seeds
    print(
        f"ours: {len(failures)} of {runs} runs failed"
        + "".join(f"; map {k} seed {seed}: {status}" for k, seed, status in failures)
    )
    if args.json:
        import json

        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(
                dict(
                    overrides=overrides,
                    seeds=args.seeds,
                    ompl_time=args.ompl_time,
                    ompl_runs=args.ompl_runs,
                    resolution=args.resolution,
                    median_ms=float(np.median(totals) * 1e3) if totals else None,
                    max_ms=float(max(totals) * 1e3) if totals else None,
                    sources=sources,
                    failures=failures,
                    maps=rows,
                ),
                f,
                indent=1,
            )


if __name__ == "__main__":
    main()
