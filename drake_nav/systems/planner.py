"""RRTStarPlanner: the paper's path generator as a Drake system."""

import dataclasses as dc
import functools
import time
from collections.abc import Callable

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import Context, LeafSystem, State

from drake_nav import schedule
from drake_nav.algorithms.clearance import ClearanceMap, occupancy_clearance
from drake_nav.algorithms.goal_pose import nearest_safe_point
from drake_nav.algorithms.gvo_people import ATTACHED_GAP
from drake_nav.algorithms.overtake import swept_cells, walker_to_pass
from drake_nav.algorithms.rrt_problem import length_bound, start_turn, travel_time
from drake_nav.algorithms.rrt_star import plan_path
from drake_nav.messages import Immutable, Path, StaticMap, Tracks
from drake_nav.params import PlannerParams
from drake_nav.seeding import rng_for

__all__ = ["PlannerStats", "RRTStarPlanner", "path_from_plan"]


#: m the robot must move for the stall clock (PlannerParams.stall_time) to restart.
STALL_DISTANCE = 0.1

#: s before a pass round the same walker is planned again (overtake_lookahead).
PASS_RETRY = 2.0

#: s, the longest a pass is planned for (the walker's ground over at most this long).
PASS_HORIZON = 15.0


@dc.dataclass(frozen=True)
class PlannerStats(Immutable):
    """Bookkeeping of the planner (its compute time is reported apart from the control cycle).

    Attributes:
        plans: number of plans made.
        last_ms: wall time of the last plan (ms); reporting only, never used for decisions.
        times_ms: wall time of every plan (ms).
        reasons: why each plan was made ("first", "goal", "blocked", "berth", "strayed",
            "stalled", "retry", "goal_clear": the goal a standing person took is free again,
            "overtake": round a slower walker ahead).
        goal: the goal the current path leads to.
        berths: per plan, whether its path keeps ``standing_berth`` from the cells standing
            people marked (False: no path did, and it was planned without the berth).
        floors: per plan, whether a path planned without the berth keeps ``standing_floor``
            from those cells (less where the robot stood nearer; False: off, or none did).
        turns: per plan, whether its path starts with a turn in place (no path left within
            the turn limit of the robot's heading, or, with ``start_turn_rate``, the turn
            was quicker).
        quick_turns: per plan, whether it turns in place because that was quicker than the
            path within the turn limit (``start_turn_rate``).
        sources: per plan, where its path came from (messages.PATH_SOURCES; "" for a plan
            that failed).
        lengths: per plan, its path's length (m; 0 for a plan that failed).
        targets: per plan, where its path leads (messages.PATH_TARGETS).
    """

    plans: int = 0
    last_ms: float = 0.0
    times_ms: tuple = ()
    reasons: tuple = ()
    goal: tuple = ()
    berths: tuple = ()
    turns: tuple = ()
    sources: tuple = ()
    lengths: tuple = ()
    targets: tuple = ()
    quick_turns: tuple = ()
    floors: tuple = ()


def path_from_plan(result, t: float, target: str = "goal", goal=None) -> Path:
    """The Path message of a PlanResult (``target`` and ``goal``: see :class:`Path`)."""
    if result.status != "ok":
        return Path.failed(result.status, result.reason, t)
    s = result.smooth
    return Path(
        s["x"],
        s["y"],
        s["theta"],
        s["curvature"],
        s["s"],
        status="ok",
        t=t,
        source=result.source,
        target=target,
        goal=None if target == "goal" else goal,
    )


def _distance_to_path(path: Path, p: np.ndarray) -> float:
    xy = np.column_stack([path.x, path.y])
    a, b = xy[:-1], xy[1:]
    ab = b - a
    t = np.clip(np.sum((p - a) * ab, axis=1) / np.maximum(np.sum(ab * ab, axis=1), 1e-12), 0, 1)
    return float(np.min(np.linalg.norm(a + t[:, None] * ab - p, axis=1)))


def _plan_length(result) -> float:
    """m, the length of an ok plan's smoothed path."""
    return float(result.smooth["s"][-1])


class RRTStarPlanner(LeafSystem):
    """Plans a smooth path from the robot to the goal on the static map (paper Algorithm 1).

    Periodic at the scan rate (offset ``schedule.PLANNER`` after the scan). It plans once the first
    static map exists, and replans when the goal changes, when newly mapped static cells come
    within the robot radius + half the clearance margin of the path ahead (with
    ``blocked_lookahead`` set, within that many metres of it, and farther on only cells within
    the robot radius: the far map still grows scan by scan), when the robot strays more than
    ``replan_deviation`` from the path, or (after a failure) when the map has changed. Each
    plan draws from ``rng_for(seed, "planner", plan number)``.

    Beyond the paper: cells that a person standing free marked (the map's ``owners``, less
    those within ATTACHED_GAP of a fixed cell) are kept ``standing_berth`` farther away than
    fixed obstacles, since a person who stands may walk off across the path (the farther the
    path passes, the longer the robot has to see the first step). The berth is kept only
    where it costs little: a berth path more than ``berth_detour`` times the length of the
    plan without it (same draws) gives way to that plan; where the berth map's
    :func:`length_bound` already exceeds ``berth_detour`` times the plain plan's length, the
    berth search is not made (the same decision). A path that keeps the berth is
    checked against it too (a person mapped near it makes a replan, reason ``berth``); where
    no path keeps it (start or goal inside it, a passage too narrow, or too long a detour),
    the plan is made without it, and checked without it.

    A robot that has not moved STALL_DISTANCE for ``stall_time`` seconds while it has a path
    replans from where it stands (reason ``stalled``): the path it has may be one it cannot
    take any more (e.g. the GVO stopped it short of a wall end after dodging a person, and the
    way back to the path is blocked, while it is not far enough off to count as strayed).

    Where no path leaves within the turn limit of the robot's heading (``no_path``, e.g. the
    robot stopped facing a wall), the plan is made again with the first edge free: the robot
    turns in place (the follower's speed reference is 0 while the heading error exceeds 90
    degrees), as a differential drive can; every other turn keeps the limit. With
    ``start_turn_rate`` set, a plan is also made with the first edge free where a path within
    the limit exists, and taken where it leaves beyond the limit and its
    :func:`~drake_nav.algorithms.rrt_problem.travel_time` (length at the cruise speed, the
    first turn at that rate) is the shorter: a robot facing away from its way turns rather
    than loops. With ``blocked_own_clearance``, the path ahead is blocked only where it comes
    nearer the map than the robot already stands (less half a cell), not for the start every
    path from there has.

    The searches of one replan (berth, plain, turn in place) share ``sample_budget``: the
    berth search ``berth_share`` of it (half by default), the others what is left, each at
    least a quarter; a replan's time is bounded by a count, so a seed still fixes it. Each
    plan's source (where its path came from, ``messages.PATH_SOURCES``) rides on the path and
    in the stats.

    .. pydrake_system::

        name: RRTStarPlanner
        input_ports:
        - static_map
        - robot_pose
        - goal
        - tracks
        output_ports:
        - path
        - planner_stats

    ``path``: :class:`~drake_nav.messages.Path` with status ``none`` before the first plan,
    ``ok``, ``no_path`` (with reason), ``goal_in_obstacle`` or ``start_in_obstacle``.
    ``planner_stats``: :class:`PlannerStats`.

    Args:
        params: PlannerParams (densities nodes/m^2, max_edge m, margins m, angle deg).
        robot_radius: m.
        kappa_max: 1/m, the curvature bound (w_max / v_cruise).
        period: s, the update period.
        seed: episode seed (>= 0), plus params.seed.
        offset: s.
        goal_tolerance: m, the scenario's goal tolerance (a pose within it serves a goal a
            standing person takes).
        cruise_speed: m/s, the follower's cruise speed (a walker slower than 0.8 of it along
            the path is passed, with ``overtake_lookahead``).
    """

    def __init__(
        self,
        params: PlannerParams,
        *,
        robot_radius: float,
        kappa_max: float,
        period: float,
        seed: int = 0,
        offset: float = schedule.PLANNER,
        goal_tolerance: float = 0.25,
        cruise_speed: float = 0.5,
    ):
        super().__init__()
        for name, value in (("goal_tolerance", goal_tolerance), ("cruise_speed", cruise_speed)):
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value!r}: must be a number > 0")
        self._params = params
        self._tolerance = float(goal_tolerance)
        self._cruise = float(cruise_speed)
        self._radius = robot_radius
        self._kappa = kappa_max
        self._seed = int(seed) + int(params.seed)
        empty_map = StaticMap(np.zeros(2), 1.0, np.zeros((1, 1)), t=-1.0)
        self.DeclareAbstractInputPort("static_map", AbstractValue.Make(empty_map))
        self.DeclareVectorInputPort("robot_pose", 3)
        self.DeclareVectorInputPort("goal", 2)
        # (optional: only overtake_lookahead reads the tracks)
        self.DeclareAbstractInputPort("tracks", AbstractValue.Make(Tracks.empty()))
        self._path = self.DeclareAbstractState(AbstractValue.Make(Path.failed("none", t=-1.0)))
        self._stats = self.DeclareAbstractState(AbstractValue.Make(PlannerStats()))
        self._map_t = self.DeclareAbstractState(AbstractValue.Make(-1.0))
        # (t s, x m, y m): when and where the robot last moved STALL_DISTANCE.
        self._moved = self.DeclareAbstractState(AbstractValue.Make((0.0, np.nan, np.nan)))
        # (track id, t s): the last walker a pass was planned round, and when.
        self._passed = self.DeclareAbstractState(AbstractValue.Make((-1, -np.inf)))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, offset, self._update)
        self.DeclareStateOutputPort("path", self._path)
        self.DeclareStateOutputPort("planner_stats", self._stats)

    @property
    def stall_time(self) -> float:
        """s without moving STALL_DISTANCE before a replan (PlannerParams.stall_time)."""
        return self._params.stall_time

    def _why(
        self,
        path: Path,
        stats: PlannerStats,
        clearance_ahead: Callable[[np.ndarray, bool], np.ndarray | None],
        goal_clear: Callable[[], bool],
        pose,
        goal,
        map_t,
        planned_map_t,
        still_for: float,
        resolution: float,
    ) -> str | None:
        if path.status == "none":
            return "first"
        if tuple(goal) != stats.goal:
            return "goal"
        if path.status != "ok":
            return "retry" if map_t > planned_map_t + 0.5 else None
        if path.target != "goal" and goal_clear():
            return "goal_clear"
        if _distance_to_path(path, pose[:2]) > self._params.replan_deviation:
            return "strayed"
        waiting = path.target == "wait" and (
            np.hypot(pose[0] - path.x[-1], pose[1] - path.y[-1]) <= self._tolerance
        )
        if still_for > self._params.stall_time and not waiting:
            return "stalled"
        xy = np.column_stack([path.x, path.y])
        d = np.linalg.norm(xy - pose[:2], axis=1)
        i = int(np.argmin(d))
        ahead = xy[i:]
        if not len(ahead):
            return None
        limit = self._radius + 0.5 * self._params.clearance_margin
        clear = clearance_ahead(ahead, False)
        if self._params.blocked_own_clearance:
            # Not blocked for coming as near the map as the robot already stands (less half
            # a cell): a plan from here could not leave farther (its start's threshold).
            here = float(clearance_ahead(np.asarray(pose[:2], float)[None], False)[0])
            limit = min(limit, here - 0.5 * resolution)
        lookahead = self._params.blocked_lookahead
        if lookahead is None:
            if np.min(clear) < limit:
                return "blocked"
        else:
            near = path.s[i:] - path.s[i] <= lookahead
            if np.min(clear[near]) < limit or np.min(clear) < self._radius:
                return "blocked"
        kept = stats.berths[-1] if stats.berths else True
        berth = clearance_ahead(ahead, True) if kept else None
        if berth is not None and np.min(berth) < limit:
            return "berth"
        return None

    def _update(self, context: Context, state: State) -> None:
        static_map: StaticMap = self.GetInputPort("static_map").Eval(context)
        pose = self.GetInputPort("robot_pose").Eval(context)
        goal = self.GetInputPort("goal").Eval(context)
        if static_map.t < 0 or not (np.all(np.isfinite(pose)) and np.all(np.isfinite(goal))):
            return
        path: Path = context.get_abstract_state(int(self._path)).get_value()
        stats: PlannerStats = context.get_abstract_state(int(self._stats)).get_value()
        planned_map_t = context.get_abstract_state(int(self._map_t)).get_value()
        t = context.get_time()
        moved_t = self._note_motion(context, state, pose, t)
        occupied = static_map.occupied()
        origin, resolution = static_map.origin, static_map.resolution
        berth = self._params.standing_berth
        people = functools.cache(lambda: self._standing_people(static_map))
        owned = functools.cache(
            lambda: (
                occupied & (static_map.owners >= 0)
                if static_map.owners is not None
                else np.zeros(occupied.shape, bool)
            )
        )

        def clearance_ahead(ahead: np.ndarray, with_berth: bool) -> np.ndarray | None:
            # The path ahead against the latest map, without its distance transform (built
            # only for a replan); with the berth, None where it adds nothing to the map.
            # (only clearances below the replan limit matter)
            upto = self._radius + 0.5 * self._params.clearance_margin
            if not with_berth:
                return occupancy_clearance(occupied, origin, resolution, ahead, upto=upto)
            if berth <= 0.0 or not people().any():
                return None
            return occupancy_clearance(
                occupied, origin, resolution, ahead, movable=people(), berth=berth, upto=upto
            )

        def goal_clear() -> bool:
            # No standing person takes the goal any more (a path near it, or to wait, replans).
            return not self._taken(occupied, owned(), origin, resolution, goal)

        reason = self._why(
            path,
            stats,
            clearance_ahead,
            goal_clear,
            pose,
            goal,
            static_map.t,
            planned_map_t,
            t - moved_t,
            resolution,
        )
        passing = None
        if reason is None and path.status == "ok":
            passing = self._walker_to_pass(context, path, pose, t)
            if passing is not None:
                reason = "overtake"
        if reason is None:
            return
        # Every plan restarts the stall clock (a robot that stays stuck replans every
        # stall_time, not at every scan).
        state.get_mutable_abstract_state(int(self._moved)).set_value(
            (t, float(pose[0]), float(pose[1]))
        )
        start = time.perf_counter()
        cmap = ClearanceMap.from_occupancy(occupied, origin, resolution)
        if passing is not None:
            # Round the ground the walker covers while the robot passes; no such path (too
            # narrow a passage): the path stays, and the robot trails them.
            track_id, swept = passing
            state.get_mutable_abstract_state(int(self._passed)).set_value((track_id, t))
            pass_map = ClearanceMap.from_occupancy(occupied | swept, origin, resolution)
            pass_map = pass_map.with_berth(swept, self._params.overtake_berth)
            result, kept, turned, quick, floored = self._replan(
                pose, goal, pass_map, people(), reason, stats.plans
            )
            if result.status != "ok":
                return
            target = "goal"
        else:
            target, aim = self._aim(pose, goal, cmap, occupied, owned())
            result, kept, turned, quick, floored = self._replan(
                pose, aim, cmap, people(), reason, stats.plans
            )
        ms = (time.perf_counter() - start) * 1e3
        new_path = path_from_plan(result, context.get_time(), target, goal)
        state.get_mutable_abstract_state(int(self._path)).set_value(new_path)
        state.get_mutable_abstract_state(int(self._stats)).set_value(
            PlannerStats(
                stats.plans + 1,
                ms,
                (*stats.times_ms, ms),
                (*stats.reasons, reason),
                tuple(float(g) for g in goal),
                (*stats.berths, kept),
                (*stats.turns, turned and result.status == "ok"),
                (*stats.sources, new_path.source),
                (*stats.lengths, new_path.length),
                (*stats.targets, new_path.target),
                (*stats.quick_turns, quick),
                (*stats.floors, floored and result.status == "ok"),
            )
        )
        state.get_mutable_abstract_state(int(self._map_t)).set_value(static_map.t)

    def _walker_to_pass(self, context: Context, path: Path, pose, t: float):
        """(track id, swept cells) of a slower walker ahead on the path to plan round
        (``overtake_lookahead``), or None: none, or one whose pass was tried within
        PASS_RETRY s."""
        lookahead = self._params.overtake_lookahead
        port = self.GetInputPort("tracks")
        if lookahead is None or not port.HasValue(context):
            return None
        tracks: Tracks = port.Eval(context)
        use = tracks.confirmed & tracks.moving
        if not use.any():
            return None
        means, radii, ids = tracks.means[use], tracks.radii[use], tracks.ids[use]
        xy = np.column_stack([path.x, path.y])
        k = walker_to_pass(
            xy,
            path.s,
            np.asarray(pose[:2], float),
            means,
            radii,
            lookahead=lookahead,
            reach=self._radius + self._params.clearance_margin,
            cruise=self._cruise,
        )
        if k is None:
            return None
        last_id, last_t = context.get_abstract_state(int(self._passed)).get_value()
        if int(ids[k]) == last_id and t - last_t < PASS_RETRY:
            return None
        m, r = means[k], float(radii[k])
        speed = float(np.linalg.norm(m[2:]))
        gap = float(np.linalg.norm(m[:2] - pose[:2]))
        # Long enough for the robot to come from behind them to clear ahead of them.
        clear = 2.0 * (r + self._radius + self._params.clearance_margin + 0.5)
        duration = min((gap + clear) / max(self._cruise - speed, 0.1), PASS_HORIZON)
        static_map: StaticMap = self.GetInputPort("static_map").Eval(context)
        swept = swept_cells(
            static_map.shape, static_map.origin, static_map.resolution, m[:2], m[2:], r, duration
        )
        return int(ids[k]), swept

    def _note_motion(self, context: Context, state: State, pose, t: float) -> float:
        """The last time (s) the robot had moved STALL_DISTANCE from where it was then."""
        moved_t, mx, my = context.get_abstract_state(int(self._moved)).get_value()
        if not np.hypot(pose[0] - mx, pose[1] - my) < STALL_DISTANCE:  # (nan: the first)
            moved_t = t
            state.get_mutable_abstract_state(int(self._moved)).set_value(
                (t, float(pose[0]), float(pose[1]))
            )
        return moved_t

    def _standing_people(self, static_map: StaticMap) -> np.ndarray:
        """The cells people who stand free marked (empty with the berth and the floor off). A
        path that kept the berth keeps it from those who stood at its plan, so only people
        mapped since can make a "berth" replan."""
        if self._params.standing_berth <= 0.0 and self._params.standing_floor is None:
            return np.zeros((0, 0), bool)
        # People who stand free only: a track on a block's end or against a wall is most
        # often a piece of that structure, which will not walk off.
        return static_map.free_person_occupied(ATTACHED_GAP)

    def _taken(self, occupied: np.ndarray, owned: np.ndarray, origin, resolution, goal) -> bool:
        """Whether standing people take the goal (``standing_goal``): it lies within dis_th +
        ``goal_person_gap`` of the map's cells (nearer than the GVO lets the robot come), and
        of cells a standing person's returns marked (``owned``: the map's ``owners``; a goal
        only fixed cells block is no person's, and the plan fails as before)."""
        if not self._params.standing_goal or not owned.any():
            return False
        g = np.asarray(goal, float)[None]
        reach = self._radius + self._params.clearance_margin + self._params.goal_person_gap
        if occupancy_clearance(occupied, origin, resolution, g, upto=reach)[0] >= reach:
            return False
        return bool(occupancy_clearance(owned, origin, resolution, g, upto=reach)[0] < reach)

    def _aim(self, pose, goal, cmap: ClearanceMap, occupied: np.ndarray, owned: np.ndarray):
        """(target, point): where the plan leads (messages.PATH_TARGETS). The goal, unless
        standing people take it (:meth:`_taken`): then the safe point nearest it within the
        goal tolerance (less a cell, so the robot stops inside it) that keeps
        ``goal_person_gap`` more from their cells, else the nearest keeping the standing berth
        from them, to wait there until the goal clears."""
        goal = np.asarray(goal, float)
        if not self._taken(occupied, owned, cmap.origin, cmap.resolution, goal):
            return "goal", goal
        dis_th = self._radius + self._params.clearance_margin
        gap = self._params.goal_person_gap
        near_map = cmap.with_berth(owned, gap) if gap > 0.0 else cmap
        within = self._tolerance - cmap.resolution
        near = nearest_safe_point(near_map, pose, goal, dis_th, within=within)
        if near is not None:
            return "near_goal", near
        berth = max(self._params.standing_berth, gap)
        wait = nearest_safe_point(cmap.with_berth(owned, berth), pose, goal, dis_th)
        if wait is not None:
            return "wait", wait
        return "goal", goal

    def _floor_map(self, pose, cmap: ClearanceMap, people) -> ClearanceMap:
        """The plain search's map: ``cmap`` with ``standing_floor`` kept from the cells
        standing people marked, less where the robot stands nearer them than that (down to the
        clearance it has from the map as is, so that no plan starts nearer than the plain one
        would); ``cmap`` itself where the floor is off or nothing is left of it."""
        floor = self._params.standing_floor
        if floor is None or not people.any():
            return cmap
        start = np.asarray(pose[:2], float)[None]
        dis_th = self._radius + self._params.clearance_margin
        own = min(dis_th, float(cmap.clearance(start)[0]))
        near = float(
            ClearanceMap.from_occupancy(people, cmap.origin, cmap.resolution).clearance(start)[0]
        )
        floor = min(floor, near - own)
        return cmap.with_berth(people, floor) if floor > 0.0 else cmap

    def _replan(self, pose, goal, cmap: ClearanceMap, people, reason: str, plans: int):
        """One replan: the berth-keeping search where it can pay (within ``berth_detour`` of
        the plain path), then the plain one, then one turning in place at the start; with
        ``start_turn_rate``, one turning in place where that is quicker (:func:`travel_time`).
        With ``standing_floor``, the plain searches keep the floor (:meth:`_floor_map`), and
        only where they fail is the plan made on the map as is.
        Returns (the plan, whether it keeps the berth, whether it turns in place, whether
        because that was quicker, whether it keeps the floor)."""
        berth = self._params.standing_berth
        berth_map = cmap.with_berth(people, berth) if berth > 0.0 else cmap
        plain_map = self._floor_map(pose, cmap, people)
        # After a failure, retry on the map as is (no second, berth-keeping search).
        tries = [(berth_map, False)] if berth_map is not cmap and reason != "retry" else []
        tries += [(plain_map, False), (plain_map, True)]
        if plain_map is not cmap:
            tries += [(cmap, False), (cmap, True)]

        made: dict = {}
        budget = self._params.sample_budget
        spent = 0

        def plan(grid: ClearanceMap, turned: bool):
            # The same draws for every search of this replan: each one is made once. The
            # searches share the replan's sample_budget: a berth search (a plain one may
            # follow) berth_share of it, the others what is left, each at least a quarter.
            nonlocal spent
            key = (0 if grid is berth_map else 1 if grid is plain_map else 2, turned)
            if key not in made:
                share = self._params.berth_share if grid is berth_map else 1.0
                left = max(int(share * (budget - spent)), budget // 4)
                made[key] = plan_path(
                    pose,
                    goal,
                    grid,
                    dc.replace(self._params, sample_budget=left),
                    robot_radius=self._radius,
                    kappa_max=self._kappa,
                    rng=rng_for(self._seed, "planner", plans),
                    turn_in_place=turned,
                )
                spent += made[key].samples
            return made[key]

        for grid, turned in tries:
            kept = grid is berth_map
            if kept and berth_map is not cmap:
                # The berth only where it costs little: a path that keeps it but is more than
                # berth_detour times as long as the one without it gives way to that one (no
                # path is shorter than the straight line: within detour of it, no need to ask).
                detour = self._params.berth_detour
                straight = float(np.hypot(goal[0] - pose[0], goal[1] - pose[1]))
                bound = length_bound(
                    pose, goal, berth_map, self._params, robot_radius=self._radius
                )
                if bound > detour * straight:
                    # No berth path can be within detour of the straight line, so the plain
                    # plan is made either way: first, and where no berth path can be within
                    # detour of it either, the berth search is not made (the same decision).
                    plain = plan(plain_map, False)
                    if plain.status == "ok" and bound > detour * _plan_length(plain):
                        result, kept = plain, False
                        break
                result = plan(grid, turned)
                if result.status == "ok":
                    if _plan_length(result) > detour * straight:
                        plain = plan(plain_map, False)
                        if plain.status == "ok" and (
                            _plan_length(result) > detour * _plan_length(plain)
                        ):
                            result, kept = plain, False
                    break
                continue
            result = plan(grid, turned)
            if result.status == "ok" or (grid is cmap and result.status != "no_path"):
                break  # a start or goal in a fixed obstacle: no other search helps
        floored = plain_map is not cmap and any(made.get((1, t)) is result for t in (0, 1))
        rate = self._params.start_turn_rate
        if rate is not None and result.status == "ok" and not turned:
            # A path leaving beyond the turn limit (a turn in place first), where it is
            # quicker; within the limit it is one the first search could have made.
            free = plan(berth_map if kept else plain_map, True)
            yaw, speed = float(pose[2]), self._cruise
            if (
                free.status == "ok"
                and start_turn(free.smooth, yaw) > np.deg2rad(self._params.angle_th_deg)
                and travel_time(free.smooth, yaw, speed, rate)
                < travel_time(result.smooth, yaw, speed, rate)
            ):
                return free, kept, True, True, plain_map is not cmap and not kept
        return result, kept, turned, False, floored
