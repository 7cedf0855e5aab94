"""Lidar2D: a planar scanning lidar (SICK TiM561 defaults) cast against the SceneGraph."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Box, Cylinder, FrameId, GeometryId, QueryObject, SceneGraphInspector
from pydrake.geometry import Sphere as DrakeSphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import Context, LeafSystem, State

from drake_nav import schedule
from drake_nav.algorithms.raycast import ShapeSet, cast_rays
from drake_nav.messages import LidarScan, ScanTruth
from drake_nav.params import LidarParams
from drake_nav.seeding import rng_for

__all__ = ["Lidar2D", "beam_angles"]


def beam_angles(params: LidarParams) -> np.ndarray:
    """Beam directions (rad) in the sensor frame: the field of view centred ahead."""
    half = np.deg2rad(params.fov_deg) / 2.0
    return np.linspace(-half, half, params.num_beams)


class Lidar2D(LeafSystem):
    """A 2D lidar: beams in the sensor frame's x-y plane, cast analytically at each scan.

    Drake's ``QueryObject`` has no ray cast, so at each scan (periodic, ``rate_hz``, offset 0)
    the beams are cast against the boxes, cylinders and spheres given at construction, with
    their poses read from the query object then (static obstacles and moving pedestrians
    alike). Ranges get seeded Gaussian noise (``noise_std``, from ``rng_for(seed, "lidar",
    tick)``); returns outside ``[range_min, range_max]`` read as ``inf``.

    Faults (the scenario's ``faults.lidar``; draws from ``rng_for(seed, "lidar_faults",
    tick)``): no scan at all inside a drop window (the last scan stays on the port, stale);
    ``invalid_fraction`` of the beams read NaN, inf or 0 (a third each); the beams inside
    ``blocked_sector_deg`` return nothing. Fault boxes (``faults.appearing_boxes``) are cast
    against from their time on.

    The scan and its truth are abstract state, updated by the periodic event; the outputs are
    that state (no computation on evaluation).

    .. pydrake_system::

        name: Lidar2D
        input_ports:
        - geometry_query
        output_ports:
        - scan
        - scan_truth

    ``scan`` (:class:`~drake_nav.messages.LidarScan`) is for navigation; ``scan_truth``
    (:class:`~drake_nav.messages.ScanTruth`: noise-free world hit points, per-beam label -1
    none, 0 static, k + 1 pedestrian k) is for evaluation only.

    Args:
        inspector: the SceneGraph's model inspector (shapes are read from it once).
        sensor_frame: the SceneGraph frame the lidar is fixed to.
        X_FS: pose of the scan frame S in that frame (x ahead, z up: beams lie in S's x-y).
        targets: geometry id -> label (0 static, k + 1 pedestrian k) of every geometry the
            beams may hit (not the robot's own, not the floor).
        params: field of view (deg), beams, range limits (m), rate (Hz), noise (m).
        seed: episode seed (>= 0).
        faults: a ``LidarFaultsSpec`` (drop windows s, invalid fraction, blocked sector deg),
            or None.
        appearing_boxes: ``AppearingBoxSpec`` list (time s, centre, size, yaw, height m).
    """

    def __init__(
        self,
        inspector: SceneGraphInspector,
        sensor_frame: FrameId,
        X_FS: RigidTransform,
        targets: dict[GeometryId, int],
        params: LidarParams,
        *,
        seed: int = 0,
        faults=None,
        appearing_boxes=(),
    ):
        super().__init__()
        if seed < 0:
            raise ValueError(f"seed = {seed!r}: must be >= 0")
        self._params = params
        self._faults = faults
        self._appearing = [
            (
                float(b.time),
                RigidTransform(
                    RotationMatrix.MakeZRotation(b.yaw), [b.center[0], b.center[1], b.height / 2]
                ),
                np.array([b.size[0], b.size[1], b.height]) / 2,
            )
            for b in appearing_boxes
        ]
        self._seed = int(seed)
        self._frame = sensor_frame
        self._X_FS = X_FS
        self._angles = beam_angles(params)
        self._dirs_S = np.column_stack(
            [np.cos(self._angles), np.sin(self._angles), np.zeros_like(self._angles)]
        )
        boxes, cyls, sphs = [], [], []
        for gid, label in targets.items():
            shape = inspector.GetShape(gid)
            if isinstance(shape, Box):
                boxes.append(
                    (gid, label, np.array([shape.width(), shape.depth(), shape.height()]))
                )
            elif isinstance(shape, Cylinder):
                cyls.append((gid, label, shape.radius(), shape.length()))
            elif isinstance(shape, DrakeSphere):
                sphs.append((gid, label, shape.radius()))
            else:
                raise ValueError(
                    f"Lidar2D: geometry {inspector.GetName(gid)!r} is a {type(shape).__name__}; "
                    "only Box, Cylinder and Sphere can be ray cast"
                )
        self._box_ids = [b[0] for b in boxes]
        self._cyl_ids = [c[0] for c in cyls]
        self._sph_ids = [s[0] for s in sphs]
        self._shapes = ShapeSet(
            box_half=np.array([b[2] / 2 for b in boxes]).reshape(-1, 3),
            box_labels=np.array([b[1] for b in boxes], np.int64),
            cyl_radius=np.array([c[2] for c in cyls], float),
            cyl_half_length=np.array([c[3] / 2 for c in cyls], float),
            cyl_labels=np.array([c[1] for c in cyls], np.int64),
            sph_radius=np.array([s[2] for s in sphs], float),
            sph_labels=np.array([s[1] for s in sphs], np.int64),
        )
        self.DeclareAbstractInputPort("geometry_query", AbstractValue.Make(QueryObject()))
        n = params.num_beams
        empty_scan = LidarScan(np.full(n, np.inf), self._angles, 0.0)
        empty_truth = ScanTruth(np.full((n, 2), np.nan), np.full(n, -1), 0.0)
        self._scan_index = self.DeclareAbstractState(AbstractValue.Make(empty_scan))
        self._truth_index = self.DeclareAbstractState(AbstractValue.Make(empty_truth))
        self.DeclarePeriodicUnrestrictedUpdateEvent(params.period, schedule.LIDAR, self._update)
        self.DeclareStateOutputPort("scan", self._scan_index)
        self.DeclareStateOutputPort("scan_truth", self._truth_index)

    @property
    def angles(self) -> np.ndarray:
        """Beam angles (rad) in the sensor frame."""
        return self._angles.copy()

    @property
    def num_targets(self) -> int:
        return self._shapes.size

    def _poses(self, query: QueryObject, ids: list[GeometryId]):
        R = np.empty((len(ids), 3, 3))
        p = np.empty((len(ids), 3))
        for i, gid in enumerate(ids):
            X = query.GetPoseInWorld(gid)
            R[i] = X.rotation().matrix()
            p[i] = X.translation()
        return R, p

    def cast(
        self, query: QueryObject, t: float | None = None
    ) -> tuple[np.ndarray, np.ndarray, RigidTransform]:
        """Noise-free ranges (M,), labels (M,) and the scan frame's world pose (with the fault
        boxes that have appeared by time t, if given)."""
        X_WS = query.GetPoseInWorld(self._frame) @ self._X_FS
        o = X_WS.translation()
        d = self._dirs_S @ X_WS.rotation().matrix().T
        box_pose = self._poses(query, self._box_ids)
        cyl_pose = self._poses(query, self._cyl_ids)
        sph_p = self._poses(query, self._sph_ids)[1]
        ranges, labels = cast_rays(o, d, self._shapes, box_pose, cyl_pose, sph_p)
        active = [b for b in self._appearing if t is not None and b[0] <= t]
        if active:
            extra = ShapeSet(
                box_half=np.array([b[2] for b in active]),
                box_labels=np.zeros(len(active), np.int64),
            )
            R = np.array([b[1].rotation().matrix() for b in active])
            p = np.array([b[1].translation() for b in active])
            z = (np.zeros((0, 3, 3)), np.zeros((0, 3)))
            r2, l2 = cast_rays(o, d, extra, (R, p), z, np.zeros((0, 3)))
            nearer = r2 < ranges
            ranges = np.where(nearer, r2, ranges)
            labels = np.where(nearer, l2, labels)
        return ranges, labels, X_WS

    def _dropped(self, t: float) -> bool:
        f = self._faults
        return f is not None and any(a <= t < b for a, b in f.drop_windows)

    def _update(self, context: Context, state: State) -> None:
        p = self._params
        t = context.get_time()
        if self._dropped(t):
            return  # no scan: the last one stays on the port
        query = self.GetInputPort("geometry_query").Eval(context)
        true_ranges, labels, X_WS = self.cast(query, t)
        tick = round(t * p.rate_hz)
        noisy = true_ranges
        if p.noise_std > 0:
            noise = rng_for(self._seed, "lidar", tick).standard_normal(len(true_ranges))
            noisy = true_ranges + p.noise_std * noise
        valid = np.isfinite(true_ranges) & (noisy >= p.range_min) & (noisy <= p.range_max)
        ranges = np.where(valid, noisy, np.inf)
        labels = np.where(valid, labels, -1)
        o = X_WS.translation()
        d = self._dirs_S @ X_WS.rotation().matrix().T
        hit_range = np.where(valid, true_ranges, 0.0)
        p_W = np.where(valid[:, None], o[None, :2] + hit_range[:, None] * d[:, :2], np.nan)
        f = self._faults
        if f is not None and f.blocked_sector_deg:
            a, b = np.deg2rad(f.blocked_sector_deg)
            blocked = (self._angles >= a) & (self._angles <= b)
            ranges = np.where(blocked, np.inf, ranges)
            labels = np.where(blocked, -1, labels)
            p_W = np.where(blocked[:, None], np.nan, p_W)
        if f is not None and f.invalid_fraction > 0:
            rng = rng_for(self._seed, "lidar_faults", tick)
            bad = rng.uniform(size=len(ranges)) < f.invalid_fraction
            kind = rng.integers(0, 3, size=len(ranges))
            junk = np.choose(kind, [np.nan, np.inf, 0.0])
            ranges = np.where(bad, junk, ranges)
        state.get_mutable_abstract_state(int(self._scan_index)).set_value(
            LidarScan(ranges, self._angles, t)
        )
        state.get_mutable_abstract_state(int(self._truth_index)).set_value(
            ScanTruth(p_W, labels, t)
        )
