"""One scan's clustering (drake_nav.algorithms.clustering)."""

import numpy as np
import pytest
from perception_cases import arc, scan_on_empty_map

from drake_nav.algorithms.clustering import arc_is_convex, scan_points_world
from drake_nav.algorithms.occupancy import MapGrid
from drake_nav.params import ClustererParams


def test_scan_points_world_drops_bad_returns():
    ranges = np.array([1.0, np.inf, np.nan, 0.0, -1.0, 2.0])
    angles = np.array([0.0, 0.1, 0.2, 0.3, 0.4, np.pi / 2])
    idx, pts = scan_points_world(ranges, angles, np.array([1.0, 2.0, np.pi / 2]))
    np.testing.assert_array_equal(idx, [0, 5])
    np.testing.assert_allclose(pts, [[1.0, 3.0], [-1.0, 2.0]], atol=1e-12)


def test_convexity_tells_a_person_from_a_wall():
    sensor = np.array([0.0, 0.0])
    person = arc([3.0, 0.0], 0.3, sensor, n=30)
    wall = np.column_stack([np.full(30, 2.8), np.linspace(-0.3, 0.3, 30)])
    assert arc_is_convex(person, sensor, 0.3, 0.02)
    assert not arc_is_convex(wall, sensor, 0.3, 0.02)


def test_process_scan_with_empty_and_invalid_scans():
    params = ClustererParams()
    grid = MapGrid.around([0, 0, 5, 5], 1.0, 0.05)
    pose = np.array([2.0, 2.0, 0.0])
    for ranges in (np.full(811, np.nan), np.full(811, np.inf), np.zeros(811), np.zeros(0)):
        angles = np.linspace(-2.3, 2.3, len(ranges))
        res = scan_on_empty_map(ranges, angles, pose, grid, params)
        assert len(res.centers) == 0 and len(res.static_points) == 0
        assert np.all(res.beam_class == -1)


def test_small_dbscan_agrees_with_scikit_learn():
    from sklearn.cluster import DBSCAN

    from drake_nav.algorithms.clustering import _dbscan_small

    rng = np.random.default_rng(7)
    for trial in range(200):
        n = int(rng.integers(3, 64))
        pts = np.vstack([rng.normal(c, 0.08, (n // 3 + 1, 2)) for c in rng.uniform(0, 2, (3, 2))])
        eps, min_samples = 0.2, int(rng.integers(2, 6))
        ours = _dbscan_small(pts, eps, min_samples)
        ref = DBSCAN(eps=eps, min_samples=min_samples).fit(pts).labels_
        np.testing.assert_array_equal(ours < 0, ref < 0)
        core = DBSCAN(eps=eps, min_samples=min_samples).fit(pts).core_sample_indices_
        # Same partition of the core points (labels may be numbered differently).
        for i in core:
            for j in core:
                assert (ours[i] == ours[j]) == (ref[i] == ref[j]), trial


def test_clusters_seen_free_defaults_to_no_evidence_either_way():
    from drake_nav.messages import Clusters, MessageError

    args = (np.zeros((2, 2)), np.zeros(2), np.ones(2, int), np.zeros((2, 2)), np.zeros((2, 2, 2)))
    assert Clusters(*args).seen_free.tolist() == [True, True]
    assert Clusters(*args, seen_free=[True, False]).seen_free.tolist() == [True, False]
    with pytest.raises(MessageError, match="Clusters: arrays differ in length"):
        Clusters(*args, seen_free=[True])


def test_pose_uncertainty_matches_sampled_pose_errors():
    """The added covariance is what a point measured from a noisy pose scatters by: sampled
    poses (position std 2 cm, yaw std 0.02 rad) and the point 4 m away along 30 degrees."""
    from drake_nav.algorithms.clustering import add_pose_uncertainty

    rng = np.random.default_rng(0)
    sensor = np.array([1.0, 2.0])
    r, bearing = 4.0, np.deg2rad(30.0)
    truth = sensor + r * np.array([np.cos(bearing), np.sin(bearing)])
    n = 200_000
    dp = 0.02 * rng.standard_normal((n, 2))
    dyaw = 0.02 * rng.standard_normal(n)
    pts = sensor + dp + r * np.column_stack([np.cos(bearing + dyaw), np.sin(bearing + dyaw)])
    sampled = np.cov(pts.T)
    got = add_pose_uncertainty(truth[None], np.zeros((1, 2, 2)), sensor, 0.02, 0.02)[0]
    np.testing.assert_allclose(got, sampled, atol=2e-5)  # entries ~ 4e-4 .. 7e-3
    # Along the line of sight only the position noise; across it r * yaw std added.
    u = np.array([np.cos(bearing), np.sin(bearing)])
    assert u @ got @ u == pytest.approx(0.02**2)
    normal = np.array([-u[1], u[0]])
    assert normal @ got @ normal == pytest.approx(0.02**2 + (4.0 * 0.02) ** 2)


def test_person_beams_is_the_angle_a_person_subtends_over_the_beam_step():
    from drake_nav.algorithms.clustering import beam_spacing, person_beams

    assert beam_spacing(np.linspace(-2.0, 2.0, 401)) == pytest.approx(0.01)
    assert beam_spacing(np.zeros(1)) == pytest.approx(np.pi)
    # r / d = 1/2: the person subtends 2 asin(1/2) = pi / 3 rad
    got = person_beams(np.array([0.6, 0.1]), 0.3, np.pi / 300)
    np.testing.assert_allclose(got, [100.0, 300.0])  # inside the person: the half-turn


@pytest.mark.parametrize("view", [None, 0.3])
def test_a_handful_of_returns_on_floor_seen_free_is_evidence_only_without_free_min_view(view):
    """A person 3 m ahead seen whole, and a fragment of three returns 3 m to the side, both on
    floor the map saw free: the person is on floor seen free either way, the fragment only
    without ``free_min_view`` (0.3 of the ~35 beams a person would subtend there: 11 needed)."""
    import dataclasses as dc

    from perception_cases import room_ranges

    from drake_nav.algorithms.clustering import process_scan
    from drake_nav.algorithms.raycast import ray_circles_2d

    params = dc.replace(ClustererParams(), free_min_view=view)
    grid = MapGrid.around([0, 0, 10, 8], 1.0, 0.05)
    pose = np.array([2.0, 4.0, 0.0])
    angles = np.linspace(-2.3, 2.3, 811)
    d = np.column_stack([np.cos(angles), np.sin(angles)])
    ranges = np.minimum(
        room_ranges(pose[:2], angles),
        ray_circles_2d(pose[:2], d, np.array([[5.0, 4.0]]), np.array([0.3]))[0],
    )
    side = np.argsort(np.abs(angles - np.pi / 2))[:3]  # three beams at +90 deg
    ranges[side] = 3.0
    log_odds = np.zeros(grid.shape)
    ij = np.indices(grid.shape)
    xc = grid.origin[0] + (ij[1] + 0.5) * grid.resolution
    yc = grid.origin[1] + (ij[0] + 0.5) * grid.resolution
    log_odds[(xc > 0.5) & (xc < 9.5) & (yc > 0.5) & (yc < 7.5)] = -1.2  # floor seen free
    none = np.zeros(0, bool)
    res = process_scan(
        ranges, angles, pose, np.zeros((0, 2)), none, none, log_odds, grid, params, 0.02
    )
    person = np.argmin(np.linalg.norm(res.centers - [5.0, 4.0], axis=1))
    fragment = np.argmin(np.linalg.norm(res.centers - [2.0, 7.0], axis=1))
    assert np.linalg.norm(res.centers[person] - [5.0, 4.0]) < 0.1
    assert np.linalg.norm(res.centroids[fragment] - [2.0, 7.0]) < 0.1
    assert res.seen_free[person]
    assert res.seen_free[fragment] == (view is None)


@pytest.mark.parametrize(
    ("view", "beams", "vacated"), [(None, 8, [7]), (0.3, 8, []), (0.3, 37, [7])]
)
def test_free_min_view_also_asks_the_returns_of_a_track_that_vacated_its_marks(
    view, beams, vacated
):
    """A settled person (track 7) marked the map 3 m ahead and now stands 0.3 m farther: the
    beams ending on them cross their marks, they vacated them. Seen whole (37 beams) that is
    evidence with ``free_min_view`` 0.3 too; seen through 8 beams, of the ~35 a person
    subtends there (11 needed), only without it."""
    import dataclasses as dc

    from drake_nav.algorithms.clustering import process_scan
    from drake_nav.algorithms.raycast import ray_circles_2d

    params = dc.replace(ClustererParams(), free_min_view=view)
    grid = MapGrid.around([0, 0, 6, 4], 0.0, 0.05)
    pose = np.array([0.5, 2.0, 0.0])
    angles = np.linspace(-2.3, 2.3, 811)
    d = np.column_stack([np.cos(angles), np.sin(angles)])
    before = ray_circles_2d(pose[:2], d, np.array([[3.0, 2.0]]), np.array([0.3]))[0]
    now = ray_circles_2d(pose[:2], d, np.array([[3.3, 2.0]]), np.array([0.3]))[0]
    log_odds, owners = np.zeros(grid.shape), np.full(grid.shape, -1)
    flat, inside = grid.flat_index(
        pose[:2] + before[np.isfinite(before), None] * d[np.isfinite(before)]
    )
    log_odds.ravel()[flat[inside]] = 3.0
    owners.ravel()[flat[inside]] = 7
    on = np.flatnonzero(np.isfinite(now))
    assert len(on) == 37
    first = len(on) // 2 - beams // 2
    ranges = np.full(811, np.inf)
    ranges[on[first : first + beams]] = now[on[first : first + beams]]
    res = process_scan(
        ranges, angles, pose, np.array([[3.3, 2.0]]), np.array([False]), np.array([True]),
        log_odds, grid, params, 0.02, track_ids=np.array([7]), cell_owners=owners,
    )  # fmt: skip
    assert len(res.centers) == 1
    assert res.vacated.tolist() == vacated
