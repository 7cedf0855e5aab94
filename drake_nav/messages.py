"""The frozen dataclasses carried on drake_nav's abstract ports (README, Architecture).

Each message checks its invariants on construction (shapes, dtypes, finiteness where required)
and stores read-only numpy copies of its arrays, so a value read from a Drake Context cannot be
mutated by accident. Being immutable, a message is its own copy: Drake copies abstract values
on every update, and ``copy.deepcopy`` of a message returns the message itself.

Frames: ``_W`` arrays are in the world frame; scan angles are in the lidar's sensor frame (x
ahead, y left). Angles are radians, lengths metres, times seconds of simulated time.
"""

import dataclasses as dc
from typing import Any, ClassVar

import numpy as np

from drake_nav.algorithms.grid import cell_index
from drake_nav.algorithms.grid import inside as grid_inside

__all__ = [
    "PATH_SOURCES",
    "PATH_STATUSES",
    "PATH_TARGETS",
    "Clusters",
    "Immutable",
    "LidarScan",
    "MessageError",
    "Path",
    "ScanTruth",
    "StaticMap",
    "Tracks",
]


class MessageError(ValueError):
    """A message whose contents break its invariants."""


class Immutable:
    """A value that never changes after construction, so a copy of it may be itself.

    Drake copies every abstract state value on each update (for a Python object, with
    ``copy.deepcopy``); a message whose fields are frozen and whose arrays are read-only shares
    itself instead.
    """

    __slots__ = ()

    def __copy__(self):
        return self

    def __deepcopy__(self, memo):
        return self


def _array(name: str, cls: str, value: Any, dtype: Any, shape: tuple, finite: bool) -> np.ndarray:
    """A read-only copy of ``value`` with the given shape (-1: any length)."""
    try:
        arr = np.array(value, dtype=dtype, copy=True)
    except (TypeError, ValueError) as e:
        raise MessageError(
            f"{cls}.{name}: cannot convert to {np.dtype(dtype).name}: {e}"
        ) from None
    if arr.ndim != len(shape) or any(
        s not in (-1, a) for s, a in zip(shape, arr.shape, strict=True)
    ):
        want = "(" + ", ".join("N" if s == -1 else str(s) for s in shape) + ")"
        raise MessageError(f"{cls}.{name}: expected shape {want}, got {arr.shape}")
    if finite and arr.dtype.kind == "f" and not np.all(np.isfinite(arr)):
        bad = int(np.count_nonzero(~np.isfinite(arr)))
        raise MessageError(f"{cls}.{name}: {bad} non-finite entries (must all be finite)")
    arr.setflags(write=False)
    return arr


def _same_length(cls: str, **arrays: np.ndarray) -> int:
    lengths = {k: len(v) for k, v in arrays.items()}
    if len(set(lengths.values())) > 1:
        raise MessageError(f"{cls}: arrays differ in length: {lengths}")
    return next(iter(lengths.values()), 0)


def _check_time(cls: str, t: float) -> float:
    t = float(t)
    if not np.isfinite(t):
        raise MessageError(f"{cls}.t: must be finite, got {t}")
    return t


@dc.dataclass(frozen=True, eq=False)
class LidarScan(Immutable):
    """One 2D scan in the sensor frame.

    Attributes:
        ranges: (N,) m; ``inf`` where a beam has no return, NaN where a (faulty) sensor
            reported nothing usable. Consumers must treat both as "no return".
        angles: (N,) rad, beam directions in the sensor frame, increasing, finite.
        t: s, simulated time of the scan.
    """

    ranges: np.ndarray
    angles: np.ndarray
    t: float = 0.0

    def __post_init__(self) -> None:
        c = "LidarScan"
        ranges = _array("ranges", c, self.ranges, float, (-1,), finite=False)
        angles = _array("angles", c, self.angles, float, (-1,), finite=True)
        _same_length(c, ranges=ranges, angles=angles)
        if np.any(ranges < 0):
            raise MessageError(f"{c}.ranges: negative ranges")
        if len(angles) > 1 and np.any(np.diff(angles) <= 0):
            raise MessageError(f"{c}.angles: must be strictly increasing")
        object.__setattr__(self, "ranges", ranges)
        object.__setattr__(self, "angles", angles)
        object.__setattr__(self, "t", _check_time(c, self.t))

    @property
    def valid(self) -> np.ndarray:
        """(N,) bool: beams with a finite return."""
        return np.isfinite(self.ranges)


@dc.dataclass(frozen=True, eq=False)
class ScanTruth(Immutable):
    """Ground truth of one scan, for evaluation only (no navigation system reads it).

    Attributes:
        p_W: (N, 2) m, world-frame hit points, NaN where a beam has no return.
        labels: (N,) int, -1 no return, 0 static obstacle, k + 1 pedestrian k.
        t: s.
    """

    NONE: ClassVar[int] = -1
    STATIC: ClassVar[int] = 0

    p_W: np.ndarray
    labels: np.ndarray
    t: float = 0.0

    def __post_init__(self) -> None:
        c = "ScanTruth"
        p_W = _array("p_W", c, self.p_W, float, (-1, 2), finite=False)
        labels = _array("labels", c, self.labels, np.int64, (-1,), finite=True)
        _same_length(c, p_W=p_W, labels=labels)
        if np.any(labels < -1):
            raise MessageError(f"{c}.labels: must be >= -1")
        hit = labels >= 0
        if not np.all(np.isfinite(p_W[hit])) or not np.all(np.isnan(p_W[~hit])):
            raise MessageError(f"{c}.p_W: must be finite exactly where labels >= 0")
        object.__setattr__(self, "p_W", p_W)
        object.__setattr__(self, "labels", labels)
        object.__setattr__(self, "t", _check_time(c, self.t))


@dc.dataclass(frozen=True, eq=False)
class Clusters(Immutable):
    """Person-sized clusters of one scan, the tracker's candidate measurements.

    Attributes:
        centroids: (K, 2) m, mean of each cluster's world points.
        extents: (K,) m, largest distance between two points of the cluster.
        counts: (K,) int, points in the cluster (>= 1).
        centers: (K, 2) m, fitted centre of the person (circle fit of the visible arc).
        center_covs: (K, 2, 2) m^2, covariance of each fitted centre (symmetric, PSD).
        radii: (K,) m, each arc's own estimate of the person's radius (NaN: too short to tell).
        radius_vars: (K,) m^2, its variance (inf: too short to tell).
        t: s, time of the scan.
        seen_free: (K,) bool, most of the cluster's returns fell on cells the map had seen
            free before the scan: evidence that a person walked there (default: all True, no
            evidence either way).
        vacated: (V,) int, ids of the tracks whose marked cells the scan's beams crossed:
            evidence that the person moved off them (default: none).
    """

    centroids: np.ndarray
    extents: np.ndarray
    counts: np.ndarray
    centers: np.ndarray
    center_covs: np.ndarray
    radii: np.ndarray | None = None
    radius_vars: np.ndarray | None = None
    t: float = 0.0
    seen_free: np.ndarray | None = None
    vacated: np.ndarray | None = None

    def __post_init__(self) -> None:
        c = "Clusters"
        vacated = np.zeros(0, np.int64) if self.vacated is None else self.vacated
        object.__setattr__(self, "vacated", _array("vacated", c, vacated, np.int64, (-1,), True))
        arrays = {
            "centroids": _array("centroids", c, self.centroids, float, (-1, 2), True),
            "extents": _array("extents", c, self.extents, float, (-1,), True),
            "counts": _array("counts", c, self.counts, np.int64, (-1,), True),
            "centers": _array("centers", c, self.centers, float, (-1, 2), True),
            "center_covs": _array("center_covs", c, self.center_covs, float, (-1, 2, 2), True),
        }
        n = len(arrays["counts"])
        radii = np.full(n, np.nan) if self.radii is None else self.radii
        radius_vars = np.full(n, np.inf) if self.radius_vars is None else self.radius_vars
        arrays["radii"] = _array("radii", c, radii, float, (-1,), False)
        arrays["radius_vars"] = _array("radius_vars", c, radius_vars, float, (-1,), False)
        free = np.ones(n, bool) if self.seen_free is None else self.seen_free
        arrays["seen_free"] = _array("seen_free", c, free, bool, (-1,), False)
        if np.any(arrays["radius_vars"] <= 0) or np.any(np.isnan(arrays["radius_vars"])):
            raise MessageError(f"{c}.radius_vars: must be > 0 (inf: unknown)")
        _same_length(c, **arrays)
        if np.any(arrays["counts"] < 1) or np.any(arrays["extents"] < 0):
            raise MessageError(f"{c}: counts must be >= 1 and extents >= 0")
        _check_covariances(c, "center_covs", arrays["center_covs"])
        for k, v in arrays.items():
            object.__setattr__(self, k, v)
        object.__setattr__(self, "t", _check_time(c, self.t))

    def __len__(self) -> int:
        return len(self.counts)

    @classmethod
    def empty(cls, t: float = 0.0) -> "Clusters":
        return cls(
            np.zeros((0, 2)),
            np.zeros(0),
            np.zeros(0, int),
            np.zeros((0, 2)),
            np.zeros((0, 2, 2)),
            t=t,
        )


def _check_covariances(cls: str, name: str, covs: np.ndarray) -> None:
    if covs.size == 0:
        return
    if not np.allclose(covs, np.swapaxes(covs, -1, -2), rtol=1e-9, atol=1e-12):
        raise MessageError(f"{cls}.{name}: covariances must be symmetric")
    if np.min(np.linalg.eigvalsh(covs)) < -1e-9:
        raise MessageError(f"{cls}.{name}: covariances must be positive semi-definite")


@dc.dataclass(frozen=True, eq=False)
class StaticMap(Immutable):
    """A bounded occupancy grid of the static world, in the world frame.

    Cell (i, j) covers x in [origin[0] + j * resolution, + resolution) and y in
    [origin[1] + i * resolution, + resolution): rows are y, columns are x.

    Attributes:
        origin: (2,) m, world coordinates of the grid's lower-left corner.
        resolution: m, side of a square cell.
        log_odds: (H, W), occupancy log-odds per cell (0: unknown).
        occupied_threshold: cells with log-odds above this are occupied.
        t: s, time of the last scan merged.
        owners: (H, W) int, per cell the id of the tracked person who stood still long enough
            for its returns to mark the cell (-1: none, a fixed obstacle), or None (no
            person is known to have marked any cell).
    """

    origin: np.ndarray
    resolution: float
    log_odds: np.ndarray
    occupied_threshold: float = 0.5
    t: float = 0.0
    owners: np.ndarray | None = None

    def __post_init__(self) -> None:
        c = "StaticMap"
        object.__setattr__(self, "origin", _array("origin", c, self.origin, float, (2,), True))
        grid = _array("log_odds", c, self.log_odds, float, (-1, -1), True)
        object.__setattr__(self, "log_odds", grid)
        res = float(self.resolution)
        if not np.isfinite(res) or res <= 0:
            raise MessageError(f"{c}.resolution: must be > 0, got {res}")
        object.__setattr__(self, "resolution", res)
        thr = float(self.occupied_threshold)
        if not np.isfinite(thr):
            raise MessageError(f"{c}.occupied_threshold: must be finite")
        object.__setattr__(self, "occupied_threshold", thr)
        object.__setattr__(self, "t", _check_time(c, self.t))
        if self.owners is not None:
            owners = _array("owners", c, self.owners, np.int64, grid.shape, True)
            object.__setattr__(self, "owners", owners)

    @property
    def shape(self) -> tuple[int, int]:
        return self.log_odds.shape  # type: ignore[return-value]

    def person_occupied(self) -> np.ndarray:
        """(H, W) bool: the occupied cells a standing person's returns marked (they may move)."""
        if self.owners is None:
            return np.zeros(self.shape, bool)
        return self.occupied() & (self.owners >= 0)

    def free_person_occupied(self, gap: float) -> np.ndarray:
        """(H, W) bool: :meth:`person_occupied`, only for the people who stand free
        (:func:`drake_nav.algorithms.occupancy.free_person_cells`)."""
        from drake_nav.algorithms.occupancy import free_person_cells

        return free_person_cells(self.occupied(), self.owners, self.resolution, gap)

    def occupied(self) -> np.ndarray:
        """(H, W) bool occupancy."""
        return self.log_odds > self.occupied_threshold

    def occupied_points(self) -> np.ndarray:
        """(M, 2) m, world coordinates of the centres of the occupied cells."""
        rows, cols = np.nonzero(self.occupied())
        return self.origin + (np.column_stack([cols, rows]) + 0.5) * self.resolution

    def cell_of(self, p_W: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Row, column indices of world points and a mask of those inside the grid."""
        p = np.atleast_2d(np.asarray(p_W, float))
        ij = cell_index(p, self.origin, self.resolution)
        cols, rows = ij[:, 0], ij[:, 1]
        inside = grid_inside(ij, self.shape)
        return rows, cols, inside


@dc.dataclass(frozen=True, eq=False)
class Tracks(Immutable):
    """Tracked people: constant-velocity Kalman estimates.

    Attributes:
        ids: (K,) int, unique track ids.
        means: (K, 4), state [px, py, vx, vy] in m and m/s, world frame.
        covs: (K, 4, 4), state covariance (symmetric, PSD).
        ages: (K,) s since the track was created.
        hits: (K,) int, scans with an associated measurement.
        misses: (K,) int, consecutive scans without one.
        moving: (K,) bool, the speed estimate is significant.
        confirmed: (K,) bool, enough hits to be trusted.
        radii: (K,) m, each person's estimated radius.
        t: s, time of the estimate.
    """

    ids: np.ndarray
    means: np.ndarray
    covs: np.ndarray
    ages: np.ndarray
    hits: np.ndarray
    misses: np.ndarray
    moving: np.ndarray
    confirmed: np.ndarray
    radii: np.ndarray | None = None
    t: float = 0.0

    def __post_init__(self) -> None:
        c = "Tracks"
        if self.radii is None:
            object.__setattr__(self, "radii", np.full(len(np.atleast_1d(self.ids)), 0.3))
        arrays = {
            "ids": _array("ids", c, self.ids, np.int64, (-1,), True),
            "means": _array("means", c, self.means, float, (-1, 4), True),
            "covs": _array("covs", c, self.covs, float, (-1, 4, 4), True),
            "ages": _array("ages", c, self.ages, float, (-1,), True),
            "hits": _array("hits", c, self.hits, np.int64, (-1,), True),
            "misses": _array("misses", c, self.misses, np.int64, (-1,), True),
            "moving": _array("moving", c, self.moving, bool, (-1,), True),
            "confirmed": _array("confirmed", c, self.confirmed, bool, (-1,), True),
            "radii": _array("radii", c, self.radii, float, (-1,), True),
        }
        _same_length(c, **arrays)
        if len(np.unique(arrays["ids"])) != len(arrays["ids"]):
            raise MessageError(f"{c}.ids: must be unique")
        if np.any(arrays["hits"] < 0) or np.any(arrays["misses"] < 0):
            raise MessageError(f"{c}: hits and misses must be >= 0")
        _check_covariances(c, "covs", arrays["covs"])
        for k, v in arrays.items():
            object.__setattr__(self, k, v)
        object.__setattr__(self, "t", _check_time(c, self.t))

    def __len__(self) -> int:
        return len(self.ids)

    @classmethod
    def empty(cls, t: float = 0.0) -> "Tracks":
        z = np.zeros(0)
        return cls(
            z.astype(int),
            np.zeros((0, 4)),
            np.zeros((0, 4, 4)),
            z,
            z.astype(int),
            z.astype(int),
            z.astype(bool),
            z.astype(bool),
            t=t,
        )


#: Path statuses: `none` before the first plan, `ok` a usable path, the others a failure.
PATH_STATUSES = ("none", "ok", "no_path", "goal_in_obstacle", "start_in_obstacle")

#: Where a planned path came from: the RRT*'s tree after the first, low-density pass or after
#: an informed pass (Algorithm 1), or a grid route (``planner.grid_route``, for comparison).
PATH_SOURCES = ("rrt_first", "rrt_informed", "grid")

#: Where a path leads: to the goal; to the safe point nearest it within the goal tolerance (a
#: standing person takes the goal); or, where there is none, to a safe place to wait until
#: the person leaves.
PATH_TARGETS = ("goal", "near_goal", "wait")


@dc.dataclass(frozen=True, eq=False)
class Path(Immutable):
    """A planned path resampled at fixed spacing.

    Attributes:
        x, y: (M,) m, world frame.
        theta: (M,) rad, heading of the path tangent.
        curvature: (M,) 1/m, signed (positive turns left).
        s: (M,) m, arc length from the first point, starting at 0 and non-decreasing.
        status: one of PATH_STATUSES; arrays are empty unless ``ok``.
        reason: human-readable detail for a failure status.
        t: s, simulated time the path was planned.
        source: one of PATH_SOURCES for a planned path ("" for a path made elsewhere, and
            for a failure).
        target: one of PATH_TARGETS.
        goal: (2,) m, the goal a ``near_goal`` or ``wait`` path serves (its end is not the
            goal); None for a path to the goal (its end).
    """

    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    curvature: np.ndarray
    s: np.ndarray
    status: str = "ok"
    reason: str = ""
    t: float = 0.0
    source: str = ""
    target: str = "goal"
    goal: np.ndarray | None = None

    def __post_init__(self) -> None:
        c = "Path"
        if self.target not in PATH_TARGETS:
            raise MessageError(f"{c}.target: {self.target!r} is not one of {PATH_TARGETS}")
        if self.target == "goal" and self.goal is not None:
            raise MessageError(f"{c}.goal: a `goal` path carries none (its end is the goal)")
        if self.target != "goal" and (self.goal is None or self.status != "ok"):
            raise MessageError(f"{c}.goal: a `{self.target}` path needs points and its goal")
        if self.goal is not None:
            object.__setattr__(self, "goal", _array("goal", c, self.goal, float, (2,), True))
        arrays = {
            k: _array(k, c, getattr(self, k), float, (-1,), True)
            for k in ("x", "y", "theta", "curvature", "s")
        }
        n = _same_length(c, **arrays)
        if self.status not in PATH_STATUSES:
            raise MessageError(f"{c}.status: {self.status!r} is not one of {PATH_STATUSES}")
        if self.status == "ok" and n < 2:
            raise MessageError(f"{c}: an `ok` path needs at least 2 points, got {n}")
        if self.status != "ok" and n:
            raise MessageError(f"{c}: a `{self.status}` path carries no points")
        if self.source not in ("", *PATH_SOURCES) or (self.source and self.status != "ok"):
            raise MessageError(
                f"{c}.source: {self.source!r} must be one of {PATH_SOURCES} for an `ok` path,"
                f" or '' (a path made elsewhere; every failure)"
            )
        s = arrays["s"]
        if n and (abs(s[0]) > 1e-12 or np.any(np.diff(s) < 0)):
            raise MessageError(f"{c}.s: must start at 0 and be non-decreasing")
        for k, v in arrays.items():
            object.__setattr__(self, k, v)
        object.__setattr__(self, "t", _check_time(c, self.t))

    def __len__(self) -> int:
        return len(self.x)

    @property
    def serves(self) -> np.ndarray | None:
        """(2,) m, the goal this path serves: ``goal``, or its end; None without points."""
        if self.goal is not None:
            return self.goal
        return np.array([self.x[-1], self.y[-1]]) if len(self.x) else None

    @property
    def length(self) -> float:
        """Arc length of the path (m); 0 when it carries no points."""
        return float(self.s[-1]) if len(self.s) else 0.0

    @classmethod
    def failed(cls, status: str, reason: str = "", t: float = 0.0) -> "Path":
        """A path with no points and a non-`ok` status."""
        z = np.zeros(0)
        return cls(z, z, z, z, z, status=status, reason=reason, t=t)
