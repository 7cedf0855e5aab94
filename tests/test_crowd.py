"""Reactive people: the social force model against its equations, ORCA, the agenda, the
CrowdSimulator system and reactive people in the world (ground truth)."""

import dataclasses as dc
import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from drake_nav import scenario_from_string
from drake_nav.algorithms.crowd import (
    ARRIVAL,
    Agenda,
    SocialForceParams,
    _semi_minor,
    advance_agenda,
    obstacle_polygons,
    polygon_distances,
    preferred_velocities,
    social_force_accelerations,
    social_force_step,
)
from drake_nav.pedestrians import pedestrian_route
from drake_nav.scenario import BoxSpec, PedestrianSpec, WorldSpec
from drake_nav.systems.crowd import CrowdSimulator
from drake_nav.world import build_world

SF = SocialForceParams()
NO_ONE = np.zeros((0, 2))


def test_alone_a_person_relaxes_to_the_preferred_velocity_with_time_constant_tau():
    """dv/dt = (v0 e - v) / tau from rest: v(t) = v0 (1 - exp(-t / tau)), by hand."""
    p, v, pref = np.zeros((1, 2)), np.zeros((1, 2)), np.array([[1.2, 0.0]])
    dt, t = 1e-3, 0.0
    for _ in range(500):
        a = social_force_accelerations(p, v, pref, [0.3], NO_ONE, NO_ONE, [], [], SF)
        p, v = social_force_step(p, v, a, dt, np.array([10.0]))
        t += dt
    assert v[0, 0] == pytest.approx(1.2 * (1 - math.exp(-t / SF.tau)), rel=2e-3)
    assert v[0, 1] == 0.0


def test_a_standing_person_repels_with_the_exponential_potential():
    """b standing (no step): the potential is V0 exp(-g / sigma) with g = d - r_a - r_b the
    gap between the bodies, so the force on a at centre distance d is V0 / sigma exp(-g /
    sigma), straight away from b. Walking toward b, a sees it (weight 1); walking away, the
    force comes from behind (weight c = 0.5)."""
    d, ra, rb = 1.1, 0.3, 0.2
    a_pos, b_pos = np.array([[0.0, 0.0]]), np.array([[d, 0.0]])
    expected = SF.v0_ab / SF.sigma * math.exp(-(d - ra - rb) / SF.sigma)
    for pref, weight in (([1.0, 0.0], 1.0), ([-1.0, 0.0], SF.c_behind)):
        pref = np.array([pref])
        acc = social_force_accelerations(
            a_pos, pref, pref, [ra], b_pos, np.zeros((1, 2)), [rb], [], SF
        )
        # (the driving term is zero: the person walks at its preferred velocity)
        assert acc[0, 0] == pytest.approx(-weight * expected, rel=1e-4)
        assert acc[0, 1] == pytest.approx(0.0, abs=1e-9)


def test_the_elliptic_semi_minor_axis():
    """2b = sqrt((|r| + |r - s|)^2 - |s|^2): for r = (d, 0) and s = (s, 0), d > s, by hand
    sqrt((2d - s)^2 - s^2); with no step b = |r|."""
    r = np.array([[2.0, 0.0]])
    assert _semi_minor(r, np.array([[0.5, 0.0]]))[0] == pytest.approx(
        0.5 * math.sqrt((2 * 2.0 - 0.5) ** 2 - 0.5**2)
    )
    assert _semi_minor(np.array([[0.3, 0.4]]), np.zeros((1, 2)))[0] == pytest.approx(0.5)


def test_a_wall_repels_with_the_obstacle_potential():
    """A person (radius 0.3 m) centred 0.7 m from the south wall's inner face, walking at it:
    (U0 / R) exp(-0.7 / R), north (Helbing & Molnar's distance from the person's position)."""
    world = WorldSpec(bounds=[0.0, 0.0, 10.0, 8.0])
    polys = obstacle_polygons(world)
    pos, pref = np.array([[5.0, 0.7]]), np.array([[0.0, -1.0]])
    acc = social_force_accelerations(pos, pref, pref, [0.3], NO_ONE, NO_ONE, [], polys, SF)
    assert acc[0, 1] == pytest.approx(SF.u0 / SF.r_obstacle * math.exp(-0.7 / SF.r_obstacle))
    assert acc[0, 0] == pytest.approx(0.0, abs=1e-9)


def test_a_social_force_person_alone_walks_through_a_one_metre_doorway():
    """A wall across a room with a 1.0 m doorway: a person (0.3 m, 1 m/s) walks from one side
    to a point on the other, integrated on its own (no robot, no one else), and gets there.
    (With the obstacle distance taken from the body's surface they stopped 0.8 m short of the
    wall, held by the door frame's corners.)"""
    world = WorldSpec(
        bounds=[0.0, 0.0, 10.0, 8.0],
        boxes=[
            BoxSpec(center=[5.0, 1.75], size=[0.2, 3.5]),
            BoxSpec(center=[5.0, 6.25], size=[0.2, 3.5]),
        ],
    )
    polys = obstacle_polygons(world)
    pos, vel = np.array([[8.0, 4.2]]), np.zeros((1, 2))
    goal = np.array([2.0, 4.1])
    dt = 0.02
    for _ in range(int(20.0 / dt)):
        to_goal = goal - pos[0]
        dist = float(np.hypot(*to_goal))
        pref = (to_goal / dist * min(1.0, dist))[None] if dist > 1e-6 else np.zeros((1, 2))
        acc = social_force_accelerations(pos, vel, pref, [0.3], NO_ONE, NO_ONE, [], polys, SF)
        pos, vel = social_force_step(pos, vel, acc, dt, np.array([1.3]))
    assert np.hypot(*(pos[0] - goal)) < 0.2


def test_polygon_distances_inside_and_out():
    square = [np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])]
    d, away = polygon_distances(np.array([[2.0, 0.5], [0.5, 0.8], [2.0, 2.0]]), square)
    np.testing.assert_allclose(d, [1.0, -0.2, math.sqrt(2.0)])
    np.testing.assert_allclose(away[0], [1.0, 0.0])
    np.testing.assert_allclose(away[1], [0.0, 1.0], atol=1e-12)  # inside: out of it
    np.testing.assert_allclose(away[2], [math.sqrt(0.5)] * 2)


def test_the_agenda_waits_walks_pauses_and_stands():
    """A person who starts at 1 s, walks (0,0) -> (2,0) -> (2,2), halting 1 s into the walk
    for 2 s (behavior stop), then stands: the preferred velocity is zero before 1 s, points
    at each waypoint in turn at the person's speed, is zero during the pause and at the end."""
    spec = PedestrianSpec(
        waypoints=[[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]],
        speed=1.0,
        start_time=1.0,
        behavior="stop",
        behavior_time=1.0,
        behavior_duration=2.0,
        sway=0.0,
    )
    agenda = Agenda.from_routes([pedestrian_route(spec, 0, 0)])
    np.testing.assert_allclose(agenda.waypoints[0], [[0, 0], [1, 0], [2, 0], [2, 2]])
    np.testing.assert_allclose(agenda.pauses[0], [0, 2, 0, 0])
    target, wait = np.zeros(1, int), np.full(1, -np.inf)

    def step(t, pos):
        nonlocal target, wait
        target, wait = advance_agenda(agenda, t, np.array([pos]), target, wait)
        return preferred_velocities(agenda, t, np.array([pos]), target, wait)[0]

    np.testing.assert_allclose(step(0.5, [0.0, 0.0]), [0.0, 0.0])  # before the start
    np.testing.assert_allclose(step(1.0, [0.0, 0.0]), [1.0, 0.0])
    np.testing.assert_allclose(step(2.0, [1.0 - ARRIVAL / 2, 0.0]), [0.0, 0.0])  # the pause
    np.testing.assert_allclose(step(3.9, [1.0, 0.0]), [0.0, 0.0])
    np.testing.assert_allclose(step(4.1, [1.0, 0.0]), [1.0, 0.0])  # on to (2, 0)
    np.testing.assert_allclose(step(5.0, [2.0, 0.1]), [0.0, 1.0], atol=1e-9)  # to (2, 2)
    assert np.linalg.norm(step(7.0, [2.0, 1.9])) < 0.25  # slowing at the last
    np.testing.assert_allclose(step(8.0, [2.0, 2.0]), [0.0, 0.0])


def test_orca_people_pass_each_other_and_a_visible_robot():
    """Two people head-on, 0.1 m offset, and a robot standing off their line: they swap
    sides without touching (centres >= the radii's sum) and keep off the robot."""
    pytest.importorskip("pyrvo")
    from drake_nav.algorithms.crowd import OrcaCrowd

    orca = OrcaCrowd(np.array([0.3, 0.3]), np.array([1.0, 1.0]), [], 0.05, robot_radius=0.18)
    p, v = np.array([[0.0, 0.05], [4.0, -0.05]]), np.zeros((2, 2))
    goals = np.array([[4.0, 0.0], [0.0, 0.0]])
    robot = np.array([2.0, 0.7])
    closest, to_robot = np.inf, np.inf
    for _ in range(300):
        to_goal = goals - p
        dist = np.linalg.norm(to_goal, axis=1, keepdims=True)
        pref = to_goal / np.maximum(dist, 1e-9) * np.minimum(dist, 1.0)
        v = orca.velocities(p, v, pref, robot, np.zeros(2))
        p = p + v * 0.05
        closest = min(closest, np.linalg.norm(p[0] - p[1]))
        to_robot = min(to_robot, np.linalg.norm(p - robot, axis=1).min())
    assert closest >= 0.6 - 1e-3 and to_robot >= 0.3 + 0.18 - 1e-3
    np.testing.assert_allclose(p, goals, atol=0.05)


def _robot_head_on(model, visible):
    """A person walking at 1 m/s at a robot standing in their way, 3 m ahead and 0.25 m off
    their line (less than the radii's sum: a blind one walks into it)."""
    return scenario_from_string(
        f"""
time_limit: 10
world: {{bounds: [0.0, 0.0, 10.0, 6.0]}}
robot: {{start: [5.0, 3.0, 0.0], goal: [9.0, 3.0]}}
pedestrians:
  - {{waypoints: [[2.0, 3.25], [8.0, 3.25]], speed: 1.0, sway: 0.0}}
crowd_model: {{kind: {model}, robot_visible: {str(visible).lower()}}}
"""
    )


def _closest_approach(scenario, t_end=8.0):
    """Simulate the world with the robot's wheels held still: the closest person-robot
    centre distance (ground truth) and the person's final position."""
    builder = DiagramBuilder()
    world = build_world(builder, scenario, seed=0)
    still = builder.AddSystem(ConstantVectorSource(np.zeros(4)))
    builder.Connect(still.get_output_port(), world.robot_desired_state_input)
    peds = LogVectorOutput(world.pedestrian_truth, builder, 0.02)
    robot = LogVectorOutput(world.robot_truth, builder, 0.02)
    diagram = builder.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(t_end)
    ctx = sim.get_context()
    p = peds.FindLog(ctx).data()[:2].T
    r = robot.FindLog(ctx).data()[:2].T
    return float(np.min(np.linalg.norm(p - r, axis=1))), p[-1]


@pytest.mark.parametrize("model", ["orca", "social_force"])
def test_reactive_people_walk_round_a_robot_they_see(model):
    """Ground truth: a blind person (scripted, or reactive with the robot invisible) walks
    through the standing robot; a reactive one who sees it keeps off it (centres farther than
    the radii's sum, 0.3 + 0.177 m) and still reaches the goal side."""
    if model == "orca":
        pytest.importorskip("pyrvo")
    touch = 0.3 + 0.177
    blind, _ = _closest_approach(_robot_head_on("scripted", True))
    assert blind < 0.3
    unseen, _ = _closest_approach(_robot_head_on(model, False))
    assert unseen < touch
    seen, end = _closest_approach(_robot_head_on(model, True))
    assert seen > touch and end[0] > 6.5


def test_a_crowd_model_override_makes_a_scripted_scenarios_people_react():
    """``--set crowd_model.kind=orca`` over a scripted scenario (as a bench reruns a suite
    with reactive people): ground truth, the blind person who walked through the standing
    robot now keeps off it; ``robot_visible=false`` makes them blind again."""
    pytest.importorskip("pyrvo")
    from drake_nav.profiles import configure_scenario

    touch = 0.3 + 0.177
    scripted = _robot_head_on("scripted", True)
    seen = configure_scenario(scripted, "default", ["crowd_model.kind=orca"])
    assert scripted.crowd_model.kind == "scripted"  # the loaded scenario is not changed
    assert _closest_approach(seen)[0] > touch
    unseen = configure_scenario(
        scripted, "default", ["crowd_model.kind=orca", "crowd_model.robot_visible=false"]
    )
    assert _closest_approach(unseen)[0] < touch


def test_crowd_simulator_system_fix_value():
    """FixValue -> one update: a social-force person at rest, 0.5 s after their start, heads
    for their waypoint (velocity along +x after one 50 ms step: (v0 / tau) dt = 0.1 m/s with
    no one near); a scripted person's row stays zero."""
    specs = [
        PedestrianSpec(waypoints=[[1.0, 1.0], [4.0, 1.0]], speed=1.0, sway=0.0),
        PedestrianSpec(waypoints=[[1.0, 4.0], [4.0, 4.0]], speed=1.0, sway=0.0),
    ]
    routes = [pedestrian_route(s, 0, i) for i, s in enumerate(specs)]
    dut = CrowdSimulator(
        Agenda.from_routes(routes),
        radii=np.array([0.3, 0.3]),
        models=["social_force", "scripted"],
        polygons=[],
        robot_radius=0.177,
        robot_visible=True,
        rate_hz=20.0,
    )
    context = dut.CreateDefaultContext()
    dut.GetInputPort("pedestrian_states").FixValue(
        context, np.array([1.0, 1.0, 0.0, 0.0, 1.0, 4.0, 0.0, 0.0])
    )
    dut.GetInputPort("robot_state").FixValue(context, np.array([9.0, 9.0, 0.0, 0.0, 0.0]))
    Simulator(dut, context).AdvanceTo(0.06)
    out = dut.GetOutputPort("desired_velocities").Eval(context)
    # Two updates (t = 0, 0.05 s) from the same fixed state: each reads v = 0.
    assert out[0] == pytest.approx(1.0 / SF.tau * 0.05, rel=0.05) and abs(out[1]) < 1e-3
    np.testing.assert_array_equal(out[2:], [0.0, 0.0])


def test_a_bad_crowd_model_names_the_field():
    with pytest.raises(Exception, match=r"crowd_model.kind = 'orka': unknown crowd model"):
        scenario_from_string(
            "world: {bounds: [0,0,5,5]}\nrobot: {start: [1,1,0], goal: [4,4]}\n"
            "crowd_model: {kind: orka}\n"
        )
    with pytest.raises(Exception, match=r"pedestrians\[0\].model = 'rvo'"):
        scenario_from_string(
            "world: {bounds: [0,0,5,5]}\nrobot: {start: [1,1,0], goal: [4,4]}\n"
            "pedestrians: [{waypoints: [[1,4],[4,4]], speed: 1.0, model: rvo}]\n"
        )


def test_reactive_episodes_are_deterministic():
    s = _robot_head_on("social_force", True)
    s.time_limit = 4.0
    s2 = dc.replace(s)
    a, _ = _closest_approach(s, 4.0)
    b, _ = _closest_approach(s2, 4.0)
    assert a == b


def _generated(kind, seed, **kw):
    from drake_nav.pedestrians import generated_pedestrians

    fields = ", ".join(f"{k}: {v}" for k, v in kw.items())
    s = scenario_from_string(
        f"""
world: {{bounds: [0.0, 0.0, 12.0, 12.0], walls: false}}
robot: {{start: [6.0, 2.0, 1.57], goal: [6.0, 10.0]}}
generator: {{kind: {kind}{", " + fields if fields else ""}}}
"""
    )
    return s, generated_pedestrians(s, seed)


def test_circle_crossing_people_start_on_the_circle_and_walk_to_the_opposite_point():
    centre = np.array([6.0, 6.0])
    for seed in range(10):
        _, people = _generated("circle_crossing", seed)
        assert len(people) == 5
        starts = np.array([p.waypoints[0] for p in people])
        goals = np.array([p.waypoints[1] for p in people])
        # On the 4 m circle up to the +-0.5 m offset per axis; the goal is the reflection.
        r = np.linalg.norm(starts - centre, axis=1)
        assert np.all(np.abs(r - 4.0) <= math.sqrt(2) * 0.5 + 1e-9)
        np.testing.assert_allclose(goals, 2 * centre - starts)
        # Clear of each other (0.3 + 0.3 + 0.2 m) and of the robot's start and goal.
        pts = np.vstack([starts, goals])
        for i in range(5):
            others = np.delete(pts, [i, i + 5], axis=0)
            assert np.min(np.linalg.norm(others - starts[i], axis=1)) >= 0.8 - 1e-9
        assert np.min(np.linalg.norm(starts - [6.0, 2.0], axis=1)) >= 0.3 + 0.177 + 0.2
        assert all(p.speed == 1.0 and p.radius == 0.3 for p in people)
    a, b, c = (_generated("circle_crossing", k)[1] for k in (3, 3, 4))
    assert [p.waypoints for p in a] == [p.waypoints for p in b] != [p.waypoints for p in c]


def test_square_crossing_people_cross_from_one_half_to_the_other():
    for seed in range(10):
        _, people = _generated("square_crossing", seed, people=8)
        for p in people:
            (sx, sy), (gx, gy) = p.waypoints
            assert (sx - 6.0) * (gx - 6.0) <= 0.0  # opposite halves
            assert max(abs(sx - 6.0), abs(sy - 6.0), abs(gx - 6.0), abs(gy - 6.0)) <= 5.0


def test_a_generator_with_too_many_people_for_the_room_names_the_field():
    with pytest.raises(Exception, match=r"generator.people = 50: no clear start"):
        _generated("circle_crossing", 0, people=50, radius=1.0)


def test_the_world_adds_the_generated_people_for_the_seed():
    s, people = _generated("circle_crossing", 7, people=3)
    builder = DiagramBuilder()
    world = build_world(builder, s, seed=7)
    assert len(world.pedestrians) == 3 and len(world.scenario.pedestrians) == 3
    np.testing.assert_allclose(
        [r.points[0] for r in world.routes], [p.waypoints[0] for p in people]
    )
