"""Parameter dataclasses of every component, with units and each default's provenance.

A scenario's ``params`` section overrides any subset of them, e.g.::

    params:
      platform: {v_max: 1.0}
      planner: {density: 10.0}

Each field's comment gives its unit and where its default comes from: ``paper`` (Chen & Liu:
Table I for the platform's speeds and the lidar, Fig. 3 for the planner's density and largest
edge, an equation or Algorithm 1 / 3), ``derived`` (from what), ``datasheet`` (the Kobuki base,
the SICK TiM561) or ``chosen`` (why). The additions beyond the paper are switches, each with the
failure it answers; ``drake_nav.profiles.PAPER`` switches them off. Each class checks its values
on construction (bounds in the field declarations, relations in ``_relations``) and raises
:class:`~drake_nav.validation.ConfigError` naming the field and value.

This module is pure Python (no pydrake), so the algorithm cores can import it.
"""

import dataclasses as dc
import math
from collections.abc import Iterator
from typing import Any, ClassVar

from drake_nav.validation import ConfigError, check_values, num

__all__ = [
    "ClustererParams",
    "DWAParams",
    "FollowerParams",
    "GVOParams",
    "LidarParams",
    "OdometryParams",
    "Params",
    "PlannerParams",
    "PlatformParams",
    "TrackerParams",
]


class _Validated:
    """Mixin: validate on construction, attributing errors to the class name."""

    def __post_init__(self) -> None:
        try:
            check_values(self)
        except ConfigError as e:
            raise ConfigError(
                None, f"{type(self).__name__}.{e.field}", e.value, e.reason
            ) from None

    def _relations(self) -> Iterator[tuple[str, Any, str]]:
        return iter(())


@dc.dataclass
class PlatformParams(_Validated):
    """The Turtlebot (Kobuki base); paper Table I for the speed limits."""

    v_max: float = num(1.6, gt=0.0)  # m/s, largest forward speed (paper: Table I)
    # m/s, most negative speed (chosen: 0, the lidar is blind over the 90 degrees behind)
    v_min: float = num(0.0, le=0.0)
    w_max: float = num(math.pi, gt=0.0)  # rad/s, largest |yaw rate| (paper: Table I)
    a_max: float = num(2.0, gt=0.0)  # m/s^2, largest |linear acceleration| (chosen)
    alpha_max: float = num(6.0, gt=0.0)  # rad/s^2, largest |angular acceleration| (chosen)
    robot_radius: float = num(0.177, gt=0.0)  # m, footprint radius (datasheet: Kobuki)
    wheel_radius: float = num(0.035, gt=0.0)  # m (datasheet: Kobuki)
    wheel_separation: float = num(0.23, gt=0.0)  # m, between the wheel contacts (datasheet)

    def _relations(self) -> Iterator[tuple[str, Any, str]]:
        if self.wheel_separation >= 2 * self.robot_radius:
            yield (
                "wheel_separation",
                self.wheel_separation,
                f"must be < 2 * robot_radius = {2 * self.robot_radius:g}",
            )


@dc.dataclass
class LidarParams(_Validated):
    """SICK TiM561 2D lidar (paper Table I)."""

    fov_deg: float = num(270.0, gt=0.0, le=360.0)  # deg, field of view ahead (paper: Table I)
    # beams over the field of view (derived: 270 / 0.33 deg + 1, Table I's resolution)
    num_beams: int = num(811, ge=2, le=10000)
    range_min: float = num(0.05, ge=0.0)  # m, nearer reads as no return (paper: Table I)
    range_max: float = num(10.0, gt=0.0)  # m, farther reads as no return (paper: Table I)
    rate_hz: float = num(15.0, gt=0.0, le=100.0)  # Hz, scan rate (paper: Table I)
    noise_std: float = num(0.02, ge=0.0)  # m, Gaussian range noise per beam (datasheet: TiM561)
    mount_height: float = num(0.30, gt=0.0)  # m, scan plane above the floor (chosen: the model)
    # (the model's lidar frame is 0.30 m up; another value raises the scan plane to it)

    @property
    def resolution_deg(self) -> float:
        """Angle between neighbouring beams (deg)."""
        return self.fov_deg / (self.num_beams - 1)

    @property
    def period(self) -> float:
        """Scan period (s)."""
        return 1.0 / self.rate_hz

    def _relations(self) -> Iterator[tuple[str, Any, str]]:
        if self.range_min >= self.range_max:
            yield ("range_min", self.range_min, f"must be < range_max = {self.range_max:g}")


@dc.dataclass
class OdometryParams(_Validated):
    """Pose estimate published to navigation; noise and drift default to off (chosen: the
    paper's robot was localised by motion capture)."""

    rate_hz: float = num(15.0, gt=0.0, le=100.0)  # Hz, publication rate
    position_noise_std: float = num(0.0, ge=0.0)  # m, white noise on x and y
    yaw_noise_std: float = num(0.0, ge=0.0)  # rad, white noise on yaw
    velocity_noise_std: float = num(0.0, ge=0.0)  # m/s and rad/s, white noise on [v, w]
    position_drift: float = num(0.0, ge=0.0)  # m per m travelled, random-walk drift of x, y
    yaw_drift: float = num(0.0, ge=0.0)  # rad per rad turned, random-walk drift of yaw


@dc.dataclass
class ClustererParams(_Validated):
    """DBSCAN clustering of the scan and the static occupancy map (paper Sec. III-A).

    The paper names DBSCAN and gives no values: every default here is chosen."""

    eps: float = num(0.2, gt=0.0)  # m, DBSCAN neighbourhood radius
    min_samples: int = num(3, ge=1)  # points in a neighbourhood for a core point
    max_person_extent: float = num(0.8, gt=0.0)  # m, larger clusters are never people
    cluster_range: float = num(10.0, gt=0.0)  # m, returns farther than this are static only
    track_gate: float = num(0.6, gt=0.0)  # m, returns this near a moving track are dynamic
    claim_margin: float = num(0.15, ge=0.0)  # m, returns within person_radius + this of a
    # recent track's predicted centre stay that track's, even on mapped cells
    settle_time: float = num(1.0, ge=0.0)  # s a person-sized track stands still before mapping
    person_radius: float = num(0.3, gt=0.0)  # m, prior on a person's radius (circle fit)
    person_radius_std: float = num(0.05, gt=0.0)  # m, its standard deviation
    center_floor_std: float = num(0.005, ge=0.0)  # m, floor on a fitted centre's std per axis
    map_resolution: float = num(0.05, ge=0.01, le=1.0)  # m, occupancy grid cell size
    map_margin: float = num(1.0, ge=0.0)  # m, the grid covers the world bounds plus this
    clear_range: float = num(10.0, gt=0.0)  # m, free space is cleared this far along a beam
    log_odds_hit: float = num(0.85, gt=0.0)  # log-odds added to a cell hit by a static return
    log_odds_miss: float = num(0.4, gt=0.0)  # log-odds removed from a cell a beam passes
    log_odds_occupied: float = num(0.5, gt=0.0)  # above this a cell is occupied (the planner)
    log_odds_explained: float = num(2.0, gt=0.0)  # above this a cell explains a return as static
    log_odds_max: float = num(3.5, gt=0.0)  # log-odds clamp (keeps the map able to clear)
    # a cluster stood on floor seen free when free_share of its returns fell on cells with
    # log-odds <= -free_log_odds (chosen: 1.0 = three beams through a cell at log_odds_miss
    # 0.4; 0.6 = more than a static surface's range noise spills into the free cell in front):
    # the tracker's evidence of motion (TrackerParams.free_space_evidence)
    free_log_odds: float = num(1.0, gt=0.0)
    free_share: float = num(0.6, gt=0.0, le=1.0)
    # a cluster counts as standing on floor seen free (and its track as having vacated its
    # marks, tracker.vacated_evidence) only if its returns cover at least this share of the
    # beams a person of person_radius subtends at its range (None: any number of returns): the
    # phantoms' evidence came from clusters of 3-4 returns (median) on static structure, a
    # walker's from 14 or more. Chosen 0.2 on development rooms; with vacated_evidence,
    # measured on never-seen ones: phantoms 6.9% -> 2.9%, recall 88.8% -> 92.8%
    # (docs/perception.md)
    free_min_view: float | None = num(0.2, gt=0.0, le=1.0)
    # the pose estimate's white noise (odometry position and yaw std) is added to each fitted
    # centre's covariance (False: the fit's own only): with a noisy pose the walls "walked"
    # and the 95% ellipse held 29% of the true positions (stress_odometry_noise)
    pose_uncertainty: bool = True
    # a beam with no return (inf) clears free space only up to the nearest return among its
    # neighbours within clearing_window beams (clear_range where they read nothing either),
    # one cell short; NaN and zero readings clear nothing (False: every beam without a return
    # clears clear_range): a faulty inf cleared the floor behind a wall, and wall fragments
    # read as walkers on floor seen free (stress_invalid_beams)
    bounded_clearing: bool = True
    clearing_window: int = num(3, ge=1, le=50)  # beams either side

    def _relations(self) -> Iterator[tuple[str, Any, str]]:
        if self.log_odds_occupied >= self.log_odds_max:
            yield (
                "log_odds_occupied",
                self.log_odds_occupied,
                f"must be < log_odds_max = {self.log_odds_max:g}",
            )
        if self.log_odds_explained > self.log_odds_max:
            yield (
                "log_odds_explained",
                self.log_odds_explained,
                f"must be <= log_odds_max = {self.log_odds_max:g}",
            )


@dc.dataclass
class TrackerParams(_Validated):
    """Constant-velocity Kalman tracker of people, state [px, py, vx, vy].

    The paper's Kalman filter gives no values: the noise and gates are chosen (the gates are
    chi-square quantiles for 2 dof: 13.8 = 99.9%, 9.21 = 99%); below them, its additions."""

    accel_noise_std: float = num(0.9, gt=0.0)  # m/s^2, white-acceleration process noise
    initial_velocity_std: float = num(1.0, gt=0.0)  # m/s, prior on a new track's velocity
    gate_chi2: float = num(13.8, gt=0.0)  # Mahalanobis d^2 gate (99.9% for 2 dof)
    maneuver_chi2: float = num(9.21, gt=0.0)  # innovation d^2 above this: a maneuver (99%)
    maneuver_scale: float = num(20.0, ge=1.0)  # acceleration noise x this for a maneuver step
    # additions to the paper's Kalman filter (each off in the paper profile). A maneuver step:
    # an innovation above maneuver_chi2 re-predicts with a velocity jump (False: the plain
    # filter): a person who set off from standing was read at twice their speed, then deleted
    maneuver: bool = False
    # tracks and clusters left over after gating are paired within the distance a person can
    # cover since the track's update (False: a new tentative track): a standing person who set
    # off at a run lost their confirmed track and was unseen while a new one confirmed
    reacquire: bool = True
    # a confirmed track out of the lidar's view (its blind sector, beyond its range) coasts
    # without counting misses until its position std exceeds unseen_max_std (False: missed as
    # any other, deleted after max_misses): a walker approaching from behind the robot was
    # deleted after 1 s unseen, and the robot moved off into them
    coast_unseen: bool = False
    unseen_max_std: float = num(1.0, gt=0.0)  # m, an unseen track's position std limit (chosen)
    # a track is flagged moving only after motion_evidence of its measurements stood where
    # the map had seen free floor (False: a significant speed suffices): on cluttered rooms
    # 65% of moving track-scans were phantoms on newly revealed block corners and edges
    free_space_evidence: bool = True
    # for a track going away along the line of sight, a scan whose beams cross cells its
    # returns marked counts as evidence too (False: floor seen free only): a walker going
    # straight away from the robot steps where their own body hid the floor, stayed
    # `standing`, was mapped across a narrow corridor, and the robot stood behind them for the
    # rest of the episode. On with clusterer.free_min_view, which keeps the clutter it let
    # through alone (phantoms 16.6% -> 30.2%) out: measured together, docs/perception.md
    vacated_evidence: bool = True
    # a confirmed track hidden behind something nearer (every beam across it returns short of
    # it) coasts without counting misses until its position std exceeds unseen_max_std (False:
    # missed, deleted after max_misses): a walker behind a block lost its track within 1 s
    # and came back as a new, not yet moving, one. Off: on the development rooms it kept
    # phantoms alive (moving track-scans with no person near: 23.5% -> 34.2%) and did not
    # raise the recall (92.8% -> 92.9%); see docs/perception.md
    coast_occluded: bool = False
    motion_evidence: int = num(2, ge=1)  # measurements on seen-free floor (chosen)
    # s: with free_space_evidence, a track starts and stays moving only while its last
    # measurement on seen-free floor is at most this old (None: evidence once is enough):
    # tracks that slid onto static structure kept the flag for seconds after their last
    # evidence (phantoms 1.6-2.6 s median since it, walkers 0); chosen 1.0 on development
    # rooms, measured on never-seen ones (docs/perception.md)
    evidence_window: float | None = num(1.0, gt=0.0)
    confirm_hits: int = num(3, ge=1)  # hits before a track is confirmed
    max_misses: int = num(15, ge=1)  # consecutive misses before deletion (1 s at 15 Hz)
    tentative_max_misses: int = num(2, ge=1)  # misses before an unconfirmed track is deleted
    moving_speed: float = num(0.25, gt=0.0)  # m/s, speed a track must show to be `moving`
    moving_chi2: float = num(13.8, gt=0.0)  # v^T P_v^-1 v above this: a significant speed (99.9%)
    max_speed: float = num(2.5, gt=0.0)  # m/s, a track significantly faster is no person: deleted
    max_tracks: int = num(
        32, ge=1, le=1000
    )  # cap on simultaneous tracks (oldest tentative dropped)
    radius_floor_std: float = num(0.01, gt=0.0)  # m, floor on a track's radius uncertainty


@dc.dataclass
class PlannerParams(_Validated):
    """Informed RRT* (paper Algorithm 1, Fig. 3)."""

    density: float = num(8.0, gt=0.0)  # nodes/m^2 in the informed ellipse (paper: Fig. 3)
    # nodes/m^2 of the first pass (chosen: the paper's "much smaller" than density)
    first_density: float = num(1.0, gt=0.0)
    max_edge: float = num(0.6, gt=0.0)  # m, largest distance between two nodes (paper: Fig. 3)
    goal_bias: float = num(0.1, ge=0.0, lt=1.0)  # first-pass samples at the goal (chosen)
    # m, dis_th = robot_radius + this (chosen: the grid's 5 cm cells and a little room)
    clearance_margin: float = num(0.1, ge=0.0)
    # deg, angle_th: largest turn between edges (chosen: the paper names the check, no value)
    angle_th_deg: float = num(60.0, gt=0.0, le=180.0)
    max_nodes: int = num(20000, ge=10, le=200000)  # cap on any pass's nodes (chosen: memory)
    path_spacing: float = num(0.05, ge=0.005, le=1.0)  # m, resampled spline spacing (chosen)
    # Beyond the paper, each with the failure it answers (off, 1: Algorithm 1 as written; see
    # docs/planner.md). informed passes, each a tree of its own in the informed set of the
    # best path so far: one pass at the Fig. 3 density leaves the tree short of the best
    # corridor in clutter
    informed_rounds: int = num(4, ge=1, le=20)
    # the informed set cut to where a geodesic (Dijkstra) lower bound admits a path shorter
    # than c_best: the ellipse alone spends samples behind walls no short path passes
    geodesic_informed: bool = True
    # the informed set grows over each pass from the geodesic bound's shortest corridor to
    # c_best: a tree spread over the whole set rarely threads the shortest corridor's gaps
    geodesic_levels: bool = True
    # c_best follows the tree's own path to the goal as it improves (Gammell et al.'s
    # informed RRT*): measured, no shorter paths (off; see docs/planner.md)
    shrink_informed: bool = False
    # where no node can turn toward the sample, the new node is turned to within 0.9 angle_th
    # of its nearest node's heading (the paper moves it in distance only): a robot facing
    # away from its goal (a replan after a dodge) otherwise wastes most samples on nodes the
    # turn check refuses
    steer_turn: bool = True
    # the node extended is the nearest from which the sample lies within 0.9 angle_th of its
    # heading: RRT*'s rewiring straightens the tree into rays, and extending the Euclidean
    # nearest node, which may point away, puts the new node where the sample did not ask
    reachable_nearest: bool = True
    # samples one plan (in closed loop one replan, over all its searches) may draw: its
    # informed rounds, and a first pass that has found no path, stop there, so a replan
    # returns its best path within a bounded time; a count, so a seed still fixes the plan
    sample_budget: int = num(6000, ge=100, le=10_000_000)
    # the shortest grid routes (Dijkstra) as candidate paths (for comparison only: the path
    # then no longer comes from the RRT*)
    grid_route: bool = False
    # Replanning (beyond the paper, which plans once; shared by both profiles: the map is
    # built by the lidar as the robot goes). m, replan when the robot strays this far (chosen)
    replan_deviation: float = num(0.5, gt=0.0)
    stall_time: float = num(3.0, gt=0.0)  # s, replan when it has not moved 0.1 m (chosen)
    # m of path ahead within which coming nearer the map than half clearance_margin replans
    # ("blocked"); farther on only a path into a mapped obstacle (clearance below the robot
    # radius) does (None: the whole path ahead; off until measured, see docs/planner.md): the
    # far map grows a cell at a time, and the planner replanned at every scan for each cell
    blocked_lookahead: float | None = num(None, gt=0.0)
    # a path is not blocked for coming as near the map as the robot already stands (less half a
    # cell; False, as in the paper profile: the limit holds from the robot's own place on; on
    # by default, measured, see docs/planner.md): a robot standing nearer a wall than the limit
    # replanned "blocked" at every scan, since every path from there starts that near
    blocked_own_clearance: bool = True
    # m, extra clearance the path keeps from cells a standing person marked (addition, 0 in the
    # paper profile: people who stand may walk off, and a path brushing one was walked into;
    # dropped where no path keeps it)
    standing_berth: float = num(1.0, ge=0.0, le=5.0)
    # m, where the standing berth is not kept, the plan still keeps this much farther from cells
    # a standing person marked, less where the robot already stands nearer (None: off; measured,
    # no benefit outside its interval, see docs/planner.md): the GVO keeps a person's reach from
    # them, more than the planner's clearance from a wall, and a path at the planner's
    # clearance from a standing person was one it could not follow
    standing_floor: float | None = num(None, gt=0.0, le=5.0)
    # where standing people take the goal, the path leads to the safe point nearest it within
    # the goal tolerance, or, where none is, to the nearest that keeps the berth, to wait
    # until the goal clears (False: the plan fails, goal_in_obstacle; off: measured, no benefit,
    # docs/planner.md): with a walker standing by the goal the robot drifted off and waited
    standing_goal: bool = False
    # m, how much farther than dis_th such a pose near the goal keeps from the people's cells
    # (chosen: a body gap of 0.30 m; the GVO, person_margin 0.25 m, held the robot 0.31-0.33
    # m from a walker standing by the goal)
    goal_person_gap: float = num(0.2, ge=0.0)
    # m of path ahead within which a slower walker going the robot's way is planned round: the
    # path keeps dis_th + overtake_berth from the ground they cover while the robot passes;
    # where the passage is too narrow no such path exists and the robot trails (None: off, the
    # GVO keeps the robot behind them; measured, docs/gvo.md): behind a walker at 0.6 m/s the
    # robot trailed a 4 m corridor
    overtake_lookahead: float | None = num(None, gt=0.0)
    # m beyond dis_th from the walker's ground (chosen: the GVO's person_margin, 0.25 m, and a
    # little)
    overtake_berth: float = num(0.3, ge=0.0)
    # rad/s the robot turns in place at, to weigh a path that leaves the start beyond the turn
    # limit of its heading (turning in place first) against the one within it: the one of
    # shorter length / cruise speed + initial turn / this rate is taken (None: off, a turn in
    # place only where no path leaves within the limit; see docs/planner.md): a robot that had
    # dodged to face away from its way looped round 2 m to get back to it
    start_turn_rate: float | None = num(None, gt=0.0)
    # the berth is kept only by a path at most this many times as long as the path without it
    # (else the plan is made without it: a berth where it costs a detour, not a maze's way round)
    berth_detour: float = num(1.1, ge=1.0)
    # the berth-keeping search's share of a replan's sample_budget (the plain search, which
    # follows where it finds no short path, has what is left, at least a quarter)
    berth_share: float = num(0.5, gt=0.0, le=1.0)
    seed: int = num(0, ge=0)  # offset added to the episode seed for the planner's draws

    #: The switches of the additions to Algorithm 1 and their values in the paper's planner.
    PAPER_SWITCHES: ClassVar[dict] = {
        "informed_rounds": 1,
        "geodesic_informed": False,
        "geodesic_levels": False,
        "shrink_informed": False,
        "steer_turn": False,
        "reachable_nearest": False,
        "grid_route": False,
    }

    def as_paper(self) -> "PlannerParams":
        """These parameters with every addition to Algorithm 1 switched off (the paper's
        planner: one first pass, one informed pass in the ellipse, steering in distance)."""
        return dc.replace(self, **self.PAPER_SWITCHES)

    def _relations(self) -> Iterator[tuple[str, Any, str]]:
        if self.first_density > self.density:
            yield ("first_density", self.first_density, f"must be <= density = {self.density:g}")


@dc.dataclass
class FollowerParams(_Validated):
    """Klancar path follower (paper eq. 2-6)."""

    # damping of the gains k1 = k3 = 2 xi sqrt(w_r^2 + g v_r^2) (paper: eq. 4-6; chosen: 0.7)
    xi: float = num(0.7, gt=0.0)
    # 1/m^2, gain k2 = g |v_r| (paper: eq. 4-6, "with large g values the robot will move in a
    # zigzag"; chosen: 5)
    g: float = num(5.0, gt=0.0)
    v_cruise: float = num(0.8, gt=0.0)  # m/s, reference speed on a straight path (chosen)
    # m, reference taken this far ahead of the closest point (paper: "looking several steps
    # forward"; chosen: 0.3)
    lookahead: float = num(0.3, ge=0.0)


@dc.dataclass
class GVOParams(_Validated):
    """Generalized velocity obstacles (paper Algorithm 3, eq. 7-8).

    Thresholds left at ``None`` are derived from the platform's limits (see the GVO module).
    Provenance in each comment: ``paper`` (Algorithm 3, an equation), ``derived`` (from what)
    or ``chosen`` (why). Below the line, each addition to Algorithm 3: its switch, its default
    and the failure it answers (``drake_nav.profiles.PAPER`` switches them all off; their
    ablation is in docs/gvo.md).
    """

    n_actions: int = num(500, ge=2, le=20000)  # sampled (v, w) actions (chosen: n unstated)
    dt: float = num(0.1, ge=0.01, le=1.0)  # s, step of the predicted arcs (paper: delta t)
    t_s_th: float | None = num(None, gt=0.0)  # s, static look-ahead (derived: 1.5 v_max/a_max)
    t_d_th: float | None = num(None, gt=0.0)  # s, people look-ahead (derived: t_s_th + 1.5 s)
    t_c_th: float | None = num(None, gt=0.0)  # s, stop below (derived: 0.5 v_max / a_max)
    dis_sta: float | None = num(None, gt=0.0)  # m, static range (derived: v_max t_s_th + r)
    p_th: float = num(0.1, gt=0.0, lt=1.0)  # normalised person PDF threshold (chosen: 2.15 sd)
    # m, added to the robot radius for static points (chosen: the distance grid's cells; the
    # paper compares D_s with the radius alone)
    static_margin: float = num(0.05, ge=0.0)
    # m, kept between robot and person surfaces (addition, 0 in the paper profile: the
    # paper's f_d reaches contact 2.15 sd from the predicted line; 0.25 m is chosen as a
    # personal distance)
    person_margin: float = num(0.25, ge=0.0)
    w_v: float = num(1.0, gt=0.0)  # weight of v in the 2-norm to u* (paper: the 2-norm)
    # weight of w in the 2-norm to u* (chosen: w is cheaper; 1.0 in the paper profile, whose
    # choice is the plain 2-norm)
    w_w: float = num(0.3, gt=0.0)
    # Sigma(t) with the cross-covariance (False: the paper's Sigma_p + t^2 Sigma_v)
    full_propagation: bool = False
    # ---- additions to Algorithm 3 (each off in the paper profile) ----
    # s: sample only the actions the acceleration limits reach in this time from the current
    # velocity (None: the whole (v, w) box, as the paper): arcs the base could not reach were
    # chosen, the motion that followed was not the arc checked, and it surged into a person
    acceleration_window: float | None = num(0.3, gt=0.0)
    # the clusterer's mapped cells within dis_sta join the scan's static points (False: the
    # scan alone, as the paper): a robot turning hard at speed hit a block in the lidar's
    # blind sector behind it
    static_map: bool = False
    # m/s, the fastest escape out of the static margin when already inside it, and turns in
    # place away from one-sided obstacles (None: no escape, as the paper): a robot that range
    # noise or newly mapped cells put inside the margin stopped there for good
    escape_speed: float | None = num(0.1, gt=0.0)
    # where every action is already inside a person's reach at its first step, the actions
    # whose arc never comes closer to that person's predicted centre are not violations for
    # that person (False: every action violates, and the robot stops): a person who stood
    # still against the robot held it for the rest of the episode (square_crossing)
    person_escape: bool = True
    # where the accepted action nearest u* stands beside an obstacle ahead on one side while
    # u* moves on, the nearest one turning away from it (False: the nearest, as the paper): at
    # a wall's end its path bends around, the robot turned slowly toward it and stood there
    turn_away: bool = False
    # toward the walkers the robot trails (ahead, walking away): each action keeps (their
    # speed + its speed) x (reaction_time + its speed / a_max) more (False: none, as the
    # paper): walkers ahead who turned back toward the robot hit it at speed
    trailing_reach: bool = False
    reaction_time: float = num(0.1, ge=0.0, le=2.0)  # s, the trailing reach's reaction (chosen)
    # where no action is safe, the longest-lasting one no faster than the robot goes now or u*
    # asks (False: any speed, as the paper): the longest-lasting arc is most often the
    # fastest, and in a crowd the robot sped up to v_max to outrun walkers it could not brake
    # for when the prediction failed (1.04 m/s into a walker)
    longest_speed_cap: bool = False
    # where no action is safe and the longest-lasting one leaves less than t_c_th to brake to
    # rest from its speed before its first violation, the one with the most such time in hand
    # (False: the longest-lasting, as the paper): that is most often the fastest arc, and it
    # drove into a walker at 0.88 m/s
    brake_aware_fallback: bool = False
    # where every action breaks a margin within t_c_th, the nearest-u* action, no faster than
    # now, that keeps the static margin and comes within 0.1 m of no person, before stopping
    # (False: stop, as the paper): a robot that had crossed a walker's line at speed was hit
    # while braking for the stop
    contact_fallback: bool = False
    # where no action keeps the margins and the people's predicted motion reaches the robot
    # standing where it is, of the actions no faster than now or u* that keep the static
    # margin and come within 0.1 m of no person, the one farthest from everyone (False: the
    # longest-lasting action or the stop, as the paper): people who did not see the robot
    # walked into it while it stood
    hit_escape: bool = False
    # while a person's reach rejects an action no faster than the larger of u*'s speed and
    # the current speed, every faster action is rejected too (False: any speed in the window,
    # as the paper): where the slower arcs crossed a walker's predicted line, the nearest
    # accepted action was faster at every decision, and the robot sped up to pass ahead of
    # a walker turning across its path and was hit at speed
    yield_speed: bool = False
    # s: an action is also admissible where, held this long and then braked to rest (at a_max
    # and alpha_max), its arc is clear (None: only the action held over the whole horizon, as
    # the paper; off: measured, one more collision above 0.1 m/s in the stress suite, see
    # docs/gvo.md): with every held arc crossing a person who comes at the robot, the nearest
    # admissible one was a turn held until the robot had looped round (a 2 m loop in front of a
    # doorway, and in scene3's gap, before going through)
    stop_after: float | None = num(None, gt=0.0)
    # stop when the tracks are older than stale_after (no scans) (False: act on the last
    # tracks, as the paper): during a lidar dropout the tracks no longer move with the people
    stale_stop: bool = True
    stale_after: float = num(0.3, gt=0.0)  # s, tracks older than this are stale (chosen)
    # s, a time headway: each action keeps headway x its speed more than person_margin from
    # every person (0: off, the default and the paper)
    headway: float = num(0.0, ge=0.0, le=5.0)
    # s, a time headway toward people who stand free (who may walk off across the path):
    # standing_headway x the action's speed more (0: off, the default and the paper)
    standing_headway: float = num(0.0, ge=0.0, le=5.0)
    # while a planned path is followed, static points beyond what the follower's cruise speed
    # reaches in t_s_th are ignored (the paper: "provided with a reference path, the range of
    # static obstacles considered can be suppressed"; off by default: the faster actions
    # reach farther than the cruise speed)
    path_static_range: bool = True
    # with path_static_range, the static range still reaches as far as the fastest sampled
    # action goes in t_s_th (False: the cruise speed's reach for every action, as the paper):
    # dodging fast people faster than the cruise speed, the robot hit walls beyond that reach
    # (off: measured on fresh seeds, as many collisions above 0.1 m/s; docs/gvo.md)
    static_range_reach: bool = False

    def _relations(self) -> Iterator[tuple[str, Any, str]]:
        if self.t_c_th is not None and self.t_d_th is not None and self.t_c_th >= self.t_d_th:
            yield ("t_c_th", self.t_c_th, f"must be < t_d_th = {self.t_d_th:g}")


@dc.dataclass
class DWAParams(_Validated):
    """Dynamic window approach (Fox, Burgard, Thrun 1997), a comparison method beyond the
    paper: its objective's terms (heading, clearance, velocity); the weights are chosen."""

    heading_weight: float = num(0.8, ge=0.0)  # weight of the heading-to-goal score
    clearance_weight: float = num(0.2, ge=0.0)  # weight of the clearance score
    velocity_weight: float = num(0.1, ge=0.0)  # weight of the forward-speed score
    predict_time: float = num(2.0, gt=0.0)  # s, horizon of each simulated arc
    dt: float = num(0.1, ge=0.01, le=1.0)  # s, step of the simulated arcs
    n_v: int = num(11, ge=2, le=200)  # samples of v in the window
    n_w: int = num(21, ge=2, le=200)  # samples of w in the window
    clearance_cap: float = num(2.0, gt=0.0)  # m, clearance beyond this scores the same
    stale_after: float = num(0.3, gt=0.0)  # s, tracks older than this (no scans): stop


@dc.dataclass
class Params:
    """All component parameters; a scenario's ``params`` section overrides any subset."""

    platform: PlatformParams = dc.field(default_factory=PlatformParams)
    lidar: LidarParams = dc.field(default_factory=LidarParams)
    odometry: OdometryParams = dc.field(default_factory=OdometryParams)
    clusterer: ClustererParams = dc.field(default_factory=ClustererParams)
    tracker: TrackerParams = dc.field(default_factory=TrackerParams)
    planner: PlannerParams = dc.field(default_factory=PlannerParams)
    follower: FollowerParams = dc.field(default_factory=FollowerParams)
    gvo: GVOParams = dc.field(default_factory=GVOParams)
    dwa: DWAParams = dc.field(default_factory=DWAParams)

    def _relations(self) -> Iterator[tuple[str, Any, str]]:
        v_max = self.platform.v_max
        if self.follower.v_cruise > v_max:
            yield (
                "follower.v_cruise",
                self.follower.v_cruise,
                f"must be <= platform.v_max = {v_max:g}",
            )
        if self.dwa.predict_time < self.dwa.dt:
            yield (
                "dwa.predict_time",
                self.dwa.predict_time,
                f"must be >= dwa.dt = {self.dwa.dt:g}",
            )
        for key in ("t_s_th", "t_d_th"):
            value = getattr(self.gvo, key)
            if value is not None and value < self.gvo.dt:
                yield (f"gvo.{key}", value, f"must be >= gvo.dt = {self.gvo.dt:g}")
        if self.tracker.tentative_max_misses > self.tracker.max_misses:
            yield (
                "tracker.tentative_max_misses",
                self.tracker.tentative_max_misses,
                f"must be <= tracker.max_misses = {self.tracker.max_misses}",
            )
        if self.planner.path_spacing >= self.planner.max_edge:
            yield (
                "planner.path_spacing",
                self.planner.path_spacing,
                f"must be < planner.max_edge = {self.planner.max_edge:g}",
            )
