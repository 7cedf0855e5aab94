"""Algorithm 1's informed sampling: uniform samples inside the ellipse of ``c_best`` with foci
start and goal (:func:`sample_ellipse`), optionally cut by a geodesic bound
(:class:`_InformedSet`).
"""

import math

import numpy as np

from drake_nav.algorithms.geodesic import GeodesicBound
from drake_nav.algorithms.rrt_problem import _Problem

__all__ = ["LEVEL_START", "SHRINK_STEP", "sample_ellipse"]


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


class _InformedSet:
    """Where the informed pass samples: the ellipse of Algorithm 1 (foci start and goal,
    major axis c_best) within the sampling bounds, cut (``geodesic_informed``) to where the
    geodesic bound admits a path shorter than c_best.

    :meth:`set` draws it again for another c_best: the pass moves it where
    ``geodesic_levels`` (rising from the bound's shortest corridor) or ``shrink_informed``
    (the tree's own path, as in Gammell et al.'s informed RRT*) are on; the paper keeps the
    first pass's.
    """

    def __init__(self, problem: _Problem, c_best: float, geo: GeodesicBound | None):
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
        lo, hi = self.problem.lo, self.problem.hi
        x, y = pts[:, 0], pts[:, 1]
        return (x >= lo[0]) & (x <= hi[0]) & (y >= lo[1]) & (y <= hi[1]) & inside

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


#: The informed set is drawn again once its c_best (``shrink_informed``, ``geodesic_levels``)
#: moved this fraction from the c_best it was drawn for.
SHRINK_STEP = 0.01

#: The first level of ``geodesic_levels``: this times the geodesic bound's shortest path (the
#: bound errs low, by the grid's stretch and three cells).
LEVEL_START = 1.05
