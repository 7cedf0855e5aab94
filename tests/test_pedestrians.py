"""Scripted pedestrian routes: timing and seeded jitter."""

import numpy as np
import pytest

from drake_nav.pedestrians import pedestrian_route
from drake_nav.scenario import PedestrianSpec


def test_route_timing_without_jitter():
    spec = PedestrianSpec(waypoints=[[0, 0], [3, 0], [3, 4]], speed=1.0, start_time=2.0, sway=0.0)
    r = pedestrian_route(spec, seed=0, index=0)
    assert r.length == pytest.approx(7.0)
    assert r.arrival_time == pytest.approx(2.0 + 7.0)
    np.testing.assert_allclose(r.position(1.0), [0, 0])  # stands until start_time
    np.testing.assert_allclose(r.position(3.5), [1.5, 0])
    np.testing.assert_allclose(r.position(7.0), [3, 2])
    np.testing.assert_allclose(r.position(100.0), [3, 4])  # stands at the end


def test_single_waypoint_stands_still():
    r = pedestrian_route(PedestrianSpec(waypoints=[[1, 2]], speed=1.0), seed=3, index=0)
    np.testing.assert_allclose(r.position(0.0), [1, 2])
    np.testing.assert_allclose(r.position(50.0), [1, 2])


def test_jitter_is_seeded_and_bounded():
    spec = PedestrianSpec(
        waypoints=[[0, 0], [5, 0]],
        speed=1.0,
        speed_jitter=0.2,
        start_time=1.0,
        start_time_jitter=0.5,
    )
    a = pedestrian_route(spec, seed=7, index=0)
    b = pedestrian_route(spec, seed=7, index=0)
    assert (a.speed, a.start_time) == (b.speed, b.start_time)
    draws = [pedestrian_route(spec, seed=s, index=0) for s in range(200)]
    speeds = np.array([d.speed for d in draws])
    starts = np.array([d.start_time for d in draws])
    assert speeds.min() >= 0.8 and speeds.max() <= 1.2 and speeds.std() > 0.05
    assert starts.min() >= 1.0 and starts.max() <= 1.5
    # Different pedestrians of one seed draw differently.
    assert pedestrian_route(spec, 7, 1).speed != a.speed
