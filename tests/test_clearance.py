"""The planner's clearance map: a lower bound of the true clearance, and the berth."""

import numpy as np
import pytest
from planning_cases import CLUTTER

from drake_nav import scenario_from_string
from drake_nav.algorithms.clearance import (
    ClearanceMap,
    occupancy_clearance,
    rasterize,
    sample_distance,
)
from drake_nav.scenario import static_distance

# --- the standing berth ----------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(40))
def test_a_few_points_clearance_equals_the_distance_transform_map(seed):
    """occupancy_clearance (a k-d tree over the occupied cells) gives scipy's distance
    transform map's values, bit for bit, with and without the berth, on and off the grid."""
    rng = np.random.default_rng(seed)
    h, w = (int(n) for n in rng.integers(1, 50, 2))
    occ = rng.random((h, w)) < rng.uniform(0.0, 0.2)
    movable = rng.random((h, w)) < rng.uniform(0.0, 0.1)
    res, origin = float(rng.choice([0.05, 0.1])), rng.normal(size=2)
    p = origin + rng.uniform(-0.3, 1.3, (60, 2)) * [w * res, h * res]
    cmap = ClearanceMap.from_occupancy(occ, origin, res)
    np.testing.assert_array_equal(occupancy_clearance(occ, origin, res, p), cmap.clearance(p))
    berth = cmap.with_berth(movable, 0.4).clearance(p)
    np.testing.assert_array_equal(
        occupancy_clearance(occ, origin, res, p, movable=movable, berth=0.4), berth
    )
    # Capped: the same below the cap, the cap above it.
    for upto in (0.1, 0.25, 1.0):
        np.testing.assert_array_equal(
            occupancy_clearance(occ, origin, res, p, upto=upto),
            np.minimum(cmap.clearance(p), upto),
        )
        np.testing.assert_array_equal(
            occupancy_clearance(occ, origin, res, p, movable=movable, berth=0.4, upto=upto),
            np.minimum(berth, upto),
        )


def test_a_few_points_clearance_rejects_a_berth_of_another_shape():
    with pytest.raises(ValueError, match=r"movable: shape \(2, 2\) differs"):
        occupancy_clearance(
            np.zeros((3, 3), bool), [0, 0], 0.1, [[0.0, 0.0]], movable=np.ones((2, 2)), berth=1
        )


def test_berth_keeps_movable_cells_farther_by_exactly_the_berth():
    """min(d_fixed, d_person - berth), against the distances to the two discs' centres."""
    res, origin = 0.05, np.array([-1.0, -2.0])
    xs = origin[0] + (np.arange(120) + 0.5) * res
    ys = origin[1] + (np.arange(80) + 0.5) * res
    X, Y = np.meshgrid(xs, ys)
    fixed = np.hypot(X - 0.0, Y) <= 0.2
    person = np.hypot(X - 3.0, Y) <= 0.2
    plain = ClearanceMap.from_occupancy(fixed | person, origin, res)
    dut = plain.with_berth(person, 0.7)
    p = np.column_stack([np.linspace(0.5, 2.6, 30), np.full(30, 1.0)])
    to_fixed = np.hypot(p[:, 0], p[:, 1]) - 0.2
    to_person = np.hypot(p[:, 0] - 3.0, p[:, 1]) - 0.2
    expected = np.maximum(np.minimum(to_fixed, to_person - 0.7), 0.0)
    # Conservative by the grid: never more than the truth, at most ~2 cells less.
    got = dut.clearance(p)
    assert np.all(got <= expected + 1e-9)
    assert np.all(got >= expected - 2.5 * res)
    # No movable cell, or no berth: the map itself.
    assert plain.with_berth(np.zeros_like(person), 0.7) is plain
    assert plain.with_berth(person, 0.0) is plain
    with pytest.raises(ValueError, match=r"movable: shape \(80, 119\) differs"):
        plain.with_berth(person[:, :-1], 0.7)


def test_a_map_of_known_geometry_is_a_tighter_lower_bound():
    """`sample_distance` (the exact distance at each cell centre, slack 0.71 cells) and the
    occupancy map (`rasterize`, slack 1.42 cells) never say more than the exact clearance
    (20,000 random points); the first is at most 1.42 cells (0.71 to the centre, 0.71 of
    slack) below it, and on average more than a cell above the occupancy map."""
    s = scenario_from_string(CLUTTER)
    exact = lambda p: static_distance(s, p)  # noqa: E731
    known = sample_distance(exact, s.world.bounds, 0.05)
    occupancy = rasterize(exact, s.world.bounds, 0.05)
    pts = np.random.default_rng(0).uniform([0.0, 0.0], [10.0, 8.0], (20000, 2))
    truth = np.maximum(exact(pts), 0.0)
    got, occ = known.clearance(pts), occupancy.clearance(pts)
    assert np.all(got <= truth) and np.all(occ <= truth)
    away = truth > 0.2
    assert np.max(truth[away] - got[away]) <= 1.4143 * 0.05
    assert np.mean(got[away] - occ[away]) > 0.05
    assert known.clearance_at(*pts[7]) == got[7]
    with pytest.raises(ValueError, match="distance: must be a 2-D array of finite"):
        ClearanceMap.from_distance(np.full((3, 3), np.nan), [0.0, 0.0], 0.05)
