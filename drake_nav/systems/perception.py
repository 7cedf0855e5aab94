"""Perception systems: LidarClusterer and KalmanTracker (thin wrappers of the cores).

Both run as periodic unrestricted updates at the scan rate, after the lidar in data-flow order
(update offsets: lidar 0, clusterer +1 ms, tracker +2 ms), so a scan is clustered and tracked
in the same instant. Their outputs are their state: the clusterer <-> tracker loop (the
clusterer reads the tracker's moving tracks) has no algebraic loop, and the clusterer sees the
tracks of the previous scan, predicted to the current scan's time.
"""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import Context, LeafSystem, State

from drake_nav import schedule
from drake_nav.algorithms.clustering import add_pose_uncertainty, process_scan
from drake_nav.algorithms.occupancy import MapGrid
from drake_nav.algorithms.tracking import TrackState, tracker_step
from drake_nav.messages import Clusters, LidarScan, StaticMap, Tracks
from drake_nav.params import ClustererParams, TrackerParams

__all__ = [
    "KalmanTracker",
    "LidarClusterer",
    "clusterer_track_inputs",
    "tracks_message",
]


def tracks_message(state: TrackState, params: TrackerParams) -> Tracks:
    return Tracks(
        ids=state.ids,
        means=state.x,
        covs=state.P,
        ages=state.ages,
        hits=state.hits,
        misses=state.misses,
        moving=state.moving,
        confirmed=state.confirmed(params),
        radii=state.radius,
        t=state.t,
    )


def clusterer_track_inputs(
    tracks: Tracks, scan_t: float, params: ClustererParams, radius_var: float
):
    """What the clusterer uses of the tracker's last tracks, predicted to the scan's time.

    The tracks considered are the recently updated ones and the confirmed ones coasting
    through an occlusion (whose returns, when the person reappears beside an obstacle, must
    stay theirs). Returns their predicted positions (T, 2), moving (confirmed and moving),
    settled (standing for settle_time), radius estimates with variance (T, 2), claim radii
    (person radius + claim_margin + 2 sigma of the position) and the track ids (T,).
    """
    recent = (tracks.misses <= 1) | tracks.confirmed
    dt = max(scan_t - tracks.t, 0.0)
    xy = tracks.means[recent, :2] + dt * tracks.means[recent, 2:]
    moving = (tracks.moving & tracks.confirmed)[recent]
    settled = (~tracks.moving & (tracks.ages >= params.settle_time))[recent]
    radius = np.column_stack([tracks.radii, np.full(len(tracks), radius_var)])[recent]
    sigma = np.sqrt(np.trace(tracks.covs[recent][:, :2, :2], axis1=1, axis2=2))
    claim = params.person_radius + params.claim_margin + 2.0 * sigma
    return xy, moving, settled, radius, claim, tracks.ids[recent]


class LidarClusterer(LeafSystem):
    """Splits each scan into static and dynamic returns, clusters people, maps the static world.

    Per scan (see :mod:`drake_nav.algorithms.clustering`): world points from ``scan`` and
    ``robot_pose``; returns near a confirmed moving track (predicted to the scan's time) are
    dynamic candidates; other returns on confidently occupied map cells are static; DBSCAN on
    the rest; person-sized clusters go to the tracker with fitted centres; a cluster is dynamic
    when a moving track claims it; every beam clears free space in the occupancy grid and
    static returns mark it.

    Reads only ``scan`` and ``robot_pose`` (and the tracker's ``tracks``), never ground truth.
    A scan already processed, or one with a non-finite pose, is skipped (outputs unchanged).

    .. pydrake_system::

        name: LidarClusterer
        input_ports:
        - scan
        - robot_pose
        - tracks
        output_ports:
        - static_points
        - static_map
        - clusters
        - beam_classes

    ``static_points``: (N, 2) m, this scan's static returns (world). ``static_map``:
    :class:`~drake_nav.messages.StaticMap`. ``clusters``: :class:`~drake_nav.messages.Clusters`
    (person-sized candidates). ``beam_classes``: (M,) int per beam, -1 no return, 0 static,
    1 dynamic.

    Args:
        params: clustering and map parameters (m, log-odds).
        bounds: [x_min, y_min, x_max, y_max] (m) the map covers (plus params.map_margin).
        num_beams: beams per scan.
        period: s, the scan period.
        noise_std: m, the lidar's range noise (scale of the circle fit's residuals).
        tracker_params: to know which tracks are confirmed.
        offset: s, the update's offset after the scan.
        pose_std: (m, rad) the pose estimate's white position and yaw noise (the odometry's
            parameters), added to each fitted centre's covariance when
            ``params.pose_uncertainty`` (:func:`add_pose_uncertainty`).
    """

    def __init__(
        self,
        params: ClustererParams,
        *,
        bounds: list[float],
        num_beams: int,
        period: float,
        noise_std: float,
        tracker_params: TrackerParams,
        offset: float = schedule.CLUSTERER,
        pose_std: tuple[float, float] = (0.0, 0.0),
    ):
        super().__init__()
        self._params = params
        self._pose_std = (float(pose_std[0]), float(pose_std[1]))
        self._tracker_params = tracker_params
        self._radius_var = tracker_params.radius_floor_std**2
        self._noise_std = max(noise_std, 1e-3)
        self._grid = MapGrid.around(bounds, params.map_margin, params.map_resolution)
        empty_scan = LidarScan(np.full(num_beams, np.inf), np.linspace(-1, 1, num_beams))
        self.DeclareAbstractInputPort("scan", AbstractValue.Make(empty_scan))
        self.DeclareVectorInputPort("robot_pose", 3)
        self.DeclareAbstractInputPort("tracks", AbstractValue.Make(Tracks.empty()))
        grid = np.zeros(self._grid.shape)
        self._map = self.DeclareAbstractState(
            AbstractValue.Make(
                StaticMap(
                    self._grid.origin, self._grid.resolution, grid, params.log_odds_occupied, -1.0
                )
            )
        )
        # Which track's returns marked each cell (-1: none): freed when that track walks off.
        self._owners = self.DeclareAbstractState(
            AbstractValue.Make(np.full(self._grid.shape, -1, np.int64))
        )
        self._points = self.DeclareAbstractState(AbstractValue.Make(np.zeros((0, 2))))
        self._clusters = self.DeclareAbstractState(AbstractValue.Make(Clusters.empty(-1.0)))
        self._classes = self.DeclareAbstractState(
            AbstractValue.Make(np.full(num_beams, -1, np.int64))
        )
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, offset, self._update)
        self.DeclareStateOutputPort("static_points", self._points)
        self.DeclareStateOutputPort("static_map", self._map)
        self.DeclareStateOutputPort("clusters", self._clusters)
        self.DeclareStateOutputPort("beam_classes", self._classes)

    @property
    def grid(self) -> MapGrid:
        return self._grid

    def _update(self, context: Context, state: State) -> None:
        scan: LidarScan = self.GetInputPort("scan").Eval(context)
        pose = self.GetInputPort("robot_pose").Eval(context)
        old_map: StaticMap = context.get_abstract_state(int(self._map)).get_value()
        if scan.t <= old_map.t or not np.all(np.isfinite(pose)):
            return
        tracks: Tracks = self.GetInputPort("tracks").Eval(context)
        xy, moving, settled, radius, claim, ids = clusterer_track_inputs(
            tracks, scan.t, self._params, self._radius_var
        )
        owners = context.get_abstract_state(int(self._owners)).get_value()
        result = process_scan(
            scan.ranges,
            scan.angles,
            pose,
            xy,
            moving,
            settled,
            old_map.log_odds,
            self._grid,
            self._params,
            self._noise_std,
            radius,
            claim,
            track_ids=ids,
            cell_owners=owners,
        )
        state.get_mutable_abstract_state(int(self._owners)).set_value(result.owners)
        state.get_mutable_abstract_state(int(self._map)).set_value(
            StaticMap(
                self._grid.origin,
                self._grid.resolution,
                result.log_odds,
                self._params.log_odds_occupied,
                scan.t,
                result.owners,
            )
        )
        state.get_mutable_abstract_state(int(self._points)).set_value(result.static_points)
        covs = result.center_covs
        if self._params.pose_uncertainty and any(self._pose_std):
            covs = add_pose_uncertainty(result.centers, covs, pose, *self._pose_std)
        state.get_mutable_abstract_state(int(self._clusters)).set_value(
            Clusters(
                result.centroids,
                result.extents,
                result.counts,
                result.centers,
                covs,
                result.radii,
                result.radius_vars,
                t=scan.t,
                seen_free=result.seen_free,
                vacated=result.vacated,
            )
        )
        state.get_mutable_abstract_state(int(self._classes)).set_value(result.beam_class)


class KalmanTracker(LeafSystem):
    """Tracks people from the clusterer's candidates (see :mod:`drake_nav.algorithms.tracking`).

    At each update it runs one tracker step with the clusters of the current scan (time from
    the clusters' stamp: dt is simulated time). Clusters already processed are skipped, so a
    dropped scan neither predicts nor counts a miss.

    .. pydrake_system::

        name: KalmanTracker
        input_ports:
        - clusters
        - robot_pose (optional)
        - scan (optional)
        output_ports:
        - tracks

    ``tracks``: :class:`~drake_nav.messages.Tracks` — every track, with ``confirmed`` and
    ``moving`` flags; consumers use the confirmed ones. ``robot_pose`` (``[x, y, yaw]``, the
    odometry's; optional) places the lidar's field of view for ``params.coast_unseen``;
    with it, ``scan`` (the clusters' scan; optional) tells a track hidden behind something
    nearer for ``params.coast_occluded``.

    Args:
        params: process noise (m/s^2), gates, confirmation and deletion counts.
        period: s, the scan period.
        offset: s, the update's offset after the scan.
        radius_prior: (m, m) population mean and standard deviation of a person's radius.
        fov: rad, the lidar's field of view (centred ahead).
        range_max: m, the lidar's range.
    """

    def __init__(
        self,
        params: TrackerParams,
        *,
        period: float,
        offset: float = schedule.TRACKER,
        radius_prior: tuple[float, float] = (0.3, 0.05),
        fov: float = 1.5 * np.pi,
        range_max: float = 10.0,
    ):
        super().__init__()
        self._params = params
        self._radius_prior = radius_prior
        self._fov, self._range_max = float(fov), float(range_max)
        self.DeclareAbstractInputPort("clusters", AbstractValue.Make(Clusters.empty(-1.0)))
        self.DeclareVectorInputPort("robot_pose", 3)
        empty_scan = LidarScan(np.full(2, np.inf), np.array([-1.0, 1.0]), t=-1.0)
        self.DeclareAbstractInputPort("scan", AbstractValue.Make(empty_scan))
        self._state = self.DeclareAbstractState(AbstractValue.Make(TrackState.empty(-1.0)))
        self._tracks = self.DeclareAbstractState(AbstractValue.Make(Tracks.empty(-1.0)))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, offset, self._update)
        self.DeclareStateOutputPort("tracks", self._tracks)

    def _update(self, context: Context, state: State) -> None:
        clusters: Clusters = self.GetInputPort("clusters").Eval(context)
        old: TrackState = context.get_abstract_state(int(self._state)).get_value()
        if clusters.t <= old.t:
            return
        if old.t < 0:  # first scan: start the clock
            old = TrackState.empty(clusters.t)
        sensor, scan = None, None
        wants_pose = (
            self._params.coast_unseen
            or self._params.coast_occluded
            or self._params.vacated_evidence
        )
        if wants_pose and self.GetInputPort("robot_pose").HasValue(context):
            pose = self.GetInputPort("robot_pose").Eval(context)
            if np.all(np.isfinite(pose)):
                sensor = (*pose, self._fov, self._range_max)
        if (
            self._params.coast_occluded
            and sensor is not None
            and self.GetInputPort("scan").HasValue(context)
        ):
            message: LidarScan = self.GetInputPort("scan").Eval(context)
            if abs(message.t - clusters.t) < 1e-9:  # the scan these clusters came from
                scan = (message.angles, message.ranges)
        new = tracker_step(
            old,
            clusters.t,
            clusters.centers,
            clusters.center_covs,
            self._params,
            clusters.radii,
            clusters.radius_vars,
            self._radius_prior,
            sensor,
            clusters.seen_free,
            scan,
            clusters.vacated,
        )
        state.get_mutable_abstract_state(int(self._state)).set_value(new)
        state.get_mutable_abstract_state(int(self._tracks)).set_value(
            tracks_message(new, self._params)
        )
