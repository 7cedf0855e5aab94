"""World-to-cell maths shared by every grid in drake_nav (the static map, the planner's
clearance map and geodesic bound, the GVO's local distance grid, ``StaticMap``).

A grid has an ``origin`` (m, the corner of cell (0, 0)) and a square cell of ``resolution`` m;
rows run along y, columns along x, so ``array[row, col]`` holds the cell whose corner is
``origin + (col, row) * resolution``. Pure numpy.
"""

import numpy as np

__all__ = ["cell_index", "grid_shape", "inside"]


def cell_index(points: np.ndarray, origin, resolution: float) -> np.ndarray:
    """(..., 2) int64 ``[col, row]`` of the cells holding world points (..., 2) (m); cells off
    the grid get indices outside ``[0, shape)``."""
    return np.floor((np.asarray(points, float) - origin) / resolution).astype(np.int64)


def inside(ij: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """(...,) bool: ``[col, row]`` indices (..., 2) that lie on a grid of ``shape`` (rows,
    cols)."""
    rows, cols = shape
    return (ij[..., 0] >= 0) & (ij[..., 0] < cols) & (ij[..., 1] >= 0) & (ij[..., 1] < rows)


def grid_shape(bounds, margin: float, resolution: float) -> tuple[np.ndarray, tuple[int, int]]:
    """The origin and (rows, cols) of the grid covering ``bounds`` (x_min, y_min, x_max,
    y_max) plus ``margin`` on every side (m)."""
    x0, y0, x1, y1 = bounds
    origin = np.array([x0 - margin, y0 - margin])
    cols = int(np.ceil((x1 - x0 + 2 * margin) / resolution))
    rows = int(np.ceil((y1 - y0 + 2 * margin) / resolution))
    return origin, (rows, cols)
