"""Algorithm 1's informed set: the ellipse of c_best, and the geodesic levels."""

import numpy as np
import pytest
from planning_cases import _plan_boxes, _record_informed

from drake_nav.algorithms.informed import sample_ellipse


def test_ellipse_samples_are_inside_and_fill_it():
    rng = np.random.default_rng(0)
    start, goal, c_best = np.array([1.0, 1.0]), np.array([5.0, 4.0]), 6.0
    pts = sample_ellipse(rng, start, goal, c_best, 20000)
    foci = np.linalg.norm(pts - start, axis=1) + np.linalg.norm(pts - goal, axis=1)
    assert np.all(foci <= c_best + 1e-9)  # inside: the sum of distances to the foci <= c_best
    # Uniform in area: the inner ellipse of half the area holds about half the samples.
    c_min = 5.0
    a, b = c_best / 2, np.sqrt(c_best**2 - c_min**2) / 2
    centre = (start + goal) / 2
    u = (goal - start) / c_min
    local = np.column_stack([(pts - centre) @ u, (pts - centre) @ np.array([-u[1], u[0]])])
    inner = (local[:, 0] / a) ** 2 + (local[:, 1] / b) ** 2 <= 0.5
    assert np.mean(inner) == pytest.approx(0.5, abs=0.02)


def test_the_informed_set_shrinks_with_the_trees_path(monkeypatch):
    """shrink_informed (levels off): within a round, the set's c_best never grows, and where
    the tree finds a way shorter than the first path (benchmark map 8: 16.3 m, then 14.6 m)
    it ends below the round's first; each draw lies in the ellipse of its c_best. Off, it
    stays."""
    draws = _record_informed(monkeypatch)
    _plan_boxes(0, map_seed=8, informed_rounds=1, geodesic_levels=False, shrink_informed=True)
    levels = [c for c, _, _ in draws]
    assert np.all(np.diff(levels) <= 0) and levels[-1] < 0.97 * levels[0]
    for c_best, pts, informed in draws:
        rel = pts - informed.centre
        u = informed.u
        a, b = c_best / 2, np.sqrt(c_best**2 - informed.c_min**2) / 2
        along, across = rel @ u, rel @ np.array([-u[1], u[0]])
        slack = informed.slack
        assert np.all((along / (a + slack)) ** 2 + (across / (b + slack)) ** 2 <= 1.0 + 1e-9)
    draws.clear()
    _plan_boxes(0, map_seed=8, informed_rounds=1, geodesic_levels=False, shrink_informed=False)
    assert len({c for c, _, _ in draws}) == 1


def test_the_informed_set_grows_from_the_shortest_corridor(monkeypatch):
    """geodesic_levels: a round's first draws come from where the geodesic bound is within
    LEVEL_START of its shortest path, then the level rises toward c_best; every draw lies
    where the bound admits a path no longer than its level."""
    import drake_nav.algorithms.rrt_star as rrt

    draws = _record_informed(monkeypatch)
    r = _plan_boxes(1, informed_rounds=1, shrink_informed=False)
    geo = draws[0][2].geo
    levels = np.array([c for c, _, _ in draws])
    assert levels[0] == pytest.approx(rrt.LEVEL_START * geo.shortest, rel=0.011)
    assert np.all(np.diff(levels) >= 0) and levels[-1] > levels[0] + 0.5 * (r.c_best - levels[0])
    for level, pts, _ in draws:
        assert np.all(geo.bound(pts) <= level)
