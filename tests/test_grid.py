"""The one world-to-cell helper every grid uses."""

import numpy as np

from drake_nav.algorithms.grid import cell_index, grid_shape, inside


def test_cells_are_floored_from_the_origin_column_first():
    origin = np.array([-1.0, 2.0])
    pts = np.array([[-1.0, 2.0], [-0.51, 2.49], [-0.5, 2.5], [-1.01, 1.99], [0.74, 3.0]])
    # by hand at 0.5 m cells: col = floor((x + 1) / 0.5), row = floor((y - 2) / 0.5)
    expected = [[0, 0], [0, 0], [1, 1], [-1, -1], [3, 2]]
    assert cell_index(pts, origin, 0.5).tolist() == expected


def test_inside_is_the_grid_of_rows_by_columns():
    ij = np.array([[0, 0], [3, 1], [4, 1], [3, 2], [-1, 0]])
    assert inside(ij, (2, 4)).tolist() == [True, True, False, False, False]


def test_the_grid_covers_the_bounds_and_margin():
    origin, shape = grid_shape([0.0, 0.0, 10.0, 8.0], 1.0, 0.05)
    assert origin.tolist() == [-1.0, -1.0]
    assert shape == (200, 240)  # (8 + 2) / 0.05 rows, (10 + 2) / 0.05 columns
