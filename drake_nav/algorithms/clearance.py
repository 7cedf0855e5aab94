"""The planner's clearance map (Algorithm 1's collision check): the distance from any point to
the nearest obstacle, from an occupancy grid or known geometry, and the flood fill that answers
a walled-off goal at once. Pure numpy/scipy.
"""

import dataclasses as dc
import functools
import math

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from drake_nav.algorithms.grid import cell_index, grid_shape, inside
from drake_nav.algorithms.rrt_tree import (
    HALF_DIAGONAL,
)

__all__ = [
    "ClearanceMap",
    "occupancy_clearance",
    "rasterize",
    "reachable",
    "sample_distance",
]


@dc.dataclass(frozen=True)
class ClearanceMap:
    """Distance to the nearest obstacle over a grid (rows y, columns x).

    ``clearance(p)`` is the distance stored at p's cell, less ``slack``: never more than the
    true distance from p to the obstacles' surface. Two kinds of map:

    - :meth:`from_occupancy` (the lidar's map): the distance from each cell centre to the
      nearest occupied cell centre, slack 1.42 cells: p is within 0.71 cells of its cell's
      centre, and (every cell that holds a piece of an obstacle being occupied) the surface
      point nearest p within 0.71 cells of an occupied cell's centre.
    - :meth:`from_distance` (known geometry, ``drake-nav plan`` and the benchmark): the exact
      distance to the surface sampled at each cell centre, slack 0.71 cells (the distance is
      1-Lipschitz and p is within 0.71 cells of its centre).

    Points outside the grid have clearance 0.
    """

    origin: np.ndarray  # (2,) m
    resolution: float  # m
    distance: np.ndarray  # (H, W) m, at each cell centre (see the two kinds above)
    slack: float  # m, taken off ``distance`` for a bound on the true clearance

    @classmethod
    def from_occupancy(cls, occupied: np.ndarray, origin, resolution: float) -> "ClearanceMap":
        occ = np.asarray(occupied, bool)
        if not occ.any():
            dist = np.full(occ.shape, np.inf)
        else:
            dist = ndimage.distance_transform_edt(~occ) * resolution
        return cls(
            np.asarray(origin, float), float(resolution), dist, 2 * HALF_DIAGONAL * resolution
        )

    @classmethod
    def from_distance(cls, distance: np.ndarray, origin, resolution: float) -> "ClearanceMap":
        """A map from the true (signed) distance to the obstacles at each cell centre (m)."""
        dist = np.asarray(distance, float)
        if dist.ndim != 2 or not np.all(np.isfinite(dist) | (dist == np.inf)):
            raise ValueError("distance: must be a 2-D array of finite values or +inf")
        return cls(np.asarray(origin, float), float(resolution), dist, HALF_DIAGONAL * resolution)

    def with_berth(self, movable: np.ndarray, berth: float) -> "ClearanceMap":
        """This map with the occupied cells in ``movable`` kept ``berth`` (m) farther away.

        The distance becomes ``min(d, d_movable - berth)``: a minimum of distances shifted by
        constants, still 1-Lipschitz, so every clearance check of the planner holds as is, and
        a threshold dis_th on it keeps dis_th + berth from those cells.
        """
        movable = np.asarray(movable, bool)
        if movable.shape != self.distance.shape:
            raise ValueError(
                f"movable: shape {movable.shape} differs from the map's {self.distance.shape}"
            )
        if berth <= 0.0 or not movable.any():
            return self
        moved = ClearanceMap.from_occupancy(movable, self.origin, self.resolution)
        # Shifted to this map's slack, so its clearance bound holds for both.
        d_movable = moved.distance - (moved.slack - self.slack)
        return dc.replace(self, distance=np.minimum(self.distance, d_movable - berth))

    @functools.cached_property
    def _padded(self) -> np.ndarray:
        """max(distance - slack, 0) with a border of zeros (the clearance off the grid)."""
        return np.pad(np.maximum(self.distance - self.slack, 0.0), 1)

    @functools.cached_property
    def _rows(self) -> list:
        """``_padded`` as Python lists of floats (the planner's scalar lookups)."""
        return self._padded.tolist()

    def clearance(self, points: np.ndarray) -> np.ndarray:
        p = np.atleast_2d(np.asarray(points, float))
        ij = cell_index(p, self.origin, self.resolution) + 1
        h, w = self.distance.shape
        np.clip(ij, 0, (w + 1, h + 1), out=ij)  # off the grid: the zero border
        return self._padded[ij[:, 1], ij[:, 0]]

    def clearance_at(self, x: float, y: float) -> float:
        """:meth:`clearance` of one point, without numpy's per-call overhead."""
        h, w = self.distance.shape
        j = min(max(math.floor((x - self.origin[0]) / self.resolution) + 1, 0), w + 1)
        i = min(max(math.floor((y - self.origin[1]) / self.resolution) + 1, 0), h + 1)
        return float(self._padded[i, j])

    def _all_clear(self, a, b, th, spacing: float) -> np.ndarray:
        """(M,) bool: every sample of a[i] -> b[i], each at most spacing (m) apart, ends
        included, clears th[i]."""
        n = np.ceil(np.linalg.norm(b - a, axis=1) / spacing).astype(np.int64) + 1
        seg = np.repeat(np.arange(len(a)), n)
        k = np.arange(len(seg)) - np.repeat(np.cumsum(n) - n, n)
        t = k / np.maximum(n[seg] - 1, 1)
        pts = a[seg] + (b - a)[seg] * t[:, None]
        fails = self.clearance(pts) <= th[seg]
        return np.bincount(seg, weights=fails, minlength=len(a)) == 0

    def segments_free(self, a: np.ndarray, b: np.ndarray, threshold) -> np.ndarray:
        """(M,) bool: segments a[i] -> b[i] keep clearance > threshold (every half cell).

        Clearance is 1-Lipschitz, so a segment whose ends both clear the threshold by more
        than half its length is free without sampling it (most segments in open space).
        """
        a, b = np.atleast_2d(a), np.atleast_2d(b)
        th = np.broadcast_to(np.asarray(threshold, float), (len(a),))
        length = np.linalg.norm(b - a, axis=1)
        ends = self.clearance(np.vstack([a, b]))
        ca, cb = ends[: len(a)], ends[len(a) :]
        out = np.minimum(ca, cb) - 0.5 * length > th
        todo = np.flatnonzero(~out & (ca > th) & (cb > th))
        if len(todo) == 0:
            return out
        a, b, th = a[todo], b[todo], th[todo]
        if len(a) > 1 and length[todo].max() > 16 * self.resolution:
            # Long segments, several of them: most fail somewhere; a coarse pass (every 4
            # cells) drops those cheaply before the full check of the rest.
            alive = self._all_clear(a, b, th, 4.0 * self.resolution)
            todo, a, b, th = todo[alive], a[alive], b[alive], th[alive]
            if len(a) == 0:
                return out
        out[todo] = self._all_clear(a, b, th, 0.5 * self.resolution)
        return out


def _cell_distance(occupied: np.ndarray, rows_cols: np.ndarray, reach: float) -> np.ndarray:
    """(N,) the distance in cells from each cell ``[row, col]`` to the nearest occupied cell,
    the Euclidean distance transform's value there, where it is below ``reach`` cells (inf
    beyond: only the occupied cells within reach of the cells' bounding box are searched)."""
    if len(rows_cols) == 0:
        return np.zeros(0)
    lo = np.zeros(2, np.int64)
    window = occupied
    if math.isfinite(reach):
        lo = np.maximum(rows_cols.min(axis=0) - math.ceil(reach), 0)
        hi = rows_cols.max(axis=0) + math.ceil(reach) + 1
        window = occupied[lo[0] : hi[0], lo[1] : hi[1]]
    cells = np.argwhere(window)
    if len(cells) == 0:
        return np.full(len(rows_cols), np.inf)
    return cKDTree(cells).query(rows_cols - lo, distance_upper_bound=reach)[0]


def occupancy_clearance(
    occupied: np.ndarray,
    origin,
    resolution: float,
    points: np.ndarray,
    *,
    movable: np.ndarray | None = None,
    berth: float = 0.0,
    upto: float = math.inf,
) -> np.ndarray:
    """``ClearanceMap.from_occupancy(occupied, origin, resolution)`` (``.with_berth(movable,
    berth)`` where given) ``.clearance(points)``, the same values, for a few points; values
    of ``upto`` (m) or more are given as ``upto``.

    A k-d tree over the occupied cells near the points answers their cells instead of a
    distance transform of the whole grid: a check of one path against the latest map costs a
    fraction of building its clearance map.
    """
    occ = np.asarray(occupied, bool)
    p = np.atleast_2d(np.asarray(points, float))
    ij = cell_index(p, np.asarray(origin, float), resolution)
    on = inside(ij, occ.shape)
    rows_cols = ij[on][:, ::-1]
    slack = 2 * HALF_DIAGONAL * resolution
    # (reach in cells: a clearance below upto needs an occupied cell within upto + slack)
    reach = (upto + slack) / resolution + 1.0
    d = _cell_distance(occ, rows_cols, reach) * resolution
    if movable is not None and berth > 0.0:
        movable = np.asarray(movable, bool)
        if movable.shape != occ.shape:
            raise ValueError(f"movable: shape {movable.shape} differs from the map's {occ.shape}")
        if movable.any():
            dm = _cell_distance(movable, rows_cols, reach + berth / resolution) * resolution
            d = np.minimum(d, dm - berth)
    out = np.zeros(len(p))
    out[on] = np.maximum(d - slack, 0.0)
    return np.minimum(out, upto)


def _cell_centres(bounds, resolution: float, margin: float):
    origin, (rows, cols) = grid_shape(bounds, margin, resolution)
    xs = origin[0] + (np.arange(cols) + 0.5) * resolution
    ys = origin[1] + (np.arange(rows) + 0.5) * resolution
    X, Y = np.meshgrid(xs, ys)
    return origin, np.column_stack([X.ravel(), Y.ravel()]), (rows, cols)


def rasterize(distance_fn, bounds, resolution: float, margin: float = 0.5) -> ClearanceMap:
    """An occupancy clearance map from a signed distance function (N, 2) -> (N,) over
    bounds + margin (the kind of map the lidar gives).

    Cells whose centre is within half a cell's diagonal of an obstacle are occupied: every
    cell that holds a piece of one (the condition :meth:`ClearanceMap.from_occupancy`'s bound
    needs).
    """
    origin, pts, shape = _cell_centres(bounds, resolution, margin)
    d = np.asarray(distance_fn(pts)).reshape(shape)
    return ClearanceMap.from_occupancy(d <= HALF_DIAGONAL * resolution, origin, resolution)


def sample_distance(distance_fn, bounds, resolution: float, margin: float = 0.5) -> ClearanceMap:
    """A clearance map of known geometry: the signed distance function (N, 2) -> (N,) (the
    true Euclidean distance to the obstacles' surface, 1-Lipschitz) sampled at the cell
    centres over bounds + margin, slack 0.71 cells instead of the occupancy map's 1.42 plus
    the occupancy's own growth of the obstacles (up to 0.71 cells)."""
    origin, pts, shape = _cell_centres(bounds, resolution, margin)
    return ClearanceMap.from_distance(
        np.asarray(distance_fn(pts)).reshape(shape), origin, resolution
    )


def reachable(cmap: ClearanceMap, start: np.ndarray, goal: np.ndarray, threshold: float) -> bool:
    """Whether start and goal lie in one connected region of cells with clearance > threshold."""
    free = cmap.distance - cmap.slack > threshold
    labels, _ = ndimage.label(free)
    ij = np.floor((np.array([start, goal]) - cmap.origin) / cmap.resolution).astype(int)
    h, w = free.shape
    if np.any(ij < 0) or np.any(ij[:, 0] >= w) or np.any(ij[:, 1] >= h):
        return False
    a, b = labels[ij[0, 1], ij[0, 0]], labels[ij[1, 1], ij[1, 0]]
    return bool(a and a == b)
