"""The geodesic lower bound and the grid routes (planner.geodesic_informed, planner.grid_route)."""

import numpy as np
import pytest
from planning_cases import CLUTTER, DIS_TH, ENCLOSED, GAP, GAP_FEASIBLE, _gap_map

from drake_nav import scenario_from_string
from drake_nav.algorithms.clearance import rasterize
from drake_nav.algorithms.geodesic import GeodesicBound, grid_routes
from drake_nav.scenario import static_distance


def test_geodesic_bound_is_admissible_and_sees_the_wall():
    s, cmap = _gap_map()
    start, goal = np.array(s.robot.start[:2]), np.array(s.robot.goal)
    geo = GeodesicBound.build(cmap, start, goal, DIS_TH)
    # Never above a path that exists; far above the straight line (8 m, the ellipse's bound).
    assert 8.8 < geo.shortest <= GAP_FEASIBLE
    in_gap = np.array([5.0, 5.25])  # a straight path through it keeps > dis_th
    assert geo.bound(in_gap)[0] <= np.linalg.norm(in_gap - start) + np.linalg.norm(goal - in_gap)
    behind = np.array([4.0, 1.0])  # below the gap, on the start's side: a path there turns back
    euclid = np.linalg.norm(behind - start) + np.linalg.norm(goal - behind)
    assert geo.bound(behind)[0] > euclid + 1.0
    assert np.isinf(geo.bound(np.array([5.0, 2.0]))[0])  # inside the wall
    assert np.isinf(geo.bound(np.array([50.0, 2.0]))[0])  # off the map


def test_grid_routes_go_through_the_gap_and_keep_their_threshold():
    s, cmap = _gap_map()
    start, goal = np.array(s.robot.start[:2]), np.array(s.robot.goal)
    tight, roomy, shut = grid_routes(cmap, start, goal, [(DIS_TH, 0.0), (DIS_TH, 0.3), (0.8, 0.0)])
    for route in (tight, roomy):
        np.testing.assert_allclose(route[0], start)
        np.testing.assert_allclose(route[-1], goal)
        assert np.all(cmap.clearance(route[1:-1]) > DIS_TH)
        crossing = route[np.argmin(np.abs(route[:, 0] - 5.0))]
        assert 4.5 < crossing[1] < 6.0
    lengths = [np.sum(np.linalg.norm(np.diff(r, axis=0), axis=1)) for r in (tight, roomy)]
    assert lengths[0] <= 1.1 * GAP_FEASIBLE
    # Inflation keeps the roomy route away from the wall's corners where it can.
    assert np.min(static_distance(s, roomy)) > np.min(static_distance(s, tight))
    assert shut is None  # a 1.5 m gap cannot keep 0.8 m from both sides
    enclosed = scenario_from_string(ENCLOSED)
    e_map = rasterize(lambda p: static_distance(enclosed, p), enclosed.world.bounds, 0.05, 0.5)
    assert grid_routes(e_map, np.array([1.0, 4.0]), np.array([8.0, 4.0]), [(DIS_TH, 0)]) == [None]


@pytest.mark.parametrize("text", [GAP, CLUTTER])
def test_every_step_of_a_grid_route_keeps_its_threshold(text):
    """A route's steps, not only its cells, keep the threshold on the map: a knight's move
    (1, 2) crosses two cells between its ends, and those count (checked every 5 mm, off the
    cell corners a diagonal touches)."""
    s = scenario_from_string(text)
    cmap = rasterize(lambda p: static_distance(s, p), s.world.bounds, 0.05, 0.5)
    start, goal = np.array(s.robot.start[:2]), np.array(s.robot.goal)
    variants = [(DIS_TH, 0.0), (DIS_TH, 0.1), (DIS_TH + 0.05, 0.1)]
    for (threshold, _), route in zip(
        variants, grid_routes(cmap, start, goal, variants), strict=True
    ):
        inner = route[1:-1]  # the ends are the start and goal, not cell centres
        a, b = inner[:-1], inner[1:]
        t = (np.arange(20) + 0.5) / 20
        pts = a[:, None, :] + (b - a)[:, None, :] * t[None, :, None]
        assert np.all(cmap.clearance(pts.reshape(-1, 2)) > threshold)
