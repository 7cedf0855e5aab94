"""Run one navigation episode and collect its result: ``run_episode``.

The runner advances the simulator one scan period at a time; after each it reads the tracker's
tracks (for ``tracks.csv``) and the EpisodeMonitor's outcome, and stops at the first decided
outcome (success, collision, timeout). Compute times are measured around every navigation
system's update callback (wall clock, reporting only: nothing decides on them).
"""

import contextlib
import csv
import dataclasses as dc
import io
import json
import os
import time
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator

from drake_nav.metrics import MONITOR_METRICS, social_metrics
from drake_nav.navigation import build_navigation_diagram
from drake_nav.profiles import configure_scenario
from drake_nav.provenance import platform_info
from drake_nav.scenario import Scenario
from drake_nav.systems import (
    crowd,
    dwa,
    follower,
    goal_reference,
    gvo,
    lidar,
    odometry,
    perception,
    planner,
)
from drake_nav.systems.monitor import metrics_from_state

__all__ = ["EpisodeResult", "run_episode", "write_episode"]

# (module, class, component name) of the timed update callbacks.
_TIMED = (
    (lidar, "Lidar2D", "lidar"),
    (odometry, "Odometry", "odometry"),
    (perception, "LidarClusterer", "clusterer"),
    (perception, "KalmanTracker", "tracker"),
    (planner, "RRTStarPlanner", "planner"),
    (follower, "KlancarFollower", "follower"),
    (goal_reference, "GoalReference", "reference"),
    (gvo, "GVOSelector", "gvo"),
    (dwa, "DWAPlanner", "dwa"),
    (crowd, "CrowdSimulator", "crowd"),
)

#: events.log's line where the path's target changes (messages.PATH_TARGETS; {} the distance
#: from its end to the goal, m).
_GOAL_NOTES = {
    "goal": "planned to the goal",
    "near_goal": "goal taken by a standing person: planned to the safe pose nearest it,"
    " {:.2f} m from it (within the goal tolerance)",
    "wait": "goal blocked by a standing person: waiting {:.2f} m from it until it clears",
}

#: Timed systems that are not part of the robot's control cycle (the planner runs on demand,
#: the crowd is the world's).
_OFF_CYCLE = ("planner", "crowd")


@contextlib.contextmanager
def _timing(times: dict):
    """Time every timed class's ``_update`` (patched on the class while building and running)."""
    saved = []
    for module, name, key in _TIMED:
        cls = getattr(module, name)
        original = cls._update

        def wrapper(self, *args, _original=original, _key=key):
            start = time.perf_counter()
            try:
                return _original(self, *args)
            finally:
                times[_key].append((self.get_name(), time.perf_counter() - start))

        saved.append((cls, original))
        cls._update = wrapper
    try:
        yield
    finally:
        for cls, original in saved:
            cls._update = original


@dc.dataclass
class EpisodeResult:
    """One episode's outcome and metrics (distances surface to surface, in m; times in s)."""

    scenario: str
    method: str
    seed: int
    outcome: str
    time_to_goal: float | None
    path_length: float
    min_pedestrian_distance: float | None
    min_static_clearance: float | None
    personal_space_time: float
    danger_rate: float
    impact_speed: float | None
    mean_abs_dw_dt: float
    compute_ms: dict
    sim_time_s: float
    wall_time_s: float
    trajectory: np.ndarray = dc.field(repr=False, default_factory=lambda: np.zeros((0, 6)))
    trajectory_columns: list = dc.field(repr=False, default_factory=list)
    track_rows: list = dc.field(repr=False, default_factory=list)
    #: The planner's paths as planned: (t, x, y, source) per new ``ok`` path (gvo_rrt only).
    paths: list = dc.field(repr=False, default_factory=list)
    #: The scenario file the episode ran (copied to ``scenario.yaml`` by write_episode).
    scenario_source: str = ""
    #: What degraded and recovered: (t s, component, message), in order (``events.log``).
    events: list = dc.field(default_factory=list)
    #: The parameter profile (``default`` or ``paper``) and the ``SECTION.FIELD=VALUE``
    #: overrides applied over the scenario's parameters (:mod:`drake_nav.profiles`).
    profile: str = "default"
    overrides: list = dc.field(default_factory=list)
    #: The social-navigation metrics (:mod:`drake_nav.metrics`).
    path_efficiency: float | None = None
    personal_zone_time: float = 0.0
    min_time_to_collision: float | None = None
    stalled_time: float = 0.0
    mean_abs_jerk: float = 0.0
    at_fault: str | None = None
    #: m, the length of the planner's first path (gvo_rrt; None without one), and the path
    #: driven over it: how far the dodges took the robot round (a loop shows as a ratio well
    #: above 1).
    first_plan_length: float | None = None
    path_over_first_plan: float | None = None
    #: The versions and CPU features an episode's last bits depend on
    #: (:func:`drake_nav.provenance.platform_info`).
    platform: dict = dc.field(default_factory=dict)
    #: The lidar's scans, when asked for (``run_episode(scans=True)``): (t s, ranges (N,) m,
    #: true labels (N,): -1 no return, 0 static, k + 1 person k) per scan, and the beams'
    #: angles (N,) rad in the sensor frame (``scans.npz``).
    scans: list = dc.field(repr=False, default_factory=list)
    scan_angles: np.ndarray | None = dc.field(repr=False, default=None)

    def to_dict(self) -> dict:
        """JSON-able result (without the trajectory arrays)."""
        out = dc.asdict(self)
        for key in ("trajectory", "trajectory_columns", "track_rows", "paths", "scans"):
            out.pop(key)
        out.pop("scan_angles")
        out["events"] = [{"t": t, "component": c, "message": m} for t, c, m in self.events]
        return out

    def summary_line(self) -> str:
        parts = [f"{self.scenario} {self.method} seed {self.seed}: {self.outcome}"]
        if self.time_to_goal is not None:
            parts.append(f"in {self.time_to_goal:.2f} s")
        parts.append(f"path {self.path_length:.2f} m")
        if self.path_over_first_plan is not None:
            parts.append(f"{self.path_over_first_plan:.2f}x the first plan")
        if self.min_pedestrian_distance is not None:
            parts.append(f"min person distance {self.min_pedestrian_distance:.2f} m")
        parts.append(f"control p99 {self.compute_ms['p99']:.1f} ms")
        parts.append(f"{self.sim_time_s / max(self.wall_time_s, 1e-9):.1f}x real time")
        return ", ".join(parts)


def _first_plan(paths: list, path_length: float) -> dict:
    """first_plan_length and path_over_first_plan of an episode's planned paths."""
    if not paths:
        return {"first_plan_length": None, "path_over_first_plan": None}
    _, x, y, _ = paths[0]
    first = float(np.sum(np.hypot(np.diff(x), np.diff(y))))
    ratio = path_length / first if first > 0 else None
    return {"first_plan_length": first, "path_over_first_plan": ratio}


def _stats(values_s) -> dict:
    v = np.asarray(values_s, float) * 1e3
    if len(v) == 0:
        return {"p50": 0.0, "p99": 0.0, "max": 0.0, "calls": 0, "total": 0.0}
    return {
        "p50": float(np.percentile(v, 50)),
        "p99": float(np.percentile(v, 99)),
        "max": float(v.max()),
        "calls": len(v),
        "total": float(v.sum()),
    }


class _EventLog:
    """Watches the components that can degrade and records each change of their state:
    the lidar going silent (and back), the planner failing (and recovering), the GVO
    stopping or refusing its input (and resuming)."""

    MAX_EVENTS = 500

    def __init__(self, nav, root, period: float):
        self.nav, self.root, self.period = nav, root, period
        self.events: list = []
        self._last: dict = {}

    def _note(self, t: float, component: str, key, message: str) -> None:
        if self._last.get(component) == key:
            return
        self._last[component] = key
        if len(self.events) < self.MAX_EVENTS:
            self.events.append((round(float(t), 4), component, message))

    def _eval(self, system, port: str):
        return system.GetOutputPort(port).Eval(system.GetMyContextFromRoot(self.root))

    def check(self, t: float) -> None:
        nav = self.nav
        scan = self._eval(nav.lidar, "scan")
        if t - scan.t > 1.5 * self.period:
            self._note(t, "lidar", "silent", f"no scan since t = {scan.t:.2f} s")
        elif self._last.get("lidar") == "silent":
            self._note(t, "lidar", "ok", "scans resumed")
        if nav.planner is not None:
            path = self._eval(nav.planner, "path")
            if path.status not in ("ok", "none"):
                self._note(t, "planner", path.status, f"{path.status}: {path.reason}")
            elif path.status == "ok" and self._last.get("planner") not in (None, "ok"):
                self._note(t, "planner", "ok", "planned a path again")
            stats = self._eval(nav.planner, "planner_stats")
            if stats.plans and stats.sources[-1]:
                self._note(
                    t,
                    "planner plan",
                    stats.plans,
                    f"plan {stats.plans} ({stats.reasons[-1]}): {stats.lengths[-1]:.2f} m from"
                    f" {stats.sources[-1]}",
                )
            if stats.plans and stats.reasons[-1] == "berth":
                self._note(
                    t,
                    "planner berth",
                    stats.plans,
                    "replanned: a standing person was mapped within the berth of the path",
                )
            elif stats.plans and not stats.berths[-1] and path.status == "ok":
                self._note(
                    t,
                    "planner berth",
                    stats.plans,
                    f"no path keeps the standing berth from standing people within berth_detour"
                    f" of the length without it: planned without it"
                    f"{', keeping standing_floor' if stats.floors[-1] else ''}"
                    f" (replan: {stats.reasons[-1]})",
                )
            if (
                stats.plans
                and path.status == "ok"
                and (path.target != "goal" or self._last.get("planner goal") is not None)
            ):
                gap = float(np.hypot(path.x[-1] - path.serves[0], path.y[-1] - path.serves[1]))
                self._note(t, "planner goal", path.target, _GOAL_NOTES[path.target].format(gap))
            if stats.plans and stats.reasons[-1] == "stalled":
                self._note(
                    t,
                    "planner stalled",
                    stats.plans,
                    "replanned from where the robot stands: it had not moved for"
                    f" {self.nav.planner.stall_time:g} s",
                )
            if stats.plans and stats.turns[-1]:
                why = (
                    "a turn in place and the path it faces are quicker than the path within"
                    " the turn limit of the robot's heading"
                    if stats.quick_turns[-1]
                    else "no path leaves within the turn limit of the robot's heading"
                )
                why += ": planned with a turn in place at the start"
                self._note(t, "planner turn", stats.plans, why)
        if nav.gvo is not None:
            diag = self._eval(nav.gvo, "diagnostics")
            if diag.mode in ("stop", "invalid"):
                kind = (diag.mode, " ".join(diag.reason.split()[:2]))
                self._note(t, "gvo", kind, f"{diag.mode}: {diag.reason}")
            elif diag.reason.startswith("escape"):
                self._note(t, "gvo", "escape", diag.reason)
            elif diag.mode in ("follow", "avoid") and self._last.get("gvo") not in (None, "go"):
                self._note(t, "gvo", "go", f"moving again ({diag.mode})")


class _Recorder:
    """What an episode keeps besides the loggers, read once per scan: the confirmed tracks,
    every new path of the planner and (``scans``) the lidar's scans with their true labels."""

    def __init__(self, nav, root, scans: bool) -> None:
        self.nav = nav
        self.tr_ctx = nav.tracker.GetMyContextFromRoot(root)
        self.pl_ctx = nav.planner.GetMyContextFromRoot(root) if nav.planner is not None else None
        self.li_ctx = nav.lidar.GetMyContextFromRoot(root) if scans else None
        self.track_rows, self.last_t, self.paths, self.last_path = [], -1.0, [], None
        self.scan_rows, self.scan_angles, self.last_scan = [], None, -1.0

    def sample(self) -> None:
        nav = self.nav
        tracks = nav.tracker.GetOutputPort("tracks").Eval(self.tr_ctx)
        if tracks.t > self.last_t:
            self.last_t = tracks.t
            for i in np.flatnonzero(tracks.confirmed):
                self.track_rows.append(
                    [
                        tracks.t,
                        int(tracks.ids[i]),
                        *tracks.means[i],
                        *tracks.covs[i].ravel(),
                        int(tracks.moving[i]),
                    ]
                )
        if self.pl_ctx is not None:
            path = nav.planner.GetOutputPort("path").Eval(self.pl_ctx)
            key = (path.t, path.status, len(path))
            if key != self.last_path:
                self.last_path = key
                if path.status == "ok":
                    self.paths.append((path.t, path.x.copy(), path.y.copy(), path.source))
        if self.li_ctx is not None:
            scan = nav.lidar.GetOutputPort("scan").Eval(self.li_ctx)
            if scan.t > self.last_scan:
                self.last_scan = scan.t
                truth = nav.lidar.GetOutputPort("scan_truth").Eval(self.li_ctx)
                self.scan_rows.append(
                    (
                        float(scan.t),
                        np.array(scan.ranges, float),
                        np.array(truth.labels, np.int16),
                    )
                )
                self.scan_angles = np.array(scan.angles, float)


def _trajectory(nav, root) -> tuple[np.ndarray, list]:
    """The ground-truth loggers as one array, ``t, x, y, yaw, v, w, ped<i>_x, ped<i>_y``."""
    robot = nav.robot_log.FindLog(root)
    peds = nav.pedestrian_log.FindLog(root)
    t = robot.sample_times()
    traj = np.column_stack([t, robot.data().T])
    columns = ["t", "x", "y", "yaw", "v", "w"]
    if peds.data().shape[0]:
        pd = peds.data().T.reshape(len(t), -1, 4)[:, :, :2].reshape(len(t), -1)
        traj = np.column_stack([traj, pd])
        for i in range(pd.shape[1] // 2):
            columns += [f"ped{i}_x", f"ped{i}_y"]
    return traj, columns


def run_episode(
    scenario: Scenario,
    method: str = "gvo_rrt",
    seed: int = 0,
    meshcat=None,
    record: "str | Path | None" = None,
    realtime_rate: float = 0.0,
    *,
    profile: str = "default",
    overrides: Sequence[str] = (),
    scans: bool = False,
) -> EpisodeResult:
    """Simulate one episode until success, collision or the time limit.

    Args:
        scenario: a loaded scenario.
        method: ``gvo_rrt`` (the paper's scheme) or ``gvo`` (the baseline).
        seed: episode seed (>= 0): pedestrians' jitter, sensor noise, planner draws.
        meshcat: a Meshcat to show the run in, or None.
        record: path of a self-contained HTML replay (a localhost Meshcat is made if needed).
        realtime_rate: pace the simulation (1.0 = real time); 0 runs as fast as possible.
        profile: ``default`` or ``paper`` (:mod:`drake_nav.profiles`), over the scenario's
            parameters.
        overrides: ``SECTION.FIELD=VALUE`` strings applied after the profile (a
            ``crowd_model.FIELD`` one to the scenario's people).
        scans: keep every lidar scan (``EpisodeResult.scans``; ``scans.npz`` of
            :func:`write_episode`), e.g. for ``drake-nav render --scan``.

    Raises:
        ConfigError: an unknown profile or a bad override (before anything is built).
    """
    overrides = list(overrides)
    scenario = configure_scenario(scenario, profile, overrides)
    if record is not None and meshcat is None:
        from drake_nav.visualization import make_meshcat

        meshcat = make_meshcat()
    times: dict = defaultdict(list)
    with _timing(times):
        nav = build_navigation_diagram(scenario, method, seed, meshcat)
        if record is not None:
            from drake_nav.visualization import start_recording

            start_recording(meshcat)
        sim = Simulator(nav.diagram)
        sim.set_target_realtime_rate(realtime_rate)
        sim.Initialize()
        root = sim.get_context()
        period = scenario.params.lidar.period
        mon_ctx = nav.monitor.GetMyContextFromRoot(root)
        recorder = _Recorder(nav, root, scans)
        log = _EventLog(nav, root, period)
        start = time.perf_counter()
        k = 0
        while True:
            k += 1
            t_next = min(k * period, scenario.time_limit + 0.011)
            status = sim.AdvanceTo(t_next)
            recorder.sample()
            log.check(t_next)
            state = nav.monitor.GetOutputPort("metrics").Eval(mon_ctx)
            if status.reason() == status.ReturnReason.kReachedTerminationCondition:
                break  # the EpisodeMonitor decided the outcome
            if state[0] != 0 or t_next >= scenario.time_limit + 0.01:
                break
        wall = time.perf_counter() - start
    if record is not None:
        from drake_nav.visualization import save_recording

        save_recording(meshcat, record)
    metrics = metrics_from_state(np.asarray(state))
    if metrics["outcome"] == "running":  # the loop ran past the limit without a verdict
        metrics["outcome"] = "timeout"
    traj, columns = _trajectory(nav, root)
    social = social_metrics(traj, nav.world.scenario, metrics["outcome"], metrics["path_length"])
    per_component = {key: _stats([dt for _, dt in samples]) for key, samples in times.items()}
    # The control cycle of scan k: the k-th call of every system in it (they all run once per
    # scan, at the scan rate).
    loops = [v for key, v in times.items() if key not in _OFF_CYCLE]
    n_cycles = min((len(v) for v in loops), default=0)
    cycle = [sum(v[i][1] for v in loops) for i in range(n_cycles)]
    compute = _stats(cycle)
    compute["per_component"] = per_component
    sim_time = float(root.get_time())
    return EpisodeResult(
        scenario=scenario.name,
        method=method,
        seed=seed,
        outcome=metrics["outcome"],
        **{name: metrics[name] for name in MONITOR_METRICS},
        compute_ms=compute,
        sim_time_s=sim_time,
        wall_time_s=wall,
        trajectory=traj,
        trajectory_columns=columns,
        track_rows=recorder.track_rows,
        paths=recorder.paths,
        **_first_plan(recorder.paths, metrics["path_length"]),
        scenario_source=scenario.source,
        events=log.events,
        profile=profile,
        overrides=overrides,
        scans=recorder.scan_rows,
        scan_angles=recorder.scan_angles,
        platform=platform_info(),
        **social,
    )


def _atomic_write(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def _csv_text(header: list, rows) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        writer.writerow([f"{v:.10g}" if isinstance(v, float) else v for v in row])
    return buf.getvalue()


def write_episode(result: EpisodeResult, out_dir: "str | Path") -> dict:
    """Write ``result.json``, ``trajectory.csv``, ``tracks.csv``, ``paths.csv``, ``events.log``
    (one line per event: time, component, what happened), ``scans.npz`` when the scans were
    kept (``t`` (S,) s, ``ranges`` (S, N) m, ``labels`` (S, N) the simulator's truth per beam:
    -1 no return, 0 static, k + 1 person k; ``angles`` (N,) rad) and a copy of the scenario
    file, ``scenario.yaml`` (each atomically: written to a temporary file, then renamed) to
    out_dir."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    _atomic_write(out / "result.json", json.dumps(result.to_dict(), indent=2) + "\n")
    _atomic_write(
        out / "trajectory.csv",
        _csv_text(result.trajectory_columns, (list(map(float, r)) for r in result.trajectory)),
    )
    cov = [f"c{i}{j}" for i in range(4) for j in range(4)]
    rows = ([float(r[0]), int(r[1]), *map(float, r[2:-1]), int(r[-1])] for r in result.track_rows)
    header = ["t", "id", "px", "py", "vx", "vy", *cov, "moving"]
    _atomic_write(out / "tracks.csv", _csv_text(header, rows))
    path_rows = (
        [k, float(t), float(x), float(y), source]
        for k, (t, xs, ys, source) in enumerate(result.paths)
        for x, y in zip(xs, ys, strict=True)
    )
    _atomic_write(out / "paths.csv", _csv_text(["plan", "t", "x", "y", "source"], path_rows))
    lines = "".join(f"{t:9.3f}  {c:8s} {m}\n" for t, c, m in result.events)
    _atomic_write(out / "events.log", lines)
    names = ["result.json", "trajectory.csv", "tracks.csv", "paths.csv", "events.log"]
    if result.scans:
        tmp = out / "scans.tmp.npz"
        np.savez_compressed(
            tmp,
            t=np.array([row[0] for row in result.scans]),
            ranges=np.array([row[1] for row in result.scans]),
            labels=np.array([row[2] for row in result.scans]),
            angles=result.scan_angles,
        )
        os.replace(tmp, out / "scans.npz")
        names.append("scans.npz")
    source = Path(result.scenario_source) if result.scenario_source else None
    if source is not None and source.is_file():
        _atomic_write(out / "scenario.yaml", source.read_text(encoding="utf-8"))
        names.append("scenario.yaml")
    return {name: out / name for name in names}
