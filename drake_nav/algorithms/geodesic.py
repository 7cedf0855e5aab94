"""Geodesic lower bounds for the informed set (beyond the paper: ``planner.geodesic_informed``)
and the grid routes kept for comparison (``planner.grid_route``, :func:`grid_routes`): shortest
16-neighbour grid paths through the cells with enough clearance (``scipy.sparse.csgraph``).
"""

import dataclasses as dc
import math

import numpy as np
from scipy import sparse
from scipy.sparse import csgraph

from drake_nav.algorithms.clearance import ClearanceMap
from drake_nav.algorithms.grid import cell_index
from drake_nav.algorithms.grid import inside as grid_inside

__all__ = ["BOUND_MAX_CELLS", "GEODESIC_MAX_CELLS", "GeodesicBound", "grid_routes"]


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
        ends = cell_index(np.array([start, goal], float), cmap.origin, res)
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
        ij = cell_index(p, self.origin, self.resolution)
        inside = grid_inside(ij, self.via.shape)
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
