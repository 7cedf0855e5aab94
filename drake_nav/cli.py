"""The ``drake-nav`` command line.

Commands:
    check SCENARIO   validate a scenario and print a summary
    list             list the built-in scenarios
    world SCENARIO   drive the robot open loop with a constant command; print the final pose
    plan SCENARIO    plan once on the scenario's static geometry (paper Algorithm 1)
    run SCENARIO     run a navigation episode and write its result
    bench SCENARIO.. run scenarios x methods x seeds in parallel; summary and figures
    plot DIR         draw the paper's figures of an episode or bench directory
    render DIR       an episode's top-down video (GIF or MP4)

SCENARIO is a path to a YAML file or the name of a built-in scenario. Bad input exits with
status 2 and a one-line message (``FILE: field = value: what is wrong``), never a traceback;
set ``DRAKE_NAV_DEBUG=1`` to see the traceback of an unexpected internal error.
"""

import argparse
import json
import math
import os
import signal
import sys
import threading
import time
from collections.abc import Sequence
from pathlib import Path

from drake_nav.profiles import PROFILES
from drake_nav.resources import builtin_scenario_names
from drake_nav.scenario import Scenario, load_scenario
from drake_nav.validation import ConfigError

__all__ = ["main", "scenario_summary"]

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_BAD_INPUT = 2


def scenario_summary(s: Scenario) -> dict:
    """A JSON-able summary of a scenario (what ``check`` prints)."""
    x0, y0, x1, y1 = s.world.bounds
    return {
        "name": s.name,
        "source": s.source,
        "time_limit": s.time_limit,
        "size": [x1 - x0, y1 - y0],
        "area": (x1 - x0) * (y1 - y0),
        "walls": s.world.walls,
        "boxes": len(s.world.boxes),
        "cylinders": len(s.world.cylinders),
        "pedestrians": len(s.pedestrians),
        "crowd_model": s.crowd_model.kind,
        "robot_visible": s.crowd_model.robot_visible,
        "generator": s.generator.kind,
        "generated_people": s.generator.people if s.generator.kind != "none" else 0,
        "start": list(s.robot.start),
        "goal": list(s.robot.goal),
        "goal_tolerance": s.robot.goal_tolerance,
        "start_goal_distance": s.start_goal_distance,
    }


def _cmd_check(args: argparse.Namespace) -> int:
    s = load_scenario(args.scenario)
    info = scenario_summary(s)
    if args.json:
        print(json.dumps(info))
        return EXIT_OK
    w, h = info["size"]
    sx, sy, syaw = info["start"]
    gx, gy = info["goal"]
    print(f"scenario    {s.name}  ({s.source})")
    print(
        f"room        {w:.2f} x {h:.2f} m ({info['area']:.1f} m^2), "
        f"{'walls' if s.world.walls else 'no walls'}"
    )
    print(f"obstacles   {info['boxes']} boxes, {info['cylinders']} cylinders")
    print(f"pedestrians {info['pedestrians']}", end="")
    if s.generator.kind != "none":
        print(f" + {s.generator.people} drawn per seed ({s.generator.kind})", end="")
    print(
        f", {s.crowd_model.kind}"
        + (
            f" (robot {'visible' if s.crowd_model.robot_visible else 'invisible'})"
            if s.crowd_model.kind != "scripted"
            else ""
        )
    )
    print(
        f"robot       start ({sx:.2f}, {sy:.2f}, yaw {syaw:.2f} rad) -> "
        f"goal ({gx:.2f}, {gy:.2f}), tolerance {info['goal_tolerance']:.2f} m"
    )
    print(f"distance    {info['start_goal_distance']:.2f} m straight line start -> goal")
    print(f"time limit  {s.time_limit:.1f} s")
    print("ok")
    return EXIT_OK


def _finite(name: str, value: float, *, positive: bool = False, nonneg: bool = False) -> float:
    """Check a numeric command-line argument; raise ConfigError naming it."""
    if not math.isfinite(value):
        raise ConfigError(None, name, value, "must be a finite number")
    if positive and value <= 0:
        raise ConfigError(None, name, value, "must be > 0")
    if nonneg and value < 0:
        raise ConfigError(None, name, value, "must be >= 0")
    return value


def _output_file(name: str, value: str, suffix: str, force: bool = False) -> Path:
    """Check an output file argument: the right suffix, a writable directory, and not an
    existing file unless ``force``."""
    path = Path(value)
    if path.suffix.lower() != suffix:
        raise ConfigError(None, name, value, f"must end in {suffix}")
    if path.exists() and not force:
        raise ConfigError(None, name, value, "exists: use --force to overwrite it")
    parent = path.resolve().parent
    if not parent.is_dir():
        raise ConfigError(None, name, value, f"directory {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise ConfigError(None, name, value, f"directory {parent} is not writable")
    return path


def _cmd_world(args: argparse.Namespace) -> int:
    from drake_nav.open_loop import drive_open_loop

    scenario = load_scenario(args.scenario)
    v = _finite("--v", args.v)
    w = _finite("--w", args.w)
    duration = _finite("--duration", args.duration, positive=True)
    if args.seed < 0:
        raise ConfigError(None, "--seed", args.seed, "must be >= 0")
    meshcat = None
    if args.meshcat:
        from drake_nav.visualization import make_meshcat

        meshcat = make_meshcat()
        print(f"meshcat     {meshcat.web_url()} (paced at real time)", flush=True)
    record = _output_file("--record", args.record, ".html", args.force) if args.record else None
    result = drive_open_loop(
        scenario,
        v,
        w,
        duration,
        seed=args.seed,
        meshcat=meshcat,
        record=record,
        realtime_rate=1.0 if args.meshcat else 0.0,
    )
    info = result.summary()
    if record:
        info["record"] = str(record)
    if args.json:
        print(json.dumps(info))
        return EXIT_OK
    x, y, yaw = info["final_pose"]
    print(
        f"scenario    {scenario.name}: command v = {v:g} m/s, w = {w:g} rad/s for {duration:g} s"
    )
    print(f"final pose  x = {x:.3f} m, y = {y:.3f} m, yaw = {yaw:.3f} rad (ground truth)")
    print(
        f"time        {info['sim_time_s']:.2f} s simulated in {info['wall_time_s']:.2f} s "
        f"({info['real_time_factor']:.1f}x real time)"
    )
    if record:
        print(f"replay      {record}")
    return EXIT_OK


def _configured(args: argparse.Namespace) -> Scenario:
    """The scenario named by ``args.scenario`` with ``--profile`` and ``--set`` applied."""
    from drake_nav.profiles import configure_scenario

    return configure_scenario(load_scenario(args.scenario), args.profile, args.set)


def _cmd_plan(args: argparse.Namespace) -> int:
    from drake_nav.planning import plan_on_scenario, plot_plan

    scenario = _configured(args)
    if args.seed < 0:
        raise ConfigError(None, "--seed", args.seed, "must be >= 0")
    plot = _output_file("--plot", args.plot, ".png", args.force) if args.plot else None
    report = plan_on_scenario(scenario, seed=args.seed)
    if plot:
        plot_plan(report, scenario, plot)
    info = report.summary()
    info.update(profile=args.profile, overrides=list(args.set))
    if args.json:
        print(json.dumps(info))
        return EXIT_OK
    print(f"scenario      {scenario.name}: status {report.status} {report.result.reason}".rstrip())
    print(f"profile       {_profile_text(args)}")
    if report.status == "ok":
        print(f"source        {report.source}")
    print(f"planning time {info['planning_time_s'] * 1e3:.1f} ms", end="")
    if info["first_path_time_s"] is not None:
        print(f" (first path after {info['first_path_time_s'] * 1e3:.1f} ms)")
    else:
        print()
    if report.status == "ok":
        print(
            f"path length   {info['path_length']:.3f} m smoothed, "
            f"{info['raw_path_length']:.3f} m raw "
            f"(straight line {scenario.start_goal_distance:.3f} m)"
        )
        print(
            f"clearance     {info['min_clearance']:.3f} m (centre to nearest surface, 1 cm "
            f"samples); max curvature {info['max_curvature']:.2f} 1/m"
        )
    if plot:
        print(f"plot          {plot}")
    return EXIT_OK


def _cmd_run(args: argparse.Namespace) -> int:
    from drake_nav.episode import run_episode, write_episode
    from drake_nav.navigation import METHODS
    from drake_nav.profiles import configure_scenario

    scenario = load_scenario(args.scenario)
    configure_scenario(scenario, args.profile, args.set)  # bad input exits 2 here
    if args.method not in METHODS:
        raise ConfigError(None, "--method", args.method, f"must be one of {', '.join(METHODS)}")
    if args.seed < 0:
        raise ConfigError(None, "--seed", args.seed, "must be >= 0")
    out = (
        Path(args.out) if args.out else Path("out") / f"{scenario.name}_{args.method}_{args.seed}"
    )
    if out.exists() and not out.is_dir():
        raise ConfigError(None, "--out", str(out), "exists and is not a directory")
    if out.is_dir() and any(out.iterdir()) and not args.force:
        raise ConfigError(
            None, "--out", str(out), "exists and is not empty: use --force to overwrite it"
        )
    record = _output_file("--record", args.record, ".html", args.force) if args.record else None
    video = None
    if args.video:
        from drake_nav.render import check_video_path

        video = check_video_path(args.video)
        if video.exists() and not args.force:
            raise ConfigError(None, "--video", str(video), "exists: use --force to overwrite it")
    meshcat = None
    if args.meshcat:
        from drake_nav.visualization import make_meshcat

        meshcat = make_meshcat()
        print(f"meshcat     {meshcat.web_url()} (paced at real time)", flush=True)
    result = run_episode(
        scenario,
        args.method,
        args.seed,
        meshcat=meshcat,
        record=record,
        realtime_rate=1.0 if args.meshcat else 0.0,
        profile=args.profile,
        overrides=args.set,
        scans=args.scans,
    )
    files = write_episode(result, out)
    print(result.summary_line())
    print(f"profile     {_profile_text(args)}")
    print(f"wrote       {', '.join(str(f) for f in files.values())}")
    if record:
        print(f"replay      {record}")
    if video is not None:
        from drake_nav.render import render_run

        render_run(out, video, scan=args.scans)
        print(f"video       {video}")
    return EXIT_OK


def _cmd_render(args: argparse.Namespace) -> int:
    from drake_nav.render import render_run

    out = Path(args.out)
    if out.exists() and not args.force:
        raise ConfigError(None, "--out", str(out), "exists: use --force to overwrite it")
    start = time.perf_counter()
    path = render_run(
        args.dir, out, fps=args.fps, scan=args.scan, dpi=args.dpi, progress=not args.quiet
    )
    size = path.stat().st_size / 1e6
    print(f"wrote       {path} ({size:.1f} MB in {time.perf_counter() - start:.1f} s)")
    return EXIT_OK


class Terminated(BaseException):
    """SIGTERM (e.g. ``kill PID``) during a bench: raised in the main thread, so the worker
    pool is stopped as on Ctrl-C (its workers would otherwise run on)."""


def _terminate(signum, frame) -> None:
    raise Terminated


def _cmd_bench(args: argparse.Namespace) -> int:
    from drake_nav.bench import run_bench

    methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    # (only the main thread may set a handler; the earlier one is restored after the bench)
    main_thread = threading.current_thread() is threading.main_thread()
    before = signal.signal(signal.SIGTERM, _terminate) if main_thread else None
    try:
        report = run_bench(
            args.scenario,
            methods=methods,
            runs=args.runs,
            jobs=args.jobs,
            out=args.out,
            first_seed=args.first_seed,
            force=args.force,
            figures=not args.no_figures,
            progress=not args.quiet,
            profile=args.profile,
            overrides=args.set,
            backend=args.backend,
            address=args.address,
            scans=args.scans,
        )
    finally:
        if main_thread and before is not None:
            signal.signal(signal.SIGTERM, before)
    out = Path(args.out)
    print((out / "summary.md").read_text(encoding="utf-8").split("\n\n", 2)[-1], end="")
    print(f"ran {report['ran']} episode(s); results in {out / 'results.csv'}")
    print(f"wrote       {out / 'summary.md'}, {out / 'summary.csv'}", end="")
    print(f", {out / 'figures'}/" if not args.no_figures else "")
    return EXIT_OK


def _cmd_plot(args: argparse.Namespace) -> int:
    from drake_nav.plots import bench_figures, plot_run_dir
    from drake_nav.results_file import read_results
    from drake_nav.summary import summarize

    d = Path(args.dir)
    if not d.is_dir():
        raise ConfigError(None, "DIR", str(d), "is not a directory")
    if (d / "results.csv").is_file():
        rows, _bad = read_results(
            d / "results.csv", warn=lambda m: print(f"warning: {m}", file=sys.stderr)
        )
        if not rows:
            raise ConfigError(str(d / "results.csv"), "(rows)", 0, "holds no valid results")
        written = bench_figures(d, list(rows.values()), summarize(list(rows.values())))
    elif (d / "result.json").is_file():
        written = plot_run_dir(d)
    else:
        raise ConfigError(
            None, "DIR", str(d), "holds neither results.csv (a bench) nor result.json (a run)"
        )
    for f in written:
        print(f"wrote       {f}")
    return EXIT_OK


def _cmd_list(args: argparse.Namespace) -> int:
    for name in builtin_scenario_names():
        print(name)
    return EXIT_OK


def _suites() -> dict:
    from drake_nav.bench import SUITES

    return SUITES


def _profile_text(args: argparse.Namespace) -> str:
    return args.profile + "".join(f" --set {o}" for o in args.set)


def _add_profile_arguments(p: argparse.ArgumentParser, sweep: bool = False) -> None:
    p.add_argument(
        "--profile",
        default="default",
        choices=tuple(PROFILES),
        help="parameter profile over the scenario's: default (every addition at its default), "
        "paper (Algorithms 1 and 3 as written, every addition off) or before_elimination "
        "(the defaults before the backward elimination, docs/gvo.md)",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="SECTION.FIELD=VALUE",
        help="override one parameter after the profile, e.g. --set gvo.p_th=0.2 or "
        "--set gvo.acceleration_window=null, or how the people move: --set "
        "crowd_model.kind=orca (repeatable)"
        + (
            "; several comma-separated values sweep it: --set gvo.p_th=0.1,0.2 runs every "
            "combination of the swept fields' values"
            if sweep
            else ""
        ),
    )


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse's exit code for usage errors is 2 too
        self.print_usage(sys.stderr)
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="drake-nav", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(
        dest="command", required=True, metavar="COMMAND", parser_class=_Parser
    )
    _add_check_command(sub)
    _add_world_command(sub)
    _add_plan_command(sub)
    _add_run_command(sub)
    _add_bench_command(sub)
    _add_plot_command(sub)
    _add_render_command(sub)
    _add_list_command(sub)
    return parser


def _add_check_command(sub) -> None:
    p = sub.add_parser(
        "check",
        help="validate a scenario and print a summary",
        description="Validate a scenario file (or built-in name) and print a "
        "summary: size, obstacles, pedestrians, start-goal distance.",
    )
    p.add_argument("scenario", metavar="SCENARIO", help="a YAML path or a built-in name")
    p.add_argument("--json", action="store_true", help="print one JSON object instead")
    p.set_defaults(func=_cmd_check)


def _add_world_command(sub) -> None:
    p = sub.add_parser(
        "world",
        help="drive the robot open loop with a constant command",
        description="Drive the robot from rest with a constant command (v, w) through the "
        "DiffDriveController (saturated and rate-limited to the platform's limits) and print "
        "the final true pose and the real-time factor.",
    )
    p.add_argument("scenario", metavar="SCENARIO", help="a YAML path or a built-in name")
    p.add_argument("--v", type=float, default=0.5, help="forward speed, m/s (default 0.5)")
    p.add_argument("--w", type=float, default=0.0, help="yaw rate, rad/s (default 0)")
    p.add_argument("--duration", type=float, default=5.0, help="simulated s (default 5)")
    p.add_argument("--seed", type=int, default=0, help="episode seed (default 0)")
    p.add_argument(
        "--meshcat",
        action="store_true",
        help="show it live in Meshcat (localhost only), paced at real time",
    )
    p.add_argument(
        "--record", metavar="FILE.html", help="write a self-contained HTML replay to FILE.html"
    )
    p.add_argument("--force", action="store_true", help="overwrite an existing --record file")
    p.add_argument(
        "--json",
        action="store_true",
        help="print one JSON object: final_pose, sim_time_s, wall_time_s, real_time_factor "
        "(and record, with --record)",
    )
    p.set_defaults(func=_cmd_world)


def _add_plan_command(sub) -> None:
    p = sub.add_parser(
        "plan",
        help="plan once on the scenario's known static geometry",
        description="Plan a path from the robot's start to its goal on the scenario's walls, "
        "boxes and cylinders with the paper's informed RRT* and spline (Algorithm 1), and "
        "print planning time, path length, clearance and curvature.",
    )
    p.add_argument("scenario", metavar="SCENARIO", help="a YAML path or a built-in name")
    p.add_argument("--seed", type=int, default=0, help="planner seed (default 0)")
    p.add_argument("--plot", metavar="FILE.png", help="draw the trees, ellipse and paths")
    p.add_argument("--force", action="store_true", help="overwrite an existing --plot file")
    p.add_argument(
        "--json",
        action="store_true",
        help="print one JSON object: status, source, planning_time_s, first_path_time_s, "
        "path_length, raw_path_length, min_clearance, max_curvature, reason, profile, "
        "overrides",
    )
    _add_profile_arguments(p)
    p.set_defaults(func=_cmd_plan)


def _add_run_command(sub) -> None:
    p = sub.add_parser(
        "run",
        help="run a navigation episode and write its result",
        description="Run one navigation episode (until success, collision or the time limit) "
        "and write DIR/result.json, trajectory.csv, tracks.csv, paths.csv, events.log and "
        "scenario.yaml. A non-empty DIR is refused unless --force. Exits 0 whatever the "
        "outcome; 2 for bad input.",
    )
    p.add_argument("scenario", metavar="SCENARIO", help="a YAML path or a built-in name")
    p.add_argument("--method", default="gvo_rrt", help="gvo_rrt (default), gvo or dwa")
    p.add_argument("--seed", type=int, default=0, help="episode seed (default 0)")
    p.add_argument("--out", metavar="DIR", help="output directory (default out/NAME_METHOD_SEED)")
    p.add_argument("--meshcat", action="store_true", help="show it live (paced at real time)")
    p.add_argument("--record", metavar="FILE.html", help="write a self-contained HTML replay")
    p.add_argument(
        "--force",
        action="store_true",
        help="overwrite a non-empty --out DIR / --record / --video file",
    )
    p.add_argument("--scans", action="store_true", help="keep the lidar's scans (DIR/scans.npz)")
    p.add_argument(
        "--video",
        metavar="FILE",
        help="also render the episode to FILE.gif or FILE.mp4 (drake-nav render); with "
        "--scans it shows the lidar's returns",
    )
    _add_profile_arguments(p)
    p.set_defaults(func=_cmd_run)


def _add_bench_command(sub) -> None:
    p = sub.add_parser(
        "bench",
        help="run scenarios x methods x seeds; summary and the paper's figures",
        description="Run every (scenario, method, seed) episode in parallel worker processes, "
        "appending each result to DIR/results.csv as it finishes; then write DIR/summary.md, "
        "DIR/summary.csv and DIR/figures/ (Fig. 7a/7b per scenario and method, Fig. 8). An "
        "existing DIR is resumed: only the missing episodes run (a DIR whose scenario files "
        "changed is refused unless --force). SCENARIO is a built-in name, a YAML path or a "
        f"suite ({', '.join(sorted(_suites()))}).",
    )
    p.add_argument("scenario", metavar="SCENARIO", nargs="+", help="scenarios or suites")
    p.add_argument(
        "--methods", default="gvo_rrt,gvo,dwa", help="comma-separated (default gvo_rrt,gvo,dwa)"
    )
    p.add_argument("--runs", type=int, default=10, help="seeds per scenario and method (10)")
    p.add_argument("--first-seed", type=int, default=0, help="the first seed (default 0)")
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: cores)")
    p.add_argument("--out", metavar="DIR", default="out/bench", help="default out/bench")
    p.add_argument("--force", action="store_true", help="discard DIR's earlier results first")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument(
        "--scans",
        action="store_true",
        help="keep every episode's lidar scans (DIR/runs/*/scans.npz, ~1.5 MB each)",
    )
    p.add_argument(
        "--backend",
        default="process",
        choices=("process", "ray"),
        help="where the episodes run: local worker processes (default) or Ray "
        "(pip install 'drake-nav[distributed]')",
    )
    p.add_argument(
        "--address",
        metavar="ADDR",
        default=None,
        help="with --backend ray: the cluster to join (e.g. auto or HOST:6379); default: a "
        "local Ray started for the bench and shut down after",
    )
    _add_profile_arguments(p, sweep=True)
    p.set_defaults(func=_cmd_bench)


def _add_plot_command(sub) -> None:
    p = sub.add_parser(
        "plot",
        help="draw the paper's figures of an episode or bench directory",
        description="DIR from `drake-nav run --out DIR`: write DIR/fig7a.png (2D trace) and "
        "DIR/fig7b.png (x-y-t trace with the tracks' 68% ellipses). DIR from `drake-nav "
        "bench --out DIR`: rewrite DIR/figures/ (Fig. 8 and Fig. 7a/7b per scenario and "
        "method).",
    )
    p.add_argument("dir", metavar="DIR", help="an episode or bench directory")
    p.set_defaults(func=_cmd_plot)


def _add_render_command(sub) -> None:
    p = sub.add_parser(
        "render",
        help="an episode's top-down video (GIF or MP4)",
        description="Render an episode directory (drake-nav run --out DIR, or a bench's "
        "runs/*) to a top-down video in the style of Fig. 7a: the room, the robot with its "
        "heading and trace, the people, the planner's current path, the tracks with their 68% "
        "ellipses and (--scan) the lidar's returns, with the simulated time as a clock. The "
        "suffix of --out chooses the format: .gif (matplotlib and Pillow) or .mp4 "
        "(imageio-ffmpeg: pip install 'drake-nav[video]').",
    )
    p.add_argument("dir", metavar="DIR", help="an episode directory")
    p.add_argument("--out", metavar="FILE", required=True, help="FILE.gif or FILE.mp4")
    p.add_argument(
        "--fps", type=float, default=15.0, help="frames per simulated second (default 15)"
    )
    p.add_argument("--dpi", type=int, default=90, help="pixels per inch of the 6.4 in frame (90)")
    p.add_argument(
        "--scan", action="store_true", help="draw the lidar's returns (needs DIR/scans.npz)"
    )
    p.add_argument("--force", action="store_true", help="overwrite an existing --out file")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_render)


def _add_list_command(sub) -> None:
    p = sub.add_parser(
        "list",
        help="list the built-in scenarios",
        description="List the names of the built-in scenarios.",
    )
    p.set_defaults(func=_cmd_list)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``drake-nav`` console script; returns the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # usage errors (2) and --help (0): a status, not an exception
        return e.code if isinstance(e.code, int) else (EXIT_OK if e.code is None else 2)
    try:
        return int(args.func(args))
    except ConfigError as e:
        print(f"drake-nav: error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("drake-nav: interrupted", file=sys.stderr)
        return 130
    except Terminated:
        print("drake-nav: terminated", file=sys.stderr)
        return 128 + signal.SIGTERM
    except BrokenPipeError:  # e.g. `drake-nav ... | head`: the reader went away
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_OK
    except Exception as e:
        if os.environ.get("DRAKE_NAV_DEBUG"):
            raise
        print(
            f"drake-nav: internal error: {type(e).__name__}: {e} "
            "(set DRAKE_NAV_DEBUG=1 for the traceback)",
            file=sys.stderr,
        )
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
