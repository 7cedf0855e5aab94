"""The clusterer's static map (drake_nav.algorithms.occupancy)."""

import dataclasses as dc

import numpy as np
import pytest
from perception_cases import room_ranges, scan_on_empty_map

from drake_nav.algorithms.occupancy import (
    MapGrid,
    no_return_reach,
    update_log_odds,
    vacated_tracks,
)
from drake_nav.params import ClustererParams

CP = ClustererParams()  # clear_range 10 m, map_resolution 0.05 m


@pytest.mark.parametrize(
    ("ranges", "window", "expected"),
    [
        # an inf beam between two returns at 2 m: up to 2 m, one cell short
        ([2.0, np.inf, 2.0], 1, [None, 1.95, None]),
        # open space: no neighbour returned either, the whole clear_range
        ([np.inf] * 5, 2, [10.0] * 5),
        # faulty readings clear nothing
        ([np.nan, 0.0, -1.0], 1, [0.0, 0.0, 0.0]),
        # the nearest neighbour within the window, each side
        (
            [3.0, np.inf, np.inf, np.inf, np.inf, np.inf, 5.0],
            1,
            [None, 2.95, 10, 10, 10, 4.95, None],
        ),
        # a return beyond clear_range bounds nothing more than clear_range (less a cell)
        ([12.0, np.inf, 12.0], 1, [None, 9.95, None]),
        # an empty scan
        ([], 3, []),
    ],
)
def test_a_beam_without_a_return_clears_up_to_its_neighbours_returns(ranges, window, expected):
    params = dc.replace(CP, clearing_window=window)
    got = no_return_reach(np.array(ranges), params)
    for g, e in zip(got, expected, strict=True):
        if e is not None:
            assert g == pytest.approx(e)


def _scan_at_a_wall(bounded: bool):
    """A robot at (1, 5) facing a wall 2 m ahead (x = 3), every beam returning but one that
    reads inf: the floor behind the wall (x in 3.5-6) must not be seen free."""
    params = dc.replace(CP, bounded_clearing=bounded)
    grid = MapGrid.around([0.0, 0.0, 10.0, 10.0], 1.0, params.map_resolution)
    angles = np.deg2rad(np.linspace(-20.0, 20.0, 121))
    ranges = 2.0 / np.cos(angles)  # the wall x = 3
    ranges[60] = np.inf  # straight ahead, a faulty inf
    pose = np.array([1.0, 5.0, 0.0])
    res = scan_on_empty_map(ranges, angles, pose, grid, params)
    behind = np.array([[x, 5.0] for x in np.arange(3.5, 6.0, 0.05)])
    flat, inside = grid.flat_index(behind)
    in_front = grid.flat_index(np.array([[2.0, 5.0]]))[0]
    return res.log_odds.ravel()[flat[inside]], res.log_odds.ravel()[in_front]


def test_a_faulty_inf_beam_does_not_clear_the_floor_behind_a_wall():
    behind, in_front = _scan_at_a_wall(bounded=True)
    assert np.all(behind == 0.0)  # unknown, as before the scan
    assert np.all(in_front < 0.0)  # the floor in front of the wall is seen free
    behind_old, _ = _scan_at_a_wall(bounded=False)
    # the old map cleared it through the wall (the beam runs along a cell boundary, so a few
    # cells on the line fall to the row beside it)
    assert np.mean(behind_old < 0.0) > 0.8


@pytest.mark.parametrize("kind,at_least", [("room", 0.97), ("random", 0.85)])
def test_free_space_clearing_matches_fine_ray_marching(kind, at_least):
    grid = MapGrid.around([0, 0, 10, 8], 0.5, 0.05)
    sensor = np.array([2.0, 4.0])
    angles = np.linspace(-2.35, 2.35, 811)
    if kind == "room":  # walls with two occluders: the depth jumps of a real scan
        ranges = room_ranges(sensor, angles)
        ranges[300:330], ranges[500:520] = 3.0, 1.5
    else:  # every beam its own depth: the worst case for sharing work between beams
        ranges = np.random.default_rng(0).uniform(0.5, 4.5, 811)
    ends = sensor + ranges[:, None] * np.column_stack([np.cos(angles), np.sin(angles)])
    hit = np.ones(811, bool)
    out = update_log_odds(
        np.zeros(grid.shape),
        grid,
        sensor,
        ends,
        hit,
        hit,
        hit=0.85,
        miss=0.4,
        clamp=3.5,
        clear_range=10.0,
    )
    # Reference: march every beam at 1 mm, up to one cell short of its end.
    ref = np.zeros(grid.shape, bool)
    for a, r in zip(angles, ranges, strict=True):
        s = np.arange(0.001, r - 0.05, 0.001)
        p = sensor + s[:, None] * np.array([np.cos(a), np.sin(a)])
        flat, inside = grid.flat_index(p)
        ref.ravel()[flat[inside]] = True
    hit_cells = np.zeros(grid.shape, bool)
    flat, inside = grid.flat_index(ends)
    hit_cells.ravel()[flat[inside]] = True
    ref &= ~hit_cells
    cleared = out < 0
    assert np.all(out[hit_cells] == pytest.approx(0.85))  # static returns mark their cells
    assert np.mean(cleared[ref]) >= at_least  # cells the beams cross are cleared...
    assert not np.any(cleared & ~ref)  # ... and no cell they do not cross


def test_clearing_is_clamped_and_reversible():
    grid = MapGrid.around([0, 0, 4, 4], 0.0, 0.1)
    sensor = np.array([0.5, 2.0])
    ends = np.array([[3.5, 2.0]])
    lo = np.zeros(grid.shape)
    for _ in range(20):  # a static return: climbs to the clamp
        lo = update_log_odds(
            lo,
            grid,
            sensor,
            ends,
            np.array([True]),
            np.array([True]),
            hit=0.85,
            miss=0.4,
            clamp=3.5,
            clear_range=10.0,
        )
    flat, _ = grid.flat_index(ends)
    assert lo.ravel()[flat[0]] == 3.5
    longer = np.array([[3.9, 2.0]])
    for _ in range(9):  # the thing left: the beam now passes through, 9 misses clear it
        lo = update_log_odds(
            lo,
            grid,
            sensor,
            longer,
            np.array([True]),
            np.array([True]),
            hit=0.85,
            miss=0.4,
            clamp=3.5,
            clear_range=10.0,
        )
    assert lo.ravel()[flat[0]] < 0.5


# --- evidence of motion: seen-free floor ------------------------------------------------------


def test_seen_free_is_most_returns_on_cells_seen_free():
    from drake_nav.algorithms.occupancy import MapGrid, seen_free

    grid = MapGrid.around([0.0, 0.0, 4.0, 4.0], 0.0, 0.05)
    log_odds = np.zeros(grid.shape)
    log_odds[:, : grid.shape[1] // 2] = -1.2  # x < 2 m: three beams passed through
    arc = 0.25 * np.column_stack([np.cos(np.linspace(-1, 1, 10)), np.sin(np.linspace(-1, 1, 10))])
    clusters = [
        arc + np.array([1.0, 2.0]),  # a walker's near side on floor seen free
        arc + np.array([3.0, 2.0]),  # a surface on cells never passed (beams stop at it)
        np.vstack(
            [arc[:5] + np.array([1.0, 2.0]), arc[5:] + np.array([3.0, 2.0])]
        ),  # half and half: < 60%
        arc + np.array([-2.0, 2.0]),  # off the grid
        np.zeros((0, 2)),
    ]
    got = seen_free(clusters, log_odds, grid, level=1.0, share=0.6)
    assert got.tolist() == [True, False, False, False, False]


# --- evidence of motion: cells the beams now cross ---------------------------------------------


def _marks(grid, sensor, ranges, angles):
    """The cells of returns at ``ranges`` along ``angles`` from the sensor."""
    ends = sensor + ranges[:, None] * np.column_stack([np.cos(angles), np.sin(angles)])
    flat, inside = grid.flat_index(ends)
    return ends, np.unique(flat[inside])


@pytest.mark.parametrize("moved", [0.0, 0.3])
def test_a_track_whose_returns_lie_beyond_its_own_marks_has_vacated_them(moved):
    """A person's back 2 m ahead marked the map (their track, id 7, owns the cells); this
    scan's returns on their track lie 0.3 m farther, its beams cross those cells: vacated. A
    surface that stayed (a wall: the returns where they were) is not."""
    grid = MapGrid.around([0, 0, 6, 4], 0.0, 0.05)
    sensor = np.array([0.5, 2.0])
    angles = np.linspace(-0.12, 0.12, 25)  # the arc of a person's back at 2 m
    _, cells = _marks(grid, sensor, np.full(25, 2.0), angles)
    lo, owners = np.zeros(grid.shape), np.full(grid.shape, -1)
    lo.ravel()[cells] = 3.0
    owners.ravel()[cells] = 7
    ends, _ = _marks(grid, sensor, np.full(25, 2.0 + moved), angles)
    on_track = np.full(25, 7)
    got = vacated_tracks(owners, lo, 0.5, grid, sensor, ends, on_track)
    np.testing.assert_array_equal(got, [7] if moved else [])
    # Beams on no track's returns, or on another's, are no evidence for it.
    none = np.full(25, -1)
    assert len(vacated_tracks(owners, lo, 0.5, grid, sensor, ends, none)) == 0
    np.testing.assert_array_equal(
        vacated_tracks(owners, lo, 0.5, grid, sensor, ends, np.full(25, 3)), []
    )
    # Cells the track owns but that were not occupied before the scan count for nothing.
    assert (
        len(vacated_tracks(owners, np.zeros(grid.shape), 0.5, grid, sensor, ends, on_track)) == 0
    )


def test_seen_free_needs_the_minimum_returns_when_given():
    from drake_nav.algorithms.occupancy import MapGrid, seen_free

    grid = MapGrid.around([0.0, 0.0, 4.0, 4.0], 0.0, 0.05)
    log_odds = np.full(grid.shape, -1.2)  # all floor seen free
    arc = 0.25 * np.column_stack([np.cos(np.linspace(-1, 1, 10)), np.sin(np.linspace(-1, 1, 10))])
    clusters = [arc + np.array([1.0, 2.0]), arc[:3] + np.array([3.0, 2.0])]
    assert seen_free(clusters, log_odds, grid, 1.0, 0.6).tolist() == [True, True]
    got = seen_free(clusters, log_odds, grid, 1.0, 0.6, min_returns=np.array([10.0, 3.5]))
    assert got.tolist() == [True, False]
