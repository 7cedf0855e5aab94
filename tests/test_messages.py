"""Message invariants: shapes, finiteness, read-only arrays."""

import copy

import numpy as np
import pytest

from drake_nav.messages import (
    Clusters,
    LidarScan,
    MessageError,
    Path,
    ScanTruth,
    StaticMap,
    Tracks,
)


def test_lidar_scan_accepts_inf_and_rejects_bad_shapes():
    angles = np.linspace(-1, 1, 5)
    scan = LidarScan(ranges=[1.0, np.inf, 2.0, np.nan, 3.0], angles=angles, t=0.5)
    np.testing.assert_array_equal(scan.valid, [True, False, True, False, True])
    with pytest.raises(ValueError, match="read-only"):
        scan.ranges[0] = 5.0
    with pytest.raises(MessageError, match="differ in length"):
        LidarScan(ranges=[1.0, 2.0], angles=angles)
    with pytest.raises(MessageError, match=r"angles: .*non-finite"):
        LidarScan(ranges=[1.0, 2.0], angles=[0.0, np.nan])
    with pytest.raises(MessageError, match="strictly increasing"):
        LidarScan(ranges=[1.0, 2.0], angles=[0.1, 0.0])
    with pytest.raises(MessageError, match="negative"):
        LidarScan(ranges=[-1.0, 2.0], angles=[0.0, 0.1])
    with pytest.raises(MessageError, match=r"expected shape \(N\)"):
        LidarScan(ranges=[[1.0]], angles=[[0.0]])
    with pytest.raises(MessageError, match="t: must be finite"):
        LidarScan(ranges=[1.0], angles=[0.0], t=np.inf)


def test_message_copies_its_input():
    ranges = np.array([1.0, 2.0])
    scan = LidarScan(ranges=ranges, angles=[0.0, 0.1])
    ranges[0] = 9.0
    assert scan.ranges[0] == 1.0
    clone = copy.deepcopy(scan)
    np.testing.assert_array_equal(clone.ranges, scan.ranges)


def test_a_message_in_a_drake_context_is_shared_not_copied_and_cannot_change():
    """Drake copies abstract state on every update; an immutable message is its own copy, so
    nothing may write through it: every array of every message is read-only."""
    from pydrake.common.value import AbstractValue

    from drake_nav.systems.gvo import GVODiagnostics
    from drake_nav.systems.planner import PlannerStats

    messages = [
        LidarScan(ranges=[1.0, 2.0], angles=[0.0, 0.1]),
        ScanTruth(p_W=[[1.0, 2.0]], labels=[0]),
        Path.failed("none"),
        StaticMap(np.zeros(2), 0.1, np.zeros((3, 4)), owners=np.full((3, 4), -1)),
        Tracks.empty(),
        Clusters.empty(),
        GVODiagnostics(actions=np.zeros((2, 2)), verdicts=[True, False], t_min=[1.0, 2.0]),
        PlannerStats(plans=1, times_ms=(3.0,)),
    ]
    for m in messages:
        value = AbstractValue.Make(m)
        assert value.Clone().get_value() is m
        assert copy.deepcopy(m) is m and copy.copy(m) is m
        for name, field in vars(m).items():
            if isinstance(field, np.ndarray):
                with pytest.raises(ValueError, match="read-only"):
                    field.flat[0] = 1
                assert not field.flags.writeable, name


def test_scan_truth_nan_exactly_where_no_return():
    ScanTruth(p_W=[[1.0, 2.0], [np.nan, np.nan]], labels=[0, -1])
    with pytest.raises(MessageError, match="finite exactly where"):
        ScanTruth(p_W=[[1.0, 2.0], [np.nan, np.nan]], labels=[0, 1])
    with pytest.raises(MessageError, match=">= -1"):
        ScanTruth(p_W=[[np.nan, np.nan]], labels=[-2])


def test_tracks_invariants():
    cov = np.eye(4) * 0.1
    t = Tracks(
        ids=[3],
        means=[[1, 2, 0.5, 0]],
        covs=[cov],
        ages=[1.0],
        hits=[4],
        misses=[0],
        moving=[True],
        confirmed=[True],
        t=2.0,
    )
    assert len(t) == 1 and t.ids[0] == 3
    assert len(Tracks.empty()) == 0
    asym = cov.copy()
    asym[0, 1] = 0.05
    with pytest.raises(MessageError, match="symmetric"):
        Tracks([1], [[0, 0, 0, 0]], [asym], [0.0], [1], [0], [False], [False])
    with pytest.raises(MessageError, match="positive semi-definite"):
        Tracks([1], [[0, 0, 0, 0]], [-cov], [0.0], [1], [0], [False], [False])
    with pytest.raises(MessageError, match="unique"):
        Tracks(
            [1, 1], [[0] * 4] * 2, [cov] * 2, [0.0] * 2, [1] * 2, [0] * 2, [False] * 2, [False] * 2
        )
    with pytest.raises(MessageError, match=r"means: .*non-finite"):
        Tracks([1], [[np.nan, 0, 0, 0]], [cov], [0.0], [1], [0], [False], [False])
    with pytest.raises(MessageError, match=r"covs: expected shape \(N, 4, 4\)"):
        Tracks([1], [[0, 0, 0, 0]], [np.eye(2)], [0.0], [1], [0], [False], [False])


def test_clusters_invariants():
    c = Clusters(
        centroids=[[1, 1]],
        extents=[0.4],
        counts=[12],
        centers=[[1.1, 1.0]],
        center_covs=[np.eye(2) * 1e-3],
        t=0.1,
    )
    assert len(c) == 1
    assert len(Clusters.empty()) == 0
    with pytest.raises(MessageError, match="counts must be >= 1"):
        Clusters([[1, 1]], [0.4], [0], [[1, 1]], [np.eye(2)])


def test_static_map_cells_and_points():
    grid = np.zeros((4, 6))
    grid[1, 2] = 2.0  # row 1 (y), column 2 (x)
    m = StaticMap(origin=[-1.0, 0.0], resolution=0.5, log_odds=grid)
    np.testing.assert_allclose(m.occupied_points(), [[-1.0 + 2.5 * 0.5, 1.5 * 0.5]])
    rows, cols, inside = m.cell_of(np.array([[0.3, 0.6], [10.0, 0.0]]))
    assert (rows[0], cols[0], inside[0]) == (1, 2, True)
    assert not inside[1]
    with pytest.raises(MessageError, match="resolution: must be > 0"):
        StaticMap(origin=[0, 0], resolution=0.0, log_odds=grid)


def test_path_status_and_arc_length():
    s = np.array([0.0, 0.5, 1.0])
    p = Path(x=s, y=0 * s, theta=0 * s, curvature=0 * s, s=s)
    assert p.length == 1.0 and len(p) == 3
    failed = Path.failed("no_path", reason="goal walled off")
    assert failed.length == 0.0 and failed.reason == "goal walled off"
    with pytest.raises(MessageError, match="not one of"):
        Path.failed("lost")
    with pytest.raises(MessageError, match="at least 2 points"):
        Path(x=[0.0], y=[0.0], theta=[0.0], curvature=[0.0], s=[0.0])
    with pytest.raises(MessageError, match="start at 0 and be non-decreasing"):
        Path(x=s, y=s, theta=s, curvature=s, s=s[::-1])


def test_a_path_says_where_it_came_from():
    s = np.array([0.0, 0.5, 1.0])
    for source in ("rrt_first", "rrt_informed", "grid", ""):
        assert (
            Path(x=s, y=0 * s, theta=0 * s, curvature=0 * s, s=s, source=source).source == source
        )
    with pytest.raises(MessageError, match=r"Path.source: 'astar' must be one of"):
        Path(x=s, y=0 * s, theta=0 * s, curvature=0 * s, s=s, source="astar")
    z = np.zeros(0)
    with pytest.raises(MessageError, match=r"Path.source: 'rrt_first'.*every failure"):
        Path(z, z, z, z, z, status="no_path", source="rrt_first")


def test_static_map_owners_mark_the_cells_a_standing_person_marked():
    grid = np.full((4, 6), -1.0)
    grid[1, 2] = grid[2, 4] = 2.0
    owners = np.full((4, 6), -1)
    owners[2, 4] = 7  # a person's return marked this one; (1, 2) is a fixed obstacle
    owners[0, 0] = 3  # owned but no longer occupied (freed): not a person cell
    m = StaticMap([0.0, 0.0], 0.5, grid, owners=owners)
    assert np.argwhere(m.person_occupied()).tolist() == [[2, 4]]
    assert not StaticMap([0.0, 0.0], 0.5, grid).person_occupied().any()
    with pytest.raises(MessageError, match=r"owners: expected shape \(4, 6\)"):
        StaticMap([0.0, 0.0], 0.5, grid, owners=np.full((4, 5), -1))


def test_only_people_who_stand_free_get_the_berth():
    """Three standing "people" on a 5 cm map with a wall along x = 0: one 1 m from it, one
    0.15 m from it (a piece of the wall, the clusterer's phantom), one 0.25 m from it. With a
    0.2 m gap, the first and last stand free."""
    res = 0.05
    grid = np.full((60, 60), -1.0)
    owners = np.full((60, 60), -1, np.int64)
    grid[:, 0] = 3.0  # the wall: column 0 (centres at x = 0.025)
    for pid, col in ((7, 20), (8, 3), (9, 5)):  # person cells at x = (col + 0.5) * res
        grid[30:33, col] = 3.0
        owners[30:33, col] = pid
    m = StaticMap([0.0, 0.0], res, grid, 0.5, owners=owners)
    free = m.free_person_occupied(0.2)
    assert set(np.unique(owners[free])) == {7, 9}
    assert m.person_occupied().sum() == 9 and free.sum() == 6
    # Without fixed cells every person stands free; without people nothing does.
    only_people = StaticMap([0.0, 0.0], res, np.where(owners >= 0, 3.0, -1.0), 0.5, owners=owners)
    assert only_people.free_person_occupied(0.2).sum() == 9
    assert not StaticMap([0.0, 0.0], res, grid, 0.5).free_person_occupied(0.2).any()
