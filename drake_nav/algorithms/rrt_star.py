"""The paper's path generator (Algorithm 1): informed RRT* with clearance and turn checks,
then a parametric spline. Pure numpy/scipy; the tree itself is :mod:`rrt_tree`.

Steps (one function each; docs/planner.md maps them to Algorithm 1's lines):

1. :class:`ClearanceMap` — distance (m) from any point to the nearest occupied cell, from an
   occupancy grid (``scipy.ndimage.distance_transform_edt``) or known geometry; a lower bound
   on the true clearance.
2. :func:`reachable` — a flood fill of the cells with enough clearance: a goal walled off is
   ``no_path`` at once, never a long search.
3. :func:`_first_pass` — RRT* (:func:`rrt_tree.grow`) at the low density over a box around
   start and goal, widened and densified, the same tree growing on, until it joins the goal:
   its path, shortcut under the same checks, gives ``c_best``.
4. :func:`sample_ellipse`, :class:`_InformedSet` — uniform samples *inside* the informed
   ellipse with foci start and goal (the paper writes ``x0^2 + y0^2 = 1``, the boundary; the
   disc is sampled with ``r = sqrt(U)``), transformed by Algorithm 1's matrix.
5. :func:`_informed_pass` — a tree of ``pi a b * density`` nodes sampled in that set; the goal
   joined with the same checks, the path tracked back from it.
6. :func:`_smooth_routes` — the paths shortcut, then :func:`smooth_path` (a
   ``scipy.interpolate.splprep`` spline that keeps the clearance and a curvature <=
   kappa_max) or :func:`fillet_path`; resampled at fixed spacing with heading, curvature and
   arc length. :func:`plan_path` runs them; every path it returns comes from a tree
   (``PlanResult.source``).

Beyond the paper (each a PlannerParams switch; ``PlannerParams.as_paper()`` is Algorithm 1 as
written): ``informed_rounds`` — several informed passes, each its own tree in the informed set
of the best path so far; ``geodesic_informed`` — :class:`GeodesicBound`: the informed set cut
from the ellipse ``|x - s| + |x - g| <= c_best`` to ``g(x) + h(x) <= c_best`` with g, h lower
bounds of the geodesic distances around obstacles; ``geodesic_levels`` — that set grown over
each pass from the bound's shortest corridor; ``shrink_informed`` — c_best following the
tree's path; ``sample_budget`` — samples per plan; ``grid_route`` (for comparison only) —
:func:`grid_routes`: shortest 16-neighbour grid paths (Dijkstra, ``scipy.sparse.csgraph``) as
candidates; :func:`grid_plan` returns them alone (the benchmark's reference).
"""

import dataclasses as dc
import functools
import itertools
import math
import time

import numpy as np
from scipy import interpolate, ndimage, sparse
from scipy.sparse import csgraph

from drake_nav.algorithms.kinematics import wrap_angle
from drake_nav.algorithms.rrt_tree import (
    HALF_DIAGONAL,
    STALL_ATTEMPTS,
    STEER_TURN,
    ScalarClearance,
    Tree,
    connect_goal,
    grow,
)
from drake_nav.messages import PATH_SOURCES

__all__ = [
    "SOURCES",
    "STALL_ATTEMPTS",
    "STEER_TURN",
    "ClearanceMap",
    "GeodesicBound",
    "PlanResult",
    "Tree",
    "fillet_path",
    "grid_plan",
    "grid_routes",
    "length_bound",
    "plan_path",
    "rasterize",
    "reachable",
    "rrt_star",
    "sample_distance",
    "sample_ellipse",
    "shortcut_path",
    "smooth_path",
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

    def clearance(self, points: np.ndarray) -> np.ndarray:
        p = np.atleast_2d(np.asarray(points, float))
        ij = np.floor((p - self.origin) / self.resolution).astype(np.int64) + 1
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


def _cell_centres(bounds, resolution: float, margin: float):
    x0, y0, x1, y1 = bounds
    origin = np.array([x0 - margin, y0 - margin])
    cols = int(np.ceil((x1 - x0 + 2 * margin) / resolution))
    rows = int(np.ceil((y1 - y0 + 2 * margin) / resolution))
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


#: Cap on the cells of the geodesic grid (coarsened in whole map cells to stay under it).
GEODESIC_MAX_CELLS = 60000

#: Cap on the cells of the geodesic bound's grid (an optimistic bound needs less detail).
BOUND_MAX_CELLS = 15000

#: 16-neighbour moves (di, dj) of the geodesic grid (the other half by symmetry).
_MOVES = ((0, 1), (1, 0), (1, 1), (1, -1), (1, 2), (2, 1), (1, -2), (2, -1))

#: The cells (offsets from its start cell) a knight's move crosses between its two ends.
_CROSSED = {
    (1, 2): ((0, 1), (1, 1)),
    (1, -2): ((0, -1), (1, -1)),
    (2, 1): ((1, 0), (1, 1)),
    (2, -1): ((1, 0), (1, -1)),
}

#: Worst-case ratio of a 16-neighbour grid path to the straight line it follows in free space:
#: 1 / cos(26.57 deg / 2), the widest angle between two moves is atan(1/2).
_GRID_STRETCH = 1.0 / math.cos(math.atan(0.5) / 2.0)


@dc.dataclass(frozen=True)
class _GeoGrid:
    """A coarse 16-neighbour grid over a clearance map: its edges and their clearance.

    Cells are k x k map cells (k the smallest that keeps the cells under max_cells), with the
    largest (optimistic) or smallest clearance of the map cells under them. Each edge joins
    two cells (one direction per pair: Dijkstra runs undirected) and carries its length and
    the smaller clearance of its two cells; the start's and goal's cells count as free.
    """

    res: float  # m
    shape: tuple[int, int]
    origin: np.ndarray  # (2,) m
    cols: np.ndarray  # (E,) flat cell index each edge leads to, in CSR order
    indptr: np.ndarray  # (cells + 1,) CSR row pointers (edges from each cell)
    length: np.ndarray  # (E,) m
    clear: np.ndarray  # (E,) m
    ends: list  # flat indices of the start and goal cells

    @classmethod
    def over(cls, cmap, start, goal, floor, max_cells, optimistic) -> "_GeoGrid":
        """Edges between cells whose clearance exceeds floor (m)."""
        h, w = cmap.distance.shape
        k = 1
        while math.ceil(h / k) * math.ceil(w / k) > max_cells:
            k += 1
        hh, ww = math.ceil(h / k), math.ceil(w / k)
        padded = np.full((hh * k, ww * k), -np.inf if optimistic else np.inf)
        padded[:h, :w] = cmap.distance
        blocks = padded.reshape(hh, k, ww, k)
        pooled = blocks.max(axis=(1, 3)) if optimistic else blocks.min(axis=(1, 3))
        res = cmap.resolution * k
        clear = pooled - cmap.slack
        ends = np.floor((np.array([start, goal], float) - cmap.origin) / res).astype(np.int64)
        ends = np.clip(ends, 0, [ww - 1, hh - 1])
        clear[ends[:, 1], ends[:, 0]] = np.inf
        idx = np.arange(hh * ww).reshape(hh, ww)
        rows, cols, length, edge_clear = [], [], [], []
        for di, dj in _MOVES:
            j0, j1 = max(0, -dj), ww - max(0, dj)
            a = (slice(0, hh - di), slice(j0, j1))
            b = (slice(di, hh), slice(j0 + dj, j1 + dj))
            c = np.minimum(clear[a], clear[b])
            # A knight's move (1, 2) crosses two more cells between its ends (a diagonal
            # only touches its side cells' shared corner): its clearance is theirs too. Not
            # for an optimistic grid, a lower bound: there a path may pass those cells by.
            for mi, mj in () if optimistic else _CROSSED.get((di, dj), ()):
                c = np.minimum(c, clear[mi : hh - di + mi, j0 + mj : j1 + mj])
            ok = c > floor
            rows.append(idx[a][ok])
            cols.append(idx[b][ok])
            length.append(np.full(int(ok.sum()), math.hypot(di, dj) * res))
            edge_clear.append(c[ok])
        flat = [int(idx[ends[0, 1], ends[0, 0]]), int(idx[ends[1, 1], ends[1, 0]])]
        cat = np.concatenate
        rows, cols = cat(rows), cat(cols)
        # Edges in CSR order once: each graph() only fills in the weights.
        order = np.argsort(rows, kind="stable")
        indptr = np.concatenate([[0], np.cumsum(np.bincount(rows, minlength=hh * ww))])
        return cls(
            float(res),
            (hh, ww),
            np.asarray(cmap.origin, float),
            cols[order],
            indptr,
            cat(length)[order],
            cat(edge_clear)[order],
            flat,
        )

    def graph(self, threshold: float, room: float = 0.0) -> sparse.csr_matrix:
        """The edges whose cells clear threshold (m); with room > 0, an edge with less than
        threshold + room costs up to twice its length (linearly, at the threshold): a
        costmap's inflation, so the shortest path keeps away from obstacles where that costs
        little. Edges that do not clear it weigh inf (no path crosses them)."""
        weight = np.where(self.clear > threshold, self.length, np.inf)
        if room > 0.0:
            weight = weight * (1.0 + np.clip((threshold + room - self.clear) / room, 0, 1))
        n = self.shape[0] * self.shape[1]
        return sparse.csr_matrix((weight, self.cols, self.indptr), shape=(n, n))

    def centres(self, flat: np.ndarray) -> np.ndarray:
        i, j = np.divmod(np.asarray(flat), self.shape[1])
        return self.origin + (np.column_stack([j, i]) + 0.5) * self.res


def grid_routes(
    cmap: ClearanceMap,
    start: np.ndarray,
    goal: np.ndarray,
    variants,
    max_cells: int = GEODESIC_MAX_CELLS,
) -> list:
    """The shortest 16-neighbour grid path start -> goal for each (threshold, room) in
    variants (m): its cells all clear threshold, and with room > 0 edges with less clearance
    than threshold + room cost more (up to twice their length), so the route keeps that room
    where a small detour gives it. Each route is (K, 2) cell centres with the ends replaced
    by start and goal, or None if cut off. Cells are the map's where they fit in max_cells
    (else coarser, each with the smallest clearance under it).

    A route is only a candidate: :func:`plan_path` keeps it only after the same clearance
    and turn checks as the tree's edges.
    """
    floor = min(t for t, _ in variants)
    grid = _GeoGrid.over(cmap, start, goal, floor, max_cells, optimistic=False)
    out = []
    for threshold, room in variants:
        dist, pred = csgraph.dijkstra(
            grid.graph(threshold, room),
            directed=False,
            indices=grid.ends[1],
            return_predecessors=True,
        )
        if not np.isfinite(dist[grid.ends[0]]):
            out.append(None)
            continue
        chain = [grid.ends[0]]
        while chain[-1] != grid.ends[1]:
            chain.append(int(pred[chain[-1]]))
        pts = grid.centres(np.array(chain[1:-1], np.int64))
        out.append(np.vstack([start, pts.reshape(-1, 2), goal]))
    return out


@dc.dataclass(frozen=True)
class GeodesicBound:
    """A lower bound on the length of any path start -> x -> goal through free space.

    Beyond the paper: its informed set is the ellipse ``|x - start| + |x - goal| <= c_best``,
    the set of points a path shorter than c_best can visit when obstacles are ignored. With
    obstacles a tighter bound is the geodesic one, ``g(x) + h(x) <= c_best`` (g, h the shortest
    distances from start and goal that keep the clearance): around walls and blocks it keeps
    only the corridors a short path can use. Here g and h come from Dijkstra
    (``scipy.sparse.csgraph``) on a coarse 16-neighbour grid whose cells are free where any
    cell of the clearance map under them is (optimistic), scaled down by the grid's worst
    stretch and less ``3 * resolution`` for the cell sizes: the bound errs low, so the pruned
    set keeps every path shorter than c_best that the planner's checks admit.

    ``via`` is the bound per cell (inf where the cell is occupied or cut off).
    """

    origin: np.ndarray  # (2,) m, corner of cell (0, 0)
    resolution: float  # m, coarse cell size
    via: np.ndarray  # (H, W) m, lower bound on start -> cell -> goal

    @classmethod
    def build(
        cls,
        cmap: ClearanceMap,
        start: np.ndarray,
        goal: np.ndarray,
        threshold: float,
        max_cells: int = BOUND_MAX_CELLS,
    ) -> "GeodesicBound":
        """Dijkstra from start and goal over cells with clearance > threshold (m)."""
        grid = _GeoGrid.over(cmap, start, goal, threshold, max_cells, optimistic=True)
        dist = csgraph.dijkstra(grid.graph(threshold), directed=False, indices=grid.ends)
        via = (dist[0] + dist[1]).reshape(grid.shape) / _GRID_STRETCH - 3.0 * grid.res
        return cls(np.asarray(cmap.origin, float), grid.res, np.maximum(via, 0.0))

    @property
    def shortest(self) -> float:
        """m, the bound's minimum: no path from start to goal is shorter."""
        return float(np.min(self.via))

    def bound(self, points: np.ndarray) -> np.ndarray:
        """(N,) m: the bound at each point (inf outside the grid)."""
        p = np.atleast_2d(np.asarray(points, float))
        ij = np.floor((p - self.origin) / self.resolution).astype(np.int64)
        h, w = self.via.shape
        inside = (ij[:, 0] >= 0) & (ij[:, 0] < w) & (ij[:, 1] >= 0) & (ij[:, 1] < h)
        out = np.full(len(p), np.inf)
        out[inside] = self.via[ij[inside, 1], ij[inside, 0]]
        return out

    def cells_within(self, limit: float) -> np.ndarray:
        """(K, 2) corners of the cells whose bound is <= limit (m)."""
        i, j = np.nonzero(self.via <= limit)
        return self.origin + np.column_stack([j, i]) * self.resolution

    def sampler(self, rng: np.random.Generator, limit: float):
        """callable(n) -> (n, 2) points uniform over the cells whose bound is <= limit."""
        corners = self.cells_within(limit)
        if len(corners) == 0:
            raise ValueError(f"limit: {limit} m is below the bound's minimum {self.shortest} m")

        def draw(n: int) -> np.ndarray:
            pick = rng.integers(0, len(corners), n)
            return corners[pick] + rng.uniform(0.0, self.resolution, (n, 2))

        return draw


def sample_ellipse(
    rng: np.random.Generator, start: np.ndarray, goal: np.ndarray, c_best: float, n: int
) -> np.ndarray:
    """n points uniform inside the informed ellipse (paper Algorithm 1).

    [x y]^T = R(start->goal) diag(c_best / 2, sqrt(c_best^2 - c_min^2) / 2) [x0 y0]^T + centre,
    with (x0, y0) uniform in the unit disc (r = sqrt(U), angle 2 pi U).
    """
    start, goal = np.asarray(start, float), np.asarray(goal, float)
    d = goal - start
    c_min = float(np.linalg.norm(d))
    c_best = max(float(c_best), c_min)
    u = d / c_min if c_min > 1e-12 else np.array([1.0, 0.0])
    R = np.array([[u[0], -u[1]], [u[1], u[0]]])
    L = np.diag([c_best / 2.0, np.sqrt(max(c_best**2 - c_min**2, 0.0)) / 2.0])
    r = np.sqrt(rng.uniform(0.0, 1.0, n))
    th = rng.uniform(0.0, 2 * np.pi, n)
    disc = np.column_stack([r * np.cos(th), r * np.sin(th)])
    return disc @ (R @ L).T + (start + goal) / 2.0


def rrt_star(
    start_pose: np.ndarray,
    goal: np.ndarray,
    cmap: ClearanceMap,
    sampler,
    budget: int,
    *,
    max_edge: float,
    dis_th: float,
    angle_th: float,
    end_threshold: tuple[float, float] | None = None,
    max_attempts: int | None = None,
    free_root: bool = False,
) -> tuple[Tree, int]:
    """Grow an RRT* tree of ``budget`` nodes from the start pose, then connect the goal.

    Args:
        start_pose: [x, y, yaw] of the robot.
        goal: (2,) m.
        cmap: the clearance map.
        sampler: callable(n) -> (n, 2) samples (drawn in batches).
        budget: number of nodes to add (the paper's area x density).
        max_edge: m, the largest edge.
        dis_th: m, clearance every edge keeps (robot radius + margin).
        angle_th: rad, the largest turn between consecutive edges.
        end_threshold: (start, goal) clearance thresholds for the edges that touch them (a
            robot parked near a wall may leave it), default dis_th.
        max_attempts: cap on samples drawn (default 20 x budget); see :func:`grow`.
        free_root: edges out of the root may leave in any direction.

    Returns:
        the tree and the index of the goal node (-1 if the goal could not be connected).
    """
    ends = end_threshold or (dis_th, dis_th)
    look = ScalarClearance(cmap)
    start = np.asarray(start_pose[:2], float)
    tree = Tree(start, float(start_pose[2]), look.at(*start), max_edge, budget + 2)
    checks = dict(max_edge=max_edge, angle_th=angle_th, free_root=free_root)
    grow(
        tree,
        look,
        sampler,
        budget,
        goal,
        dis_th=dis_th,
        end_threshold=ends,
        max_attempts=max_attempts,
        **checks,
    )
    return tree, connect_goal(tree, look, goal, th_goal=ends[1], **checks)


#: The kinds of path a plan returns (PlanResult.source; messages.PATH_SOURCES): the tree's
#: path after the first, low-density pass or after an informed pass (Algorithm 1), or a grid
#: route (``planner.grid_route``, beyond the paper, off by default).
SOURCES = PATH_SOURCES


@dc.dataclass(frozen=True)
class _Route:
    """A route found by a pass or on the grid: where it came from and its shortcut."""

    chain: np.ndarray  # (K, 2) the tree's path or the grid route's cell chain
    short: np.ndarray  # (J, 2) its shortcut under the tree's checks at threshold
    threshold: float  # m, dis_th, or more for a grid route that keeps more
    raw: np.ndarray  # (L, 2) the path reported as raw (a tree's path; a grid route's shortcut)
    source: str  # one of SOURCES

    @property
    def length(self) -> float:
        return _length(self.short)


@dc.dataclass
class PlanResult:
    """What :func:`plan_path` produced."""

    status: str  # ok, no_path, start_in_obstacle, goal_in_obstacle
    reason: str
    raw: np.ndarray  # (K, 2) the path the smoothed one was made from (empty unless ok)
    smooth: dict | None  # x, y, theta, curvature, s arrays (None unless ok)
    trees: list  # the first pass's tree, then each informed round's (for plots)
    c_best: float  # m, the first path's length after its shortcut (inf if none)
    ellipse: tuple | None  # (centre, a, b, angle) of the first round's informed ellipse
    nodes_used: int  # nodes of every tree
    first_path_time: float | None = None  # s of wall time until the first pass found a path
    source: str = ""  # where the smoothed path came from (SOURCES; "" unless ok)
    samples: int = 0  # samples drawn over every pass


def length_bound(
    start_pose: np.ndarray, goal: np.ndarray, cmap: ClearanceMap, params, *, robot_radius: float
) -> float:
    """m: no path :func:`plan_path` returns on ``cmap`` (same arguments) is shorter; inf where
    the goal is cut off, 0 where the start or goal lies within the robot radius (no plan).

    Its smoothed path keeps clearance above dis_th, less near a start or goal that sits nearer
    (:func:`_end_thresholds`), so the geodesic bound at the smallest of them holds."""
    start = np.asarray(start_pose[:2], float)
    goal = np.asarray(goal, float)
    c_start, c_goal = (float(c) for c in cmap.clearance(np.vstack([start, goal])))
    if min(c_start, c_goal) < robot_radius:
        return 0.0
    dis_th = robot_radius + params.clearance_margin
    th = min(_end_thresholds(dis_th, c_start, c_goal))
    return GeodesicBound.build(cmap, start, goal, th).shortest


def _end_thresholds(th: float, c_start: float, c_goal: float) -> tuple[float, float]:
    """The clearance thresholds at start and goal: th, or less where the robot or goal sits
    nearer (c_start, c_goal m: a robot parked beside a wall must still leave it)."""
    return min(th, c_start - 1e-3), min(th, c_goal - 1e-3)


@dc.dataclass
class _Problem:
    """One plan's fixed inputs and the checks every edge keeps."""

    start: np.ndarray  # (2,) m
    goal: np.ndarray  # (2,) m
    start_pose: np.ndarray  # (3,) [x, y, yaw]
    yaw: float | None  # rad, the first edge's reference heading (None: free, turn in place)
    cmap: ClearanceMap
    look: ScalarClearance
    params: object  # PlannerParams
    dis_th: float  # m
    angle_th: float  # rad
    c_start: float  # m, clearance at the start
    c_goal: float  # m, clearance at the goal
    lo: np.ndarray  # (2,) m, sampling bounds
    hi: np.ndarray  # (2,) m
    kappa_max: float  # 1/m
    rng: np.random.Generator
    free_root: bool

    def ends_for(self, th: float) -> tuple[float, float]:
        return _end_thresholds(th, self.c_start, self.c_goal)

    @functools.cached_property
    def bound(self) -> "GeodesicBound":
        """The geodesic bound at the smallest of the plan's clearance thresholds."""
        return GeodesicBound.build(self.cmap, self.start, self.goal, min(self.ends))

    @property
    def ends(self) -> tuple[float, float]:
        return self.ends_for(self.dis_th)

    def checks(self) -> dict:
        return dict(
            max_edge=self.params.max_edge, angle_th=self.angle_th, free_root=self.free_root
        )

    def grow(self, tree: Tree, sampler, nodes: int, max_attempts: int | None = None) -> int:
        return grow(
            tree,
            self.look,
            sampler,
            nodes,
            self.goal,
            max_attempts=max_attempts,
            dis_th=self.dis_th,
            end_threshold=self.ends,
            steer_turn=self.params.steer_turn,
            reachable_nearest=self.params.reachable_nearest,
            **self.checks(),
        )

    def connect(self, tree: Tree) -> int:
        return connect_goal(tree, self.look, self.goal, th_goal=self.ends[1], **self.checks())

    def shortcut(self, path: np.ndarray, th: float | None = None, strict: bool = False):
        th = self.dis_th if th is None else th
        return shortcut_path(
            path, self.yaw, self.cmap, th, self.angle_th, self.ends_for(th), strict=strict
        )

    def tree(self) -> Tree:
        """A tree rooted at the robot's pose."""
        return Tree(self.start, float(self.start_pose[2]), self.c_start, self.params.max_edge)

    def route(self, tree_path: np.ndarray, source: str) -> _Route:
        return _Route(tree_path, self.shortcut(tree_path), self.dis_th, tree_path, source)


def plan_path(
    start_pose: np.ndarray,
    goal: np.ndarray,
    cmap: ClearanceMap,
    params,
    *,
    robot_radius: float,
    kappa_max: float,
    rng: np.random.Generator,
    bounds: np.ndarray | None = None,
    turn_in_place: bool = False,
) -> PlanResult:
    """Algorithm 1: a low-density RRT* gives c_best, the informed pass grows the same tree
    inside the ellipse, the path is tracked back from the goal and smoothed.

    Args:
        start_pose: [x, y, yaw].
        goal: (2,).
        cmap: clearance map of the static obstacles.
        params: PlannerParams (densities nodes/m^2, max_edge m, margin m, angle deg, caps).
        robot_radius: m; dis_th = robot_radius + params.clearance_margin.
        kappa_max: 1/m, curvature bound of the smoothed path (w_max / v_cruise).
        rng: the planner's random stream.
        bounds: [x_min, y_min, x_max, y_max] sampling is kept within (default: the map's).
        turn_in_place: the path may leave the start in any direction (a recovery for a robot
            at rest facing an obstacle: a differential drive turns in place first); the turn
            limit holds everywhere else.
    """
    problem = _problem(
        start_pose, goal, cmap, params, robot_radius, kappa_max, rng, bounds, turn_in_place
    )
    if isinstance(problem, PlanResult):
        return problem
    clock = time.perf_counter()
    tree = problem.tree()
    grid = _grid_candidates(problem) if params.grid_route else []
    samples = _first_pass(problem, tree, stop_early=bool(grid))
    if tree.goal < 0 and not grid:
        return _no_path(
            tree,
            samples,
            "the low-density pass found no path after widening"
            if samples < params.sample_budget
            else f"the low-density pass found no path within sample_budget ({samples} samples)",
        )
    first_time = time.perf_counter() - clock  # reporting only; the budget is node counts
    # c_best: the shortest path obtained so far (the first pass's, shortcut under the same
    # checks, or a grid route's): a valid bound; the tighter it is, the smaller the ellipse.
    routes = list(grid)
    if tree.goal >= 0:
        routes.insert(0, problem.route(tree.path_to(tree.goal), "rrt_first"))
    c_best = min(r.length for r in routes)
    trees, ellipse = [tree], None
    for _ in range(params.informed_rounds):
        # Each round a tree of its own from the root, in the informed set of the best path so
        # far (a tree grown on from another pass keeps that pass's branches, which its
        # rewiring under the turn limit cannot straighten); the rounds stop where the plan's
        # samples reach sample_budget.
        left = params.sample_budget - samples
        if left <= 0:
            break
        tree = problem.tree()
        e, drawn = _informed_pass(problem, tree, min(r.length for r in routes), left)
        ellipse = ellipse or e
        samples += drawn
        trees.append(tree)
        if problem.connect(tree) >= 0:
            routes.append(problem.route(tree.path_to(tree.goal), "rrt_informed"))
    routes.sort(key=lambda r: r.length)  # stable: on a tie, the earlier pass's
    smooth, route = _smooth_routes(problem, routes)
    stats = dict(
        trees=trees,
        c_best=c_best,
        ellipse=ellipse,
        nodes_used=sum(t.n for t in trees),
        first_path_time=first_time,
        samples=samples,
    )
    if smooth is None:
        return PlanResult(
            "no_path",
            "no spline kept the clearance and curvature bounds",
            route.raw,
            None,
            **stats,
        )
    return PlanResult("ok", "", route.raw, smooth, source=route.source, **stats)


def grid_plan(
    start_pose: np.ndarray,
    goal: np.ndarray,
    cmap: ClearanceMap,
    params,
    *,
    robot_radius: float,
    kappa_max: float,
    bounds: np.ndarray | None = None,
) -> PlanResult:
    """The shortest grid routes alone (no tree): Dijkstra's routes for each of ROUTES,
    shortcut and smoothed exactly as the tree's paths are (source ``grid``). A reference for
    the planner's lengths (the benchmark's lower-bound reference), not a planner of the
    paper's."""
    problem = _problem(
        start_pose, goal, cmap, params, robot_radius, kappa_max, None, bounds, False
    )
    if isinstance(problem, PlanResult):
        return problem
    routes = sorted(_grid_candidates(problem), key=lambda r: r.length)
    if not routes:
        return PlanResult(
            "no_path",
            "no grid route keeps the checks",
            np.zeros((0, 2)),
            None,
            [],
            np.inf,
            None,
            0,
        )
    smooth, route = _smooth_routes(problem, routes)
    if smooth is None:
        return PlanResult(
            "no_path",
            "no spline kept the clearance and curvature bounds",
            route.raw,
            None,
            [],
            routes[0].length,
            None,
            0,
        )
    return PlanResult("ok", "", route.raw, smooth, [], routes[0].length, None, 0, source="grid")


def _problem(start_pose, goal, cmap, params, robot_radius, kappa_max, rng, bounds, turned):
    """The plan's inputs checked (a start or goal inside an obstacle, a goal walled off: a
    PlanResult at once, never a search) and its fixed quantities."""
    start = np.asarray(start_pose[:2], float)
    goal = np.asarray(goal, float)
    dis_th = robot_radius + params.clearance_margin
    h, w = cmap.distance.shape
    if bounds is None:
        far = cmap.origin + np.array([w, h]) * cmap.resolution
        bounds = np.array([*cmap.origin, *far])
    c_start = float(cmap.clearance(start)[0])
    c_goal = float(cmap.clearance(goal)[0])
    empty = PlanResult("", "", np.zeros((0, 2)), None, [], np.inf, None, 0)
    if c_start < robot_radius:
        return dc.replace(
            empty,
            status="start_in_obstacle",
            reason=f"start clearance {c_start:.2f} m < robot radius {robot_radius} m",
        )
    if c_goal < robot_radius:
        return dc.replace(
            empty,
            status="goal_in_obstacle",
            reason=f"goal clearance {c_goal:.2f} m < robot radius {robot_radius} m",
        )
    if not reachable(cmap, start, goal, min(_end_thresholds(dis_th, c_start, c_goal))):
        return dc.replace(
            empty, status="no_path", reason="the goal is not connected to the start in free space"
        )
    return _Problem(
        start=start,
        goal=goal,
        start_pose=np.asarray(start_pose, float),
        yaw=None if turned else float(start_pose[2]),
        cmap=cmap,
        look=ScalarClearance(cmap),
        params=params,
        dis_th=dis_th,
        angle_th=float(np.deg2rad(params.angle_th_deg)),
        c_start=c_start,
        c_goal=c_goal,
        lo=np.asarray(bounds[:2], float),
        hi=np.asarray(bounds[2:], float),
        kappa_max=kappa_max,
        rng=rng,
        free_root=turned,
    )


def _no_path(tree: Tree, samples: int, reason: str) -> PlanResult:
    return PlanResult(
        "no_path", reason, np.zeros((0, 2)), None, [tree], np.inf, None, tree.n, samples=samples
    )


def _grid_candidates(problem: _Problem) -> list:
    """Beyond the paper (``planner.grid_route``, off by default): the shortest grid routes
    (Dijkstra) for each of ROUTES, from one that keeps dis_th to ones that keep more and avoid
    grazing obstacles, each straightened under the tree's checks (strict: dropped where a
    step fails them). One that passes is a path obtained like the first pass's: a bound
    c_best, a candidate route, and the first pass need not widen to find one."""
    dis_th = problem.dis_th
    variants = [(dis_th + keep, inflation) for keep, inflation in ROUTES]
    cells_of = grid_routes(problem.cmap, problem.start, problem.goal, variants)
    out = []
    for (keep, _), cells in zip(ROUTES, cells_of, strict=True):
        if cells is None:
            continue
        th = dis_th + keep
        path = problem.shortcut(cells, th, strict=True)
        if path is not None and not any(np.array_equal(path, r.short) for r in out):
            # Its reported raw path is the checked shortcut: the cell chain need not keep
            # the turn limit.
            out.append(_Route(cells, path, th, path, "grid"))
    return out


def _first_pass(problem: _Problem, tree: Tree, stop_early: bool) -> int:
    """Algorithm 1, line 2: RRT* at the low density (``first_density``) over a box around
    start and goal, 10% of the samples at the goal (``goal_bias``). Where it finds no path
    the box is widened and the density doubled (up to FIRST_PASS_TRIES), the same tree
    growing on to the new budget (area x density, counted over the whole tree), until the
    plan's ``sample_budget`` is spent, or at once where a try left the root alone (every box
    holds the root's reach: no wider one lets it out). Returns the samples drawn; the goal
    node is ``tree.goal``."""
    p, rng = problem.params, problem.rng
    start, goal = problem.start, problem.goal
    margin, density = max(1.5, 2 * p.max_edge), p.first_density
    samples = 0
    for _ in range(FIRST_PASS_TRIES):
        box_lo = np.maximum(np.minimum(start, goal) - margin, problem.lo)
        box_hi = np.minimum(np.maximum(start, goal) + margin, problem.hi)
        area = float(np.prod(box_hi - box_lo))
        budget = int(min(p.max_nodes, max(20, np.ceil(area * density))))

        def box_sampler(n, a=box_lo, b=box_hi):
            pts = rng.uniform(a, b, (n, 2))
            pts[rng.uniform(size=n) < p.goal_bias] = goal
            return pts

        left = p.sample_budget - samples
        add = max(budget - (tree.n - 1), 0)
        samples += problem.grow(tree, box_sampler, add, min(20 * max(add, 1), left))
        if problem.connect(tree) >= 0 or stop_early or samples >= p.sample_budget:
            break  # a path (or a grid route: no need to widen), or the budget spent
        if tree.n == 1:
            break  # not one node from the root: boxed in within the turn limit, in any box
        margin, density = 2 * margin, 2 * density
    return samples


class _InformedSet:
    """Where the informed pass samples: the ellipse of Algorithm 1 (foci start and goal,
    major axis c_best) within the sampling bounds, cut (``geodesic_informed``) to where the
    geodesic bound admits a path shorter than c_best.

    :meth:`set` draws it again for another c_best: the pass moves it where
    ``geodesic_levels`` (rising from the bound's shortest corridor) or ``shrink_informed``
    (the tree's own path, as in Gammell et al.'s informed RRT*) are on; the paper keeps the
    first pass's.
    """

    def __init__(self, problem: _Problem, c_best: float, geo: "GeodesicBound | None"):
        self.problem, self.geo = problem, geo
        start, goal = problem.start, problem.goal
        self.c_min = float(np.linalg.norm(goal - start))
        self.centre = (start + goal) / 2.0
        d = goal - start
        self.u = d / self.c_min if self.c_min > 1e-12 else np.array([1.0, 0.0])
        self.set(c_best)

    def set(self, c_best: float) -> None:
        self.c_best = float(c_best)
        self.a = self.c_best / 2.0
        self.b = math.sqrt(max(self.c_best**2 - self.c_min**2, 0.0)) / 2.0
        cells = int(np.count_nonzero(self.geo.via <= c_best)) if self.geo is not None else 0
        self.cells = cells
        # Cells are squares: the ellipse is grown by one for them (where c_best ~ c_min it
        # is a sliver no cell lies inside).
        self.slack = self.geo.resolution if cells else 1e-9
        self._cells = self.geo.sampler(self.problem.rng, c_best) if cells else None

    def usable(self, pts: np.ndarray) -> np.ndarray:
        """Inside the bounds and the ellipse grown by the slack."""
        rel = pts - self.centre
        along, across = rel @ self.u, rel @ np.array([-self.u[1], self.u[0]])
        a, b = self.a + self.slack, self.b + self.slack
        inside = (along / a) ** 2 + (across / b) ** 2 <= 1.0
        return np.all((pts >= self.problem.lo) & (pts <= self.problem.hi), axis=1) & inside

    def _draw(self, n: int) -> np.ndarray:
        if self._cells is not None:
            return self._cells(n)
        p = self.problem
        return sample_ellipse(p.rng, p.start, p.goal, self.c_best, n)

    def area(self) -> float:
        """m^2, the set's area (the share of the drawn points that are usable, at least 5%)."""
        share = max(float(np.mean(self.usable(self._draw(2000)))), 0.05)
        whole = self.cells * self.geo.resolution**2 if self.cells else np.pi * self.a * self.b
        return whole * share

    def __call__(self, n: int) -> np.ndarray:
        out = np.zeros((0, 2))
        for _ in range(1000):
            pts = self._draw(2 * n)
            out = np.vstack([out, pts[self.usable(pts)]])
            if len(out) >= n:
                break
        return out[:n]


def _informed_pass(problem: _Problem, tree: Tree, c_best: float, max_samples: int):
    """Algorithm 1, lines 4-9: the tree grows by area x ``density`` nodes (the area of the
    informed set of c_best), sampled inside that set, drawing at most ``max_samples``.
    Returns the ellipse (centre, a, b, angle) and the samples drawn.

    Beyond the paper, the set follows the search (each a PlannerParams switch):
    ``shrink_informed`` — c_best is the tree's own path to the goal once it is shorter (the
    goal is joined after every batch of samples); ``geodesic_levels`` — the set grows over
    the pass from the geodesic bound's shortest corridor (LEVEL_START x its length) to
    c_best, so the tree is dense in the corridors of the shortest paths before it spreads to
    the longer ones.
    """
    p = problem.params
    start, goal = problem.start, problem.goal
    geo = problem.bound if p.geodesic_informed else None
    informed = _InformedSet(problem, c_best, geo)
    budget = int(min(p.max_nodes, max(20, np.ceil(informed.area() * p.density))))
    angle = float(np.arctan2(goal[1] - start[1], goal[0] - start[0]))
    ellipse = ((start + goal) / 2.0, informed.a, informed.b, angle)
    root_n = tree.n
    levels = p.geodesic_levels and geo is not None
    lowest = min(LEVEL_START * geo.shortest, c_best) if levels else c_best
    best = c_best

    def sampler(n: int) -> np.ndarray:
        nonlocal best
        if p.shrink_informed and problem.connect(tree) >= 0:
            best = min(best, tree.cst[tree.goal])
        level = best
        if levels:
            grown = min((tree.n - root_n) / budget, 1.0)
            level = min(best, lowest + (best - lowest) * grown)
        if abs(level - informed.c_best) > SHRINK_STEP * informed.c_best:
            informed.set(level)
        return informed(n)

    return ellipse, problem.grow(tree, sampler, budget, min(20 * budget, max_samples))


def _smooth_routes(problem: _Problem, routes: list) -> tuple[dict | None, _Route]:
    """The paper's spline interpolation (beyond it: of the shortcut route, with fillets as a
    fallback), over the routes from the shortest: (smoothed path or None, its route)."""
    cmap, yaw, angle_th, dis_th = problem.cmap, problem.yaw, problem.angle_th, problem.dis_th
    ends, kappa_max, spacing = problem.ends, problem.kappa_max, problem.params.path_spacing

    # Shortcuts keep a little more than dis_th (SMOOTHING_ROOM): a greedy shortcut grazes the
    # obstacles at its threshold, and the spline or fillet needs room to round its corners.
    # Each route is compared after shortcutting (a tree path's zigzag says little about the
    # route): the shorter route first, the others where its corners leave a spline no room.
    def group(r: _Route):
        """(roomy length, candidates (route, path to smooth)): the route shortcut with room,
        without, not at all."""
        roomy = shortcut_path(
            r.chain,
            yaw,
            cmap,
            r.threshold + SMOOTHING_ROOM,
            angle_th,
            problem.ends_for(r.threshold),
        )
        return _length(roomy), [(r, roomy), (r, r.short), (r, r.chain)]

    # The routes near the shortest are grouped now; a longer one only if every nearer one
    # fails to smooth (its shortcuts are most of the cost on a long grid chain).
    near = routes[0].length * (1.0 + ROOM_TOLERANCE) ** 2
    groups = [group(r) for r in routes if r.length <= near]
    later = (group(r) for r in routes if r.length > near)
    groups.sort(key=lambda g: g[0])  # stable
    # Among the routes within ROOM_TOLERANCE of the shortest, the roomiest first (1 cm
    # steps; a path that grazes obstacles at dis_th leaves the robot no slack in closed
    # loop, where the GVO may push it off the path toward them).
    shortest = groups[0][0]
    roomiest = max(
        (g for g in groups if g[0] <= shortest * (1.0 + ROOM_TOLERANCE)),
        key=lambda g: np.floor(_min_clearance(g[1][0][1], cmap, ends) * 100.0),
    )
    groups.remove(roomiest)
    groups.insert(0, roomiest)
    for _, candidates in itertools.chain(groups, later):
        # A route's splines, then its fillets (straight lines and arcs: the curvature bound by
        # construction), before a longer route's.
        unique = []
        for route, candidate in candidates:
            if not any(np.array_equal(candidate, c) for _, c in unique):
                unique.append((route, candidate))
        for route, candidate in unique:
            smooth = smooth_path(candidate, cmap, dis_th, kappa_max, spacing, ends)
            if smooth is not None:
                return smooth, route
        for route, candidate in unique:
            # Nodes merged where the fillets do not fit otherwise (merging moves the path).
            for merge in (FILLET_MERGE, None):
                out = fillet_path(candidate, 1.05 / kappa_max, spacing, merge)
                if out is not None and _path_ok(out, cmap, dis_th, kappa_max, ends):
                    return out, route
    return None, groups[0][1][0][0]


def _min_clearance(path: np.ndarray, cmap: ClearanceMap, ends) -> float:
    """m, the smallest clearance along a polyline (every 5 cm) beyond 0.5 m of its ends
    (near start and goal the thresholds relax: the robot may be parked close to a wall)."""
    path = np.asarray(path, float)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    inner = np.arange(0.5, s[-1] - 0.5, 0.05)
    if len(inner) == 0:
        return np.inf
    pts = np.column_stack([np.interp(inner, s, path[:, 0]), np.interp(inner, s, path[:, 1])])
    return float(np.min(cmap.clearance(pts)))


def _length(path: np.ndarray) -> float:
    return float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))


def shortcut_path(
    raw: np.ndarray,
    yaw: float | None,
    cmap: ClearanceMap,
    dis_th: float,
    angle_th: float,
    end_threshold: tuple[float, float] | None = None,
    strict: bool = False,
) -> np.ndarray | None:
    """Greedy shortcutting of the tree's path under the same checks.

    From each kept node, jump to the farthest later node whose segment keeps the clearance and
    whose turns (into the segment, and out of it toward the next node) stay under angle_th; the
    first turn is against the robot's yaw (None: free, the robot turns in place first). The
    tree's few hundred nodes leave a zigzag that
    this straightens before the spline (beyond the paper, which smooths the tree's path).

    A tree's path passes the checks already, so the next node is always a way on. With
    ``strict`` (a path from elsewhere, e.g. :func:`grid_routes`) that step is checked too, and
    None is returned where no later node passes.
    """
    pts = np.asarray(raw, float)
    if len(pts) <= 2:
        return pts
    th_start, th_goal = end_threshold or (dis_th, dis_th)
    out = [pts[0]]
    i, heading = 0, yaw
    last = len(pts) - 1
    step = np.diff(pts, axis=0)
    step_angle = np.arctan2(step[:, 1], step[:, 0])  # raw node j -> j + 1

    def farthest(i: int, heading: float | None, among: np.ndarray) -> int:
        """The farthest of the later nodes ``among`` (descending) that passes, or -1: in
        batches of growing size (a long route's farthest visible node is rarely among the
        nearest), turns first, then segments."""
        size = 32
        while len(among):
            js, among = among[:size], among[size:]
            size *= 4
            v = pts[js] - pts[i]
            ang = np.arctan2(v[:, 1], v[:, 0])
            ok = np.ones(len(js), bool)
            if heading is not None:
                ok &= np.abs(wrap_angle(ang - heading)) < angle_th
            inner = js < last
            ok[inner] &= np.abs(wrap_angle(step_angle[js[inner]] - ang[inner])) < angle_th
            cand = np.flatnonzero(ok)
            if len(cand) == 0:
                continue
            thr = np.where(js[cand] == last, th_goal, dis_th)
            if i == 0:
                thr = np.full(len(cand), th_start)
            free = cmap.segments_free(np.repeat(pts[i][None], len(cand), 0), pts[js[cand]], thr)
            if free.any():
                return int(js[cand[np.argmax(free)]])
        return -1

    while i < last:
        chosen = farthest(i, heading, np.arange(last, i if strict else i + 1, -1))
        if chosen < 0 and not strict:
            chosen = i + 1
        if chosen < 0:
            return None
        v = pts[chosen] - pts[i]
        heading = float(np.arctan2(v[1], v[0]))
        out.append(pts[chosen])
        i = chosen
    return np.array(out)


def fillet_path(
    pts: np.ndarray, radius: float, spacing: float, merge: float | None = None
) -> dict | None:
    """The polyline with each corner replaced by a circular arc of ``radius`` (a fillet).

    Curvature is 0 on the straights and 1 / radius on the arcs, so the curvature bound holds
    by construction; the arc cuts inside each corner by ``radius (1 / cos(turn / 2) - 1)``.
    Nodes closer than ``merge`` (m; default a fillet's reach at a 60 degree turn, x 1.25) to
    the last kept one are dropped first (the tree's steered nodes can be very close; dropping
    one moves the path off it). Returns None when a fillet does not fit between its
    neighbours.
    """
    p = np.asarray(pts, float)
    if merge is None:
        merge = 2.5 * radius * np.tan(np.pi / 6)
    merged = [p[0]]
    for q in p[1:-1]:
        if np.linalg.norm(q - merged[-1]) >= merge:
            merged.append(q)
    merged.append(p[-1])
    p = np.array(merged)
    keep = np.concatenate([[True], np.linalg.norm(np.diff(p, axis=0), axis=1) > 1e-6])
    p = p[keep]
    if len(p) < 2:
        return None
    pieces = []  # (kind, data): ("line", (a, b)) or ("arc", (centre, r, a0, a1))
    cursor = p[0]
    for i in range(1, len(p) - 1):
        d_in, d_out = p[i] - p[i - 1], p[i + 1] - p[i]
        u_in, u_out = d_in / np.linalg.norm(d_in), d_out / np.linalg.norm(d_out)
        turn = float(wrap_angle(np.arctan2(u_out[1], u_out[0]) - np.arctan2(u_in[1], u_in[0])))
        if abs(turn) < 1e-6:
            continue
        tangent = radius * np.tan(abs(turn) / 2)
        if (
            tangent > np.linalg.norm(p[i] - cursor) + 1e-9
            or tangent > 0.5 * np.linalg.norm(d_out) + 1e-9
        ):
            return None
        t_in, t_out = p[i] - u_in * tangent, p[i] + u_out * tangent
        normal = np.array([-u_in[1], u_in[0]]) * np.sign(turn)
        centre = t_in + normal * radius
        a0 = np.arctan2(*(t_in - centre)[::-1])
        pieces.append(("line", (cursor, t_in)))
        pieces.append(("arc", (centre, radius, a0, turn)))
        cursor = t_out
    pieces.append(("line", (cursor, p[-1])))
    xs, ys, th, kappa = [], [], [], []
    for kind, data in pieces:
        if kind == "line":
            a, b = data
            n = max(int(np.ceil(np.linalg.norm(b - a) / 0.005)), 1)
            t = np.linspace(0, 1, n, endpoint=False)
            xs.append(a[0] + (b[0] - a[0]) * t)
            ys.append(a[1] + (b[1] - a[1]) * t)
            th.append(np.full(n, np.arctan2(b[1] - a[1], b[0] - a[0])))
            kappa.append(np.zeros(n))
        else:
            c, r, a0, turn = data
            n = max(int(np.ceil(abs(turn) * r / 0.005)), 2)
            ang = a0 + turn * np.linspace(0, 1, n, endpoint=False)
            xs.append(c[0] + r * np.cos(ang))
            ys.append(c[1] + r * np.sin(ang))
            th.append(ang + np.sign(turn) * np.pi / 2)
            kappa.append(np.full(n, np.sign(turn) / r))
    x = np.concatenate([*xs, [p[-1, 0]]])
    y = np.concatenate([*ys, [p[-1, 1]]])
    theta = np.concatenate([*th, [th[-1][-1]]])
    curv = np.concatenate([*kappa, [0.0]])
    s_dense = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    n = max(int(np.ceil(s_dense[-1] / spacing)), 1)
    s = np.linspace(0.0, s_dense[-1], n + 1)
    idx = np.clip(np.searchsorted(s_dense, s), 0, len(x) - 1)
    return dict(
        x=np.interp(s, s_dense, x),
        y=np.interp(s, s_dense, y),
        theta=np.unwrap(theta)[idx] if len(theta) else theta,
        curvature=curv[idx],
        s=s,
    )


#: Tries of the first pass, each with a box twice as wide and twice the density (the tree
#: grows on: a try costs the nodes it adds).
FIRST_PASS_TRIES = 6

#: The informed set is drawn again once its c_best (``shrink_informed``, ``geodesic_levels``)
#: moved this fraction from the c_best it was drawn for.
SHRINK_STEP = 0.01

#: The first level of ``geodesic_levels``: this times the geodesic bound's shortest path (the
#: bound errs low, by the grid's stretch and three cells).
LEVEL_START = 1.05

#: The grid routes tried, (keep, inflation) m: the straightened route keeps dis_th + keep,
#: and so do its cells and the steps between them; edges with less than that + inflation cost
#: more (see :func:`grid_routes`). From the shortest, which may hug corners too closely for a
#: spline, to ones that keep away from obstacles.
ROUTES = ((0.0, 0.0), (0.0, 0.1), (0.05, 0.1), (0.1, 0.2))

#: Routes at most this fraction longer than the shortest candidate may be taken for more
#: clearance.
ROOM_TOLERANCE = 0.02

#: m, nodes closer than this are merged before the first fillet tried.
FILLET_MERGE = 0.02

#: m of extra clearance the shortcut path keeps, so that smoothing can round its corners.
SMOOTHING_ROOM = 0.05

#: A smoothing spline's start and goal weigh this many times the points between.
END_WEIGHT = 100.0

#: m, the farthest a smoothing spline's ends may lie from the start and goal.
END_TOLERANCE = 0.005


def _resample(tck, length_hint: float, spacing: float, u_max: float = 1.0):
    """Dense evaluation of a spline, then resampling at fixed arc-length spacing."""
    n_dense = max(int(np.ceil(length_hint / 0.005)), 50)
    u = np.linspace(0.0, u_max, n_dense)
    x, y = interpolate.splev(u, tck)
    seg = np.hypot(np.diff(x), np.diff(y))
    s_dense = np.concatenate([[0.0], np.cumsum(seg)])
    total = s_dense[-1]
    n = max(int(np.ceil(total / spacing)), 1)
    s = np.linspace(0.0, total, n + 1)
    uu = np.interp(s, s_dense, u)
    x, y = interpolate.splev(uu, tck)
    dx, dy = interpolate.splev(uu, tck, der=1)
    ddx, ddy = interpolate.splev(uu, tck, der=2)
    speed = np.maximum(np.hypot(dx, dy), 1e-12)
    curvature = (dx * ddy - dy * ddx) / speed**3
    theta = np.arctan2(dy, dx)
    return dict(x=np.asarray(x), y=np.asarray(y), theta=theta, curvature=curvature, s=s)


def smooth_path(
    raw: np.ndarray,
    cmap: ClearanceMap,
    dis_th: float,
    kappa_max: float,
    spacing: float,
    end_threshold: tuple[float, float] | None = None,
) -> dict | None:
    """A smoothing spline through the raw path that keeps clearance and curvature.

    Tries ``scipy.interpolate.splprep`` with decreasing smoothing (from a fit that may stray
    a few centimetres from the raw path down to one through every node); the first spline whose
    samples (every 1 cm) keep clearance > dis_th (end_threshold near the ends) and
    |curvature| <= kappa_max wins. Returns x, y, theta, curvature, s at ``spacing``, or None.
    """
    pts = np.asarray(raw, float)
    keep = np.concatenate([[True], np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-6])
    pts = pts[keep]
    if len(pts) < 2:
        return None
    length = float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))
    if len(pts) == 2:
        n = max(int(np.ceil(length / spacing)), 1)
        t = np.linspace(0, 1, n + 1)
        xy = pts[0] + (pts[1] - pts[0]) * t[:, None]
        ang = np.arctan2(*(pts[1] - pts[0])[::-1])
        out = dict(
            x=xy[:, 0],
            y=xy[:, 1],
            theta=np.full(n + 1, ang),
            curvature=np.zeros(n + 1),
            s=t * length,
        )
        return out if _path_ok(out, cmap, dis_th, kappa_max, end_threshold) else None
    # Densify long edges so the spline cannot bulge between far-apart nodes.
    dense = [pts[0]]
    for p, q in itertools.pairwise(pts):
        m = max(int(np.ceil(np.linalg.norm(q - p) / 0.2)), 1)
        dense.extend(p + (q - p) * (i / m) for i in range(1, m + 1))
    dense = np.array(dense)
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(dense, axis=0), axis=1))])
    u = chord / chord[-1]
    k = min(3, len(dense) - 1)
    # The ends weigh END_WEIGHT times the other points: a smoothing fit may stray from the
    # raw path in between, not at the start and goal (a fit that does is not used).
    weights = np.ones(len(dense))
    weights[[0, -1]] = END_WEIGHT
    for tol in (0.08, 0.05, 0.03, 0.015, 0.0):  # m, RMS deviation allowed from the raw path
        try:
            tck, _ = interpolate.splprep(
                [dense[:, 0], dense[:, 1]], w=weights, u=u, k=k, s=len(dense) * tol**2
            )
        except (ValueError, TypeError):
            continue
        ends = np.column_stack(interpolate.splev([0.0, 1.0], tck))
        if np.max(np.linalg.norm(ends - pts[[0, -1]], axis=1)) > END_TOLERANCE:
            continue
        # Checked every 1 cm first (most fits fail), then resampled at the output spacing.
        if not _path_ok(_resample(tck, length, 0.01), cmap, dis_th, kappa_max, end_threshold):
            continue
        out = _resample(tck, length, spacing)
        # Pin the ends exactly on start and goal (they are within END_TOLERANCE).
        out["x"][0], out["y"][0] = pts[0]
        out["x"][-1], out["y"][-1] = pts[-1]
        if _path_ok(out, cmap, dis_th, kappa_max, end_threshold):
            return out
    return None


def _path_ok(path, cmap, dis_th, kappa_max, end_threshold) -> bool:
    if np.max(np.abs(path["curvature"])) > kappa_max:
        return False
    xy = np.column_stack([path["x"], path["y"]])
    s = path["s"]
    th = np.full(len(xy), dis_th)
    if end_threshold is not None:
        # Near start and goal the threshold relaxes to what those points have.
        total = s[-1]
        th = np.where(s < 0.5, np.minimum(th, end_threshold[0]), th)
        th = np.where(s > total - 0.5, np.minimum(th, end_threshold[1]), th)
    return bool(np.all(cmap.clearance(xy) > th))
