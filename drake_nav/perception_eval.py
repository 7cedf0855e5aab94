"""Perception accuracy against ground truth: run a scenario open loop, score every scan.

``record_perception`` drives the robot with a constant command and snapshots, after each scan,
the truth (beam labels, pedestrian states), the clusterer's beam classes and map, and the
tracker's tracks. ``score_perception`` turns that into the figures of the perception issue:
pedestrian-beam recall while people move, static-beam precision, ghost cells in the map, track
position and velocity RMSE and the Mahalanobis coverage of the 68% and 95% ellipses.
"""

import dataclasses as dc
import time

import numpy as np
from pydrake.systems.analysis import Simulator

from drake_nav import schedule
from drake_nav.messages import StaticMap, Tracks
from drake_nav.open_loop import build_open_loop_diagram
from drake_nav.scenario import Scenario

__all__ = [
    "EpisodePerception",
    "PerceptionRecord",
    "PerceptionScore",
    "record_perception",
    "score_episode_dir",
    "score_perception",
]


@dc.dataclass
class PerceptionRecord:
    """Per-scan snapshots (lists of length S, one entry per scan)."""

    times: np.ndarray  # (S,) s
    labels: list[np.ndarray]  # truth labels per beam
    classes: list[np.ndarray]  # clusterer classes per beam
    tracks: list[Tracks]
    pedestrians: np.ndarray  # (S, P, 4) true [x, y, vx, vy]
    robot: np.ndarray  # (S, 5) true [x, y, yaw, v, w]
    maps: list[StaticMap]  # the static map after each scan (every map_every-th, else None)
    radii: np.ndarray  # (P,) pedestrian radii
    perception_ms: np.ndarray  # (S,) wall time of clusterer + tracker updates, ms


def record_perception(
    scenario: Scenario,
    duration: float,
    *,
    v: float = 0.0,
    w: float = 0.0,
    seed: int = 0,
    map_every: int = 1,
) -> PerceptionRecord:
    """Simulate with perception on and snapshot every scan (after the tracker's update)."""
    built = build_open_loop_diagram(scenario, v, w, seed=seed, perception=True)
    sim = Simulator(built.diagram)
    sim.Initialize()
    root = sim.get_context()
    lidar_ctx = built.lidar.GetMyContextFromRoot(root)
    cl_ctx = built.clusterer.GetMyContextFromRoot(root)
    tr_ctx = built.tracker.GetMyContextFromRoot(root)
    ped_port = built.world.pedestrian_truth
    robot_port = built.world.robot_truth
    period = scenario.params.lidar.period
    rec = dict(times=[], labels=[], classes=[], tracks=[], peds=[], robot=[], maps=[], ms=[])
    n = int(np.floor(duration / period))
    for k in range(n + 1):
        t_scan = k * period
        # just after the lidar, before the clusterer
        sim.AdvanceTo(t_scan + 0.5 * (schedule.LIDAR + schedule.CLUSTERER))
        start = time.perf_counter()
        # just after the tracker
        sim.AdvanceTo(t_scan + 0.5 * (schedule.TRACKER + schedule.PLANNER))
        rec["ms"].append((time.perf_counter() - start) * 1e3)
        truth = built.lidar.GetOutputPort("scan_truth").Eval(lidar_ctx)
        rec["times"].append(truth.t)
        rec["labels"].append(truth.labels.copy())
        rec["classes"].append(built.clusterer.GetOutputPort("beam_classes").Eval(cl_ctx).copy())
        rec["tracks"].append(built.tracker.GetOutputPort("tracks").Eval(tr_ctx))
        rec["maps"].append(
            built.clusterer.GetOutputPort("static_map").Eval(cl_ctx)
            if k % map_every == 0
            else None
        )
        peds = ped_port.Eval(ped_port.get_system().GetMyContextFromRoot(root))
        rec["peds"].append(np.asarray(peds).reshape(-1, 4))
        rec["robot"].append(robot_port.Eval(robot_port.get_system().GetMyContextFromRoot(root)))
    return PerceptionRecord(
        times=np.array(rec["times"]),
        labels=rec["labels"],
        classes=rec["classes"],
        tracks=rec["tracks"],
        pedestrians=np.array(rec["peds"]).reshape(len(rec["times"]), -1, 4),
        robot=np.array(rec["robot"]),
        maps=rec["maps"],
        radii=np.array([p.radius for p in scenario.pedestrians]),
        perception_ms=np.array(rec["ms"]),
    )


@dc.dataclass
class PerceptionScore:
    """Accuracy figures over the scans after ``t_from``."""

    pedestrian_recall: float  # beams on moving people classified dynamic / all such beams
    static_precision: float  # beams classified static that are static / all classified static
    all_static_precision: float  # the same if every beam were called static (a baseline)
    ghost_cells: int  # largest number of ghost cells in any map snapshot
    position_rmse: float  # m, confirmed tracks vs the nearest true person
    velocity_rmse: float  # m/s
    coverage_68: float  # fraction of track-scans with position d^2 <= 2.30
    coverage_95: float  # fraction with d^2 <= 5.99
    track_scans: int  # confirmed track-scans matched to a person
    ids_per_person: list[int]  # distinct confirmed track ids matched to each person
    false_moving_scans: int  # confirmed moving track-scans farther than 1.5 m from any person


def score_perception(
    rec: PerceptionRecord,
    *,
    t_from: float = 1.0,
    moving_speed: float = 0.1,
    match_radius: float = 0.5,
    ghost_age: float = 2.0,
    static_geometry_distance=None,
    min_gap: float = 0.3,
) -> PerceptionScore:
    """Score a record against its ground truth.

    Args:
        rec: from :func:`record_perception`.
        t_from: s, scans before this are ignored (start-up).
        moving_speed: m/s, a person faster than this counts as moving (for the recall).
        match_radius: m, a confirmed track within this of a person is that person's.
        ghost_age: s; a ghost is an occupied map cell in free space (farther than 0.1 m from
            the static geometry) that no person has covered in the last ghost_age seconds.
        static_geometry_distance: callable (N, 2) -> (N,) distance to the true static
            geometry (needed for ghosts; ghosts are not counted without it).
        min_gap: m; scans from the first time a person comes closer than this (surface to
            surface) to the robot are left out: open loop, a blind scripted person may walk
            through the robot, which in an episode is a collision that ends it, not a
            perception case.
    """
    use = rec.times >= t_from
    if rec.pedestrians.shape[1]:
        gaps = (
            np.linalg.norm(rec.pedestrians[:, :, :2] - rec.robot[:, None, :2], axis=2)
            - rec.radii[None, :]
            - 0.177
        )
        contact = np.flatnonzero(np.min(gaps, axis=1) < min_gap)
        if len(contact):
            use &= rec.times < rec.times[contact[0]]
    moving_beams = dyn_hits = 0
    called_static = static_right = 0
    all_beams = all_static = 0
    for k in np.flatnonzero(use):
        labels, classes = rec.labels[k], rec.classes[k]
        speeds = np.linalg.norm(rec.pedestrians[k, :, 2:], axis=1)
        on_moving = np.zeros(len(labels), bool)
        for p in np.flatnonzero(speeds > moving_speed):
            on_moving |= labels == p + 1
        moving_beams += int(on_moving.sum())
        dyn_hits += int((classes[on_moving] == 1).sum())
        st = classes == 0
        called_static += int(st.sum())
        static_right += int((labels[st] == 0).sum())
        ret = labels >= 0
        all_beams += int(ret.sum())
        all_static += int((labels[ret] == 0).sum())
    # Tracks.
    pos_err, vel_err, d2s = [], [], []
    ids: list[set] = [set() for _ in range(rec.pedestrians.shape[1])]
    false_moving = 0
    for k in np.flatnonzero(use):
        tr = rec.tracks[k]
        people = rec.pedestrians[k]
        for i in np.flatnonzero(tr.confirmed):
            d = np.linalg.norm(people[:, :2] - tr.means[i, :2], axis=1)
            if tr.moving[i] and (len(d) == 0 or np.min(d) > 1.5):
                false_moving += 1  # a phantom: nobody near it
            if len(d) == 0:
                continue
            p = int(np.argmin(d))
            if d[p] > match_radius:
                continue
            err = tr.means[i, :2] - people[p, :2]
            pos_err.append(err @ err)
            dv = tr.means[i, 2:] - people[p, 2:]
            vel_err.append(dv @ dv)
            d2s.append(float(err @ np.linalg.solve(tr.covs[i][:2, :2], err)))
            ids[p].add(int(tr.ids[i]))
    d2s = np.array(d2s)
    ghosts = 0
    if static_geometry_distance is not None:
        for k in np.flatnonzero(use):
            m = rec.maps[k]
            if m is None:
                continue
            pts = m.occupied_points()
            if len(pts) == 0:
                continue
            free = static_geometry_distance(pts) > 0.1 + m.resolution
            recent = (rec.times <= rec.times[k]) & (rec.times >= rec.times[k] - ghost_age)
            for j in np.flatnonzero(recent):
                for p, person in enumerate(rec.pedestrians[j]):
                    near = np.linalg.norm(pts - person[:2], axis=1) <= rec.radii[p] + 0.15
                    free &= ~near
            ghosts = max(ghosts, int(free.sum()))
    return PerceptionScore(
        pedestrian_recall=dyn_hits / moving_beams if moving_beams else float("nan"),
        static_precision=static_right / called_static if called_static else float("nan"),
        all_static_precision=all_static / all_beams if all_beams else float("nan"),
        ghost_cells=ghosts,
        position_rmse=float(np.sqrt(np.mean(pos_err))) if pos_err else float("nan"),
        velocity_rmse=float(np.sqrt(np.mean(vel_err))) if vel_err else float("nan"),
        coverage_68=float(np.mean(d2s <= 2.30)) if len(d2s) else float("nan"),
        coverage_95=float(np.mean(d2s <= 5.99)) if len(d2s) else float("nan"),
        track_scans=len(d2s),
        ids_per_person=[len(s) for s in ids],
        false_moving_scans=false_moving,
    )


# ---------------------------------------------------------------------------------------------
# closed loop: an episode directory's tracks against its ground truth


@dc.dataclass
class EpisodePerception:
    """Perception of one closed-loop episode, scored against the simulator's ground truth.

    Counts are kept beside the rates so that episodes pool by summing.
    """

    moving_track_scans: int  # confirmed tracks flagged moving, summed over scans
    phantom_track_scans: int  # ... of them with no person within ``phantom_radius``
    visible_scans: int  # (person, scan) pairs: walking, in view for >= ``settle`` s
    recalled_scans: int  # ... of them with a moving track within ``match_radius``
    position_sq_errors: list  # m^2, per recalled pair (the nearest moving track)
    velocity_sq_errors: list  # (m/s)^2
    mahalanobis_d2: list  # position error d^2 under the track's position covariance
    ms_per_scan: float  # clusterer p50 + tracker p50 (ms), from result.json
    velocity_mahalanobis_d2: list = dc.field(default_factory=list)  # ... velocity's, likewise
    # visible pairs not recalled where a confirmed track not flagged moving lay within
    # match_radius: the person was tracked, the moving flag was missing
    unflagged_scans: int = 0

    @property
    def phantom_rate(self) -> float:
        n = self.moving_track_scans
        return self.phantom_track_scans / n if n else float("nan")

    @property
    def recall(self) -> float:
        n = self.visible_scans
        return self.recalled_scans / n if n else float("nan")


def _true_velocities(t: np.ndarray, xy: np.ndarray, window: float = 0.1) -> np.ndarray:
    """(T, P, 2) velocities of (T, P, 2) positions: central differences over ``window`` s."""
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
    k = max(round(window / dt / 2), 1)
    v = np.zeros_like(xy)
    if len(t) > 2 * k:
        v[k:-k] = (xy[2 * k :] - xy[: -2 * k]) / (t[2 * k :] - t[: -2 * k])[:, None, None]
        v[:k], v[-k:] = v[k], v[-k - 1]
    return v


def _at(t: np.ndarray, values: np.ndarray, ts: float) -> np.ndarray:
    """``values`` (T, ...) logged at times ``t`` (T,), linearly interpolated at ``ts`` (held at
    the ends): the truth at a scan's own time, not at the next logged step."""
    i = int(np.searchsorted(t, ts))
    if i <= 0:
        return values[0]
    if i >= len(t):
        return values[-1]
    w = (ts - t[i - 1]) / (t[i] - t[i - 1])
    return (1.0 - w) * values[i - 1] + w * values[i]


def score_episode_dir(
    run_dir,
    *,
    phantom_radius: float = 1.0,
    match_radius: float = 0.5,
    walking_speed: float = 0.2,
    view_range: float = 8.0,
    min_beams: int = 3,
    settle: float = 0.5,
) -> EpisodePerception:
    """Score an episode directory that kept its scans (``run --scans``, ``bench --scans``).

    A track-scan is a confirmed track at one scan. A moving one is a phantom where no person's
    true centre lies within ``phantom_radius``. A person is *in view* at a scan when at least
    ``min_beams`` of its beams hit them (the simulator's labels: the lidar saw them, not
    occluded) within ``view_range``; *walking* when their true speed exceeds
    ``walking_speed``. Recall counts the (person, scan) pairs where the person was walking and
    had been in view for ``settle`` s without a break, and a moving track lay within
    ``match_radius`` of them; the nearest such track gives the errors. The truth (logged at
    100 Hz) is interpolated at each scan's time: a person at 1 m/s moves up to 1 cm between
    logged steps, as much as a track's position std.

    ``unflagged_scans`` counts the pairs not recalled where a confirmed track not flagged
    moving lay within ``match_radius``: the walker was tracked, the moving flag was missing.

    Raises:
        ConfigError: no scans.npz in the directory, or a file that is not an episode's.
    """
    import json
    from pathlib import Path

    from drake_nav.plots import _columns, load_run
    from drake_nav.validation import ConfigError

    d = Path(run_dir)
    run = load_run(d)
    if not (d / "scans.npz").is_file():
        raise ConfigError(None, "RUN_DIR", str(d), "holds no scans.npz (run with --scans)")
    with np.load(d / "scans.npz") as z:
        scan_t, labels = np.asarray(z["t"]), np.asarray(z["labels"])
    tr = _columns(*run["trajectory"])
    t = tr["t"]
    n_ped = sum(1 for h in tr if h.startswith("ped") and h.endswith("_x"))
    xy = np.stack([np.column_stack([tr[f"ped{i}_x"], tr[f"ped{i}_y"]]) for i in range(n_ped)], 1)
    xy = xy if n_ped else np.zeros((len(t), 0, 2))
    vel = _true_velocities(t, xy)
    robot = np.column_stack([tr["x"], tr["y"]])
    th, tdata = run["tracks"]
    tk = _columns(th, tdata) if len(tdata) else None
    result = json.loads((d / "result.json").read_text(encoding="utf-8"))
    comp = result.get("compute_ms", {}).get("per_component", {})
    ms = sum(comp.get(k, {}).get("p50", 0.0) for k in ("clusterer", "tracker"))
    out = EpisodePerception(0, 0, 0, 0, [], [], [], float(ms))
    seen_since = np.full(n_ped, np.nan)
    for s, ts in enumerate(scan_t):
        people, v_true = _at(t, xy, ts), _at(t, vel, ts)
        speeds = np.linalg.norm(v_true, axis=1)
        hits = np.array([(labels[s] == p + 1).sum() for p in range(n_ped)])
        here = _at(t, robot, ts)
        near = np.linalg.norm(people - here, axis=1) <= view_range if n_ped else hits > 0
        visible = (hits >= min_beams) & near
        seen_since = np.where(visible, np.where(np.isnan(seen_since), ts, seen_since), np.nan)
        rows = still = np.zeros(0, int)
        if tk is not None:
            at_scan = np.abs(tk["t"] - ts) < 1e-6
            rows = np.flatnonzero(at_scan & (tk["moving"] > 0))
            still = np.flatnonzero(at_scan & (tk["moving"] <= 0))
        for r in rows:
            out.moving_track_scans += 1
            dist = np.linalg.norm(people - [tk["px"][r], tk["py"][r]], axis=1)
            if not n_ped or dist.min() > phantom_radius:
                out.phantom_track_scans += 1
        for p in range(n_ped):
            if not visible[p] or speeds[p] <= walking_speed or ts - seen_since[p] < settle:
                continue
            out.visible_scans += 1
            pos = np.column_stack([tk["px"][rows], tk["py"][rows]]) if len(rows) else None
            dist = np.linalg.norm(pos - people[p], axis=1) if len(rows) else np.full(1, np.inf)
            j = int(np.argmin(dist))
            if dist[j] > match_radius:
                if len(still):
                    gap = np.hypot(tk["px"][still] - people[p][0], tk["py"][still] - people[p][1])
                    out.unflagged_scans += int(np.any(gap <= match_radius))
                continue
            out.recalled_scans += 1
            r = rows[j]
            err = pos[j] - people[p]
            dv = np.array([tk["vx"][r], tk["vy"][r]]) - v_true[p]
            cov = np.array([[tk["c00"][r], tk["c01"][r]], [tk["c10"][r], tk["c11"][r]]])
            cov_v = np.array([[tk["c22"][r], tk["c23"][r]], [tk["c32"][r], tk["c33"][r]]])
            out.position_sq_errors.append(float(err @ err))
            out.velocity_sq_errors.append(float(dv @ dv))
            out.mahalanobis_d2.append(float(err @ np.linalg.solve(cov, err)))
            out.velocity_mahalanobis_d2.append(float(dv @ np.linalg.solve(cov_v, dv)))
    return out
