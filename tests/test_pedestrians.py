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


def _spec(**kw):
    from drake_nav.scenario import PedestrianSpec

    return PedestrianSpec(
        waypoints=[[0.0, 0.0], [4.0, 0.0], [4.0, 3.0]], speed=1.0, start_time=1.0, sway=0.0, **kw
    )


def test_stop_behaviour_halts_stands_and_walks_on():
    r = pedestrian_route(_spec(behavior="stop", behavior_time=2.0, behavior_duration=1.5), 0, 0)
    np.testing.assert_allclose(r.position(3.0), [2.0, 0.0], atol=1e-9)  # 2 s of walking
    np.testing.assert_allclose(r.position(4.4), [2.0, 0.0], atol=1e-9)  # standing
    np.testing.assert_allclose(r.position(5.5), [3.0, 0.0], atol=1e-9)  # walking on
    np.testing.assert_allclose(r.position(9.5), [4.0, 3.0], atol=1e-9)  # 7 m + 1 s + 1.5 s
    forever = pedestrian_route(_spec(behavior="stop", behavior_time=5.0), 0, 0)
    np.testing.assert_allclose(forever.position([6.0, 60.0]), [[4.0, 1.0], [4.0, 1.0]])


def test_reverse_behaviour_walks_back_to_its_start():
    r = pedestrian_route(_spec(behavior="reverse", behavior_time=5.0), 0, 0)
    np.testing.assert_allclose(r.position(6.0), [4.0, 1.0], atol=1e-9)  # turned at 5 m
    np.testing.assert_allclose(r.position(7.0), [4.0, 0.0], atol=1e-9)  # back round the corner
    np.testing.assert_allclose(r.position(11.0), [0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(r.position(50.0), [0.0, 0.0], atol=1e-9)


def test_behaviours_are_validated():
    from drake_nav import scenario_from_string
    from drake_nav.scenario import ScenarioError

    base = "world: {bounds: [0, 0, 6, 6]}\nrobot: {start: [1, 1, 0], goal: [5, 5]}\n"
    with pytest.raises(ScenarioError, match=r"behavior = 'dance': unknown behavior"):
        scenario_from_string(
            base + "pedestrians: [{waypoints: [[3, 3], [4, 4]], speed: 1, behavior: dance}]\n"
        )
    with pytest.raises(ScenarioError, match=r"behavior_time = -1.*"):
        scenario_from_string(
            base + "pedestrians: [{waypoints: [[3, 3], [4, 4]], speed: 1, "
            "behavior: stop, behavior_time: -1}]\n"
        )
    with pytest.raises(ScenarioError, match="behavior reverse needs a route of 2"):
        scenario_from_string(
            base + "pedestrians: [{waypoints: [[3, 3]], speed: 1, behavior: reverse}]\n"
        )


RANDOM_ROOM = """
time_limit: 30
world:
  bounds: [0, 0, 10, 8]
  boxes: [{center: [5, 4], size: [1.0, 6.0]}]
robot: {start: [1, 4, 0], goal: [9, 4]}
pedestrians:
  - {behavior: random, speed: 1.2}
  - {behavior: random, speed: 0.8}
"""


def test_random_walkers_keep_clear_of_obstacles_and_are_seeded():
    from drake_nav import scenario_from_string
    from drake_nav.scenario import static_distance

    s = scenario_from_string(RANDOM_ROOM)
    routes = [pedestrian_route(p, 3, i, s) for i, p in enumerate(s.pedestrians)]
    again = [pedestrian_route(p, 3, i, s) for i, p in enumerate(s.pedestrians)]
    other = pedestrian_route(s.pedestrians[0], 4, 0, s)
    for r, r2 in zip(routes, again, strict=True):
        np.testing.assert_array_equal(r.points, r2.points)  # same seed, same walk
    assert not np.array_equal(routes[0].points, other.points)
    assert not np.array_equal(routes[0].points, routes[1].points)
    for r, spec in zip(routes, s.pedestrians, strict=True):
        t = np.arange(0.0, 30.0, 0.02)
        xy = r.path_position(t)
        assert np.min(static_distance(s, xy)) > spec.radius  # never through the wall or box
        assert np.linalg.norm(xy[0] - [1, 4]) >= 1.5  # not on the robot at the start
        assert r.arrival_time >= 30.0 or len(r.points) > 3  # walks on for the episode
        speed = np.linalg.norm(np.diff(xy, axis=0), axis=1) / 0.02
        assert np.max(speed) <= spec.speed * 1.001
    # Both sides of the dividing box get visited by someone over the walks.
    xs = np.concatenate([r.points[:, 0] for r in routes])
    assert xs.min() < 4.0 and xs.max() > 6.0
