"""GVOSelector (paper Algorithm 3, eq. 7-8): unit cases, the system, a closed loop."""

import dataclasses as dc

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_nav import load_scenario
from drake_nav.algorithms.gvo import gvo_decide
from drake_nav.algorithms.gvo_actions import derived_thresholds, sample_actions
from drake_nav.algorithms.gvo_people import TRAILING_CONE, person_density, trailing, trailing_reach
from drake_nav.algorithms.gvo_static import TURN_IN_PLACE_MIN
from drake_nav.algorithms.kinematics import arc_poses
from drake_nav.messages import Tracks
from drake_nav.params import GVOParams, PlatformParams
from drake_nav.systems.gvo import GVOSelector

#: Every addition to Algorithm 3 on, the paper's static range off (the defaults switch some
#: of them off: docs/gvo.md): each test of an addition here switches it off against this.
GP = dc.replace(
    GVOParams(),
    static_map=True,
    turn_away=True,
    trailing_reach=True,
    brake_aware_fallback=True,
    contact_fallback=True,
    stale_stop=True,
    path_static_range=False,
)
PL = PlatformParams()
NO_TRACKS = (np.zeros((0, 4)), np.zeros((0, 4, 4)), np.zeros(0))
ORIGIN = np.array([0.0, 0.0, 0.0])


def line(p0, p1, n=300):
    t = np.linspace(0, 1, n)[:, None]
    return np.asarray(p0) + t * (np.asarray(p1) - np.asarray(p0))


def decide(points, u_star=(1.0, 0.0), pose=ORIGIN, tracks=NO_TRACKS, params=GP):
    return gvo_decide(
        np.asarray(pose, float), np.asarray(u_star, float), points, *tracks, params, PL
    )


def test_thresholds_come_from_the_platform():
    th = derived_thresholds(GP, PL)
    t_stop = PL.v_max / PL.a_max
    assert th.t_s_th == pytest.approx(1.5 * t_stop)
    assert th.t_c_th < th.t_d_th
    assert th.dis_sta == pytest.approx(PL.v_max * th.t_s_th + PL.robot_radius + GP.static_margin)
    fixed = derived_thresholds(dc.replace(GP, t_s_th=0.5, dis_sta=1.0), PL)
    assert (fixed.t_s_th, fixed.dis_sta) == (0.5, 1.0)


def test_nothing_near_passes_u_star_through():
    d = decide(np.zeros((0, 2)), u_star=(0.7, 0.2))
    assert d.mode == "follow"
    np.testing.assert_array_equal(d.command, [0.7, 0.2])


def test_wall_ahead_rejects_straight_and_accepts_turning():
    wall = line([0.9, -3.0], [0.9, 3.0])
    d = decide(wall)
    straight_fast = (np.abs(d.actions[:, 1]) < 1e-9) & (d.actions[:, 0] >= 0.8)
    assert straight_fast.any() and not d.accepted[straight_fast].any()
    turning = d.accepted & (np.abs(d.actions[:, 1]) > 1.0) & (d.actions[:, 0] > 0.2)
    assert turning.any()
    assert d.mode == "avoid" and not np.allclose(d.command, [1.0, 0.0])
    # The chosen action really keeps the robot off the wall for t_s_th (eq. 7-8 arcs).
    t = np.linspace(0, derived_thresholds(GP, PL).t_s_th, 50)
    poses = arc_poses(ORIGIN, d.command[0], d.command[1], t)
    assert np.all(poses[:, 0] < 0.9 - PL.robot_radius)


def test_wall_beside_moving_away_rejects_nothing_on_the_way():
    wall = line([-3.0, 0.45], [4.0, 0.45])
    d = decide(wall, u_star=(0.8, -0.4), pose=[0.0, 0.0, -0.2])
    horizon = max(derived_thresholds(GP, PL).t_s_th, derived_thresholds(GP, PL).t_d_th)
    assert d.accepted[0] and d.t_min[0] == pytest.approx(horizon)
    np.testing.assert_allclose(d.command, [0.8, -0.4])


def test_boxed_in_stops():
    ring = 0.2 * np.column_stack(
        [np.cos(np.linspace(0, 2 * np.pi, 200)), np.sin(np.linspace(0, 2 * np.pi, 200))]
    )
    d = decide(ring)
    assert d.mode == "stop" and "collides" in d.reason
    np.testing.assert_array_equal(d.command, [0.0, 0.0])
    # A wider box: only standing (or turning in place) is safe, and standing is nearest u*.
    d = decide(ring * 1.8)
    np.testing.assert_allclose(d.command, [0.0, 0.0])


def test_inside_the_margin_beside_a_wall_escapes_instead_of_freezing():
    """Noisy or newly mapped points 0.2 m from the centre (inside robot radius + margin, outside
    the footprint), the robot at rest turned 0.5 rad away from them: standing still violates
    at once and nothing it can reach in 0.1 s gets out, so the paper's rule stops for good;
    the escape must move it, slowly and only away from the wall (the wall's geometry is the
    judge)."""
    wall = line([-3.0, 0.2], [3.0, 0.2], 600)
    limit = PL.robot_radius + GP.static_margin
    assert 0.2 < limit
    pose = np.array([0.0, 0.0, -0.5])

    def standing(params):  # at rest: the acceleration window, as in the closed loop
        return gvo_decide(
            pose, np.array([0.5, 0.0]), wall, *NO_TRACKS, params, PL, np.zeros(2), 0.3
        )

    assert standing(dc.replace(GP, escape_speed=None)).mode == "stop"
    d = standing(GP)
    assert d.mode == "avoid" and d.accepted.any() and d.command[0] > 0.0
    assert d.reason.startswith("escape: 0.1") and "inside the 0.23 m margin" in d.reason
    t = np.linspace(0, derived_thresholds(GP, PL).t_s_th, 50)
    # Every accepted action is slow, never nears the wall (up to the 5 cm distance grid), and
    # ends out of the margin (less the grid's half diagonal).
    for v, w in d.actions[d.accepted]:
        y = arc_poses(pose, v, w, t)[:, 1]
        assert v <= GP.escape_speed + 1e-9
        assert np.all(y <= 0.05)
        assert 0.2 - y[-1] >= limit - 0.036


def test_straight_actions_are_exact_lines():
    actions = sample_actions([0.5, 0.0], PL, 100)
    assert np.any(actions[:, 1] == 0.0)
    poses = arc_poses(ORIGIN, 0.5, 0.0, np.array([1.0, 2.0]))
    np.testing.assert_array_equal(poses[:, :2], [[0.5, 0.0], [1.0, 0.0]])
    assert actions.shape[0] >= 100 and np.allclose(actions[0], [0.5, 0.0])
    assert np.allclose(actions[1], [0.0, 0.0])
    assert actions[:, 0].min() >= PL.v_min and actions[:, 0].max() <= PL.v_max
    assert np.abs(actions[:, 1]).max() <= PL.w_max + 1e-12


def person(x, y, vx, vy, sp=0.05, sv=0.2):
    return (
        np.array([[x, y, vx, vy]]),
        np.diag([sp**2, sp**2, sv**2, sv**2])[None],
        np.array([0.3]),
    )


def test_person_head_on_is_avoided():
    d = decide(np.zeros((0, 2)), tracks=person(3.0, 0.0, -1.0, 0.0))
    assert d.mode == "avoid" and not d.accepted[0]
    assert abs(d.command[1]) > 0.1  # it turns away


def test_a_larger_covariance_never_rejects_fewer():
    tight = decide(np.zeros((0, 2)), tracks=person(2.5, 0.3, -0.8, 0.0, sp=0.05, sv=0.1))
    loose = decide(np.zeros((0, 2)), tracks=person(2.5, 0.3, -0.8, 0.0, sp=0.3, sv=0.5))
    assert (~loose.accepted).sum() >= (~tight.accepted).sum()
    assert np.all(~tight.accepted <= ~loose.accepted)  # every rejection stays rejected


def test_density_is_one_at_contact_and_p_th_is_a_mahalanobis_radius():
    means, covs, radii = person(0.0, 1.0, 0.0, 0.0, sp=0.1)
    pos = np.array([[[0.0, 1.0 - 0.3 - 0.177 + 0.01]]])  # overlapping: the offset is gone
    assert person_density(pos, np.array([0.0]), means, covs, radii, 0.177)[0, 0, 0] == 1.0
    # At 2 sigma beyond contact f_d = exp(-2) < p_th = 0.1 < exp(-1/2 (2.1)^2)... so
    # f_d > p_th exactly inside sqrt(-2 ln p_th) = 2.146 sigma.
    r = np.sqrt(-2 * np.log(GP.p_th))
    for k, expect in ((r - 0.01, True), (r + 0.01, False)):
        pos = np.array([[[0.0, 1.0 - 0.3 - 0.177 - k * 0.1]]])
        f = person_density(pos, np.array([0.0]), means, covs, radii, 0.177)[0, 0, 0]
        assert (f > GP.p_th) == expect


@pytest.mark.parametrize(
    "kwargs,reason",
    [
        (dict(pose=[np.nan, 0, 0]), "robot_pose"),
        (dict(u_star=(np.nan, 0.0)), "reference_action"),
        (dict(points=np.array([[np.nan, 1.0]])), "static_points"),
        (dict(tracks=person(np.nan, 0, 0, 0)), "tracks"),
    ],
)
def test_nan_anywhere_stops_with_the_reason(kwargs, reason):
    args = dict(points=np.zeros((0, 2)))
    args.update(kwargs)
    d = decide(**args)
    assert d.mode == "invalid" and reason in d.reason
    np.testing.assert_array_equal(d.command, [0.0, 0.0])


def test_system_fixvalue_eval():
    dut = GVOSelector(GP, PL, period=1.0 / 15.0)
    context = dut.CreateDefaultContext()
    dut.GetInputPort("reference_action").FixValue(context, np.array([1.0, 0.0]))
    dut.GetInputPort("robot_pose").FixValue(context, ORIGIN)
    dut.GetInputPort("robot_velocity").FixValue(context, np.array([1.0, 0.0]))
    dut.GetInputPort("static_points").FixValue(context, line([0.9, -3], [0.9, 3]))
    m, c, r = person(5.0, 5.0, 0.0, 0.0)
    tracks = Tracks([7], m, c, [1.0], [5], [0], [False], [True], radii=r)
    dut.GetInputPort("tracks").FixValue(context, tracks)
    Simulator(dut, context).AdvanceTo(0.01)
    command = dut.GetOutputPort("command").Eval(context)
    diag = dut.GetOutputPort("diagnostics").Eval(context)
    assert diag.mode == "avoid" and not np.allclose(command, [1.0, 0.0])
    chosen = np.flatnonzero(np.all(np.isclose(diag.actions, command), axis=1))
    assert diag.verdicts[chosen].any()  # the command is one of the accepted actions
    assert diag.accepted + diag.rejected == len(diag.actions) and diag.rejected > 0
    assert len(diag.verdicts) == len(diag.actions) == len(diag.t_min)


def test_system_avoids_a_mapped_wall_the_scan_cannot_see():
    """A hard left turn sweeps into a wall that is only in the static map (behind, in the
    lidar's blind sector): with the map the arc is rejected, without it it is followed."""
    from drake_nav.messages import StaticMap

    log_odds = np.zeros((100, 100))  # 5 cm cells from (-2.5, -2.5)
    log_odds[59, 30:70] = 3.0  # a wall along y = 0.475 m, x in [-1, 1]
    wall_map = StaticMap(np.array([-2.5, -2.5]), 0.05, log_odds, 0.5, t=1.0)
    u_star = np.array([0.8, 2.0])  # radius 0.4 m: the arc reaches y = 0.8 m

    def run(with_map):
        dut = GVOSelector(GP, PL, period=1.0 / 15.0)
        context = dut.CreateDefaultContext()
        dut.GetInputPort("reference_action").FixValue(context, u_star)
        dut.GetInputPort("robot_pose").FixValue(context, ORIGIN)
        dut.GetInputPort("robot_velocity").FixValue(context, u_star)
        dut.GetInputPort("static_points").FixValue(context, np.zeros((0, 2)))
        dut.GetInputPort("tracks").FixValue(context, Tracks.empty())
        if with_map:
            dut.GetInputPort("static_map").FixValue(context, wall_map)
        Simulator(dut, context).AdvanceTo(0.01)
        return dut.GetOutputPort("command").Eval(context), dut.GetOutputPort("diagnostics").Eval(
            context
        )

    command, diag = run(False)
    assert diag.mode == "follow"
    np.testing.assert_allclose(command, u_star)
    command, diag = run(True)
    assert diag.mode in ("avoid", "stop") and not np.allclose(command, u_star)
    poses = arc_poses(ORIGIN, command[0], command[1], np.arange(0.1, 1.2, 0.05))
    assert np.max(poses[:, 1]) < 0.475 - PL.robot_radius  # the chosen arc keeps off the wall


# --- closed loop: world, lidar, perception, a straight-to-goal reference, GVO ---------------
# (the navigation diagram's "gvo" method is exactly that minimal diagram)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["head_on", "crossing"])
@pytest.mark.parametrize("seed", [0, 1])
def test_closed_loop_keeps_its_distance_and_reaches_the_goal(name, seed):
    from drake_nav.episode import run_episode

    s = load_scenario(name)
    r = run_episode(s, "gvo", seed=seed)
    # Ground truth, from the logged trajectory (not the monitor's own figures): the true
    # surface-to-surface distance to the person, and the distance to the goal.
    T = r.trajectory
    x, y, px, py = T[:, 1], T[:, 2], T[:, 6], T[:, 7]
    gap = np.hypot(x - px, y - py) - PL.robot_radius - s.pedestrians[0].radius
    assert np.min(gap) >= 0.2
    # The log's last sample may precede the monitor's verdict by one 10 ms period (<= 1 cm).
    reach = np.min(np.hypot(x - s.robot.goal[0], y - s.robot.goal[1]))
    assert reach <= s.robot.goal_tolerance + 0.01
    assert r.outcome == "success"


def test_headway_keeps_a_gap_that_grows_with_speed():
    """A person stands beside the straight way, 0.5 m between surfaces at the closest point
    (reached within the 2.7 s people window at both speeds): more than person_margin plus the
    2.15-sigma reach of p_th (0.25 + at most 0.14 m). Without a headway the straight action is
    safe at any speed; with 0.3 s, at 1 m/s it must keep 0.3 m more (about 0.66 m: rejected),
    at 0.25 m/s 0.075 m more (at most 0.46 m: accepted)."""
    y = 0.5 + 0.3 + PL.robot_radius  # the person's centre: gap + its radius + the robot's
    tracks = person(0.6, y, 0.0, 0.0, sv=0.02)
    with_headway = dc.replace(GP, headway=0.3)
    for v in (1.0, 0.25):
        assert decide(np.zeros((0, 2)), u_star=(v, 0.0), tracks=tracks).accepted[0]
    fast = decide(np.zeros((0, 2)), u_star=(1.0, 0.0), tracks=tracks, params=with_headway)
    slow = decide(np.zeros((0, 2)), u_star=(0.25, 0.0), tracks=tracks, params=with_headway)
    assert not fast.accepted[0] and slow.accepted[0]


def test_the_robot_trails_the_walkers_ahead_who_walk_away_from_it():
    """Robot at the origin facing +x. Trailed: ahead, walking, the velocity within
    TRAILING_CONE (60 degrees) of the line from the robot to them."""
    inside, outside = TRAILING_CONE - 0.1, TRAILING_CONE + 0.1
    rows = [
        ([1.0, 0.0, 1.0, 0.0], True),  # ahead, walking the robot's way
        ([1.0, 0.0, np.cos(inside), np.sin(inside)], True),
        ([1.0, 0.0, np.cos(outside), np.sin(outside)], False),  # crossing
        ([1.0, 0.0, -1.0, 0.0], False),  # head-on
        ([-1.0, 0.0, -1.0, 0.0], False),  # behind, walking away
        ([1.0, 1.0, 0.0, 1.0], True),  # ahead on the left, away along the line (45 deg)
        ([1.0, 0.0, 0.0, 0.0], False),  # standing
    ]
    means = np.array([r for r, _ in rows])
    np.testing.assert_array_equal(trailing(ORIGIN, means), [t for _, t in rows])
    # The tracker's flags decide who walks where given.
    flags = np.array([False] + [True] * (len(rows) - 1))
    assert not trailing(ORIGIN, means, flags)[0]
    # Turned round (facing -x), the one behind is the one trailed.
    assert trailing(np.array([0.0, 0.0, np.pi]), means).tolist()[3:5] == [False, True]
    with pytest.raises(ValueError, match=r"track_moving: shape \(2,\), expected \(7,\)"):
        trailing(ORIGIN, means, np.array([True, False]))


def test_trailing_reach_is_the_ground_a_walker_turning_back_closes_while_the_robot_stops():
    """(s_p + v) (reaction_time + v / a_max), by hand: s_p = 1.2 m/s, a_max = 2 m/s^2,
    reaction 0.1 s; v = 0.8 m/s: 2.0 x 0.5 = 1.0 m; v = 0: 1.2 x 0.1 = 0.12 m. Off
    (reaction_time 0): None; a head-on walker: 0."""
    means = np.array([[1.0, 0.0, 1.2, 0.0], [2.0, 0.0, -1.0, 0.0]])
    reach = trailing_reach(np.array([0.8, 0.0]), ORIGIN, means, None, GP, PL)
    np.testing.assert_allclose(reach, [[1.0, 0.0], [0.12, 0.0]])
    assert (
        trailing_reach(np.array([0.8]), ORIGIN, means, None, dc.replace(GP, reaction_time=0.0), PL)
        is None
    )


def test_behind_a_walker_the_robot_keeps_the_gap_it_needs_to_stop_if_they_turn_back():
    """A walker 0.6 m (surfaces) beyond person_margin ahead, walking away at 1 m/s; the
    follower asks for 1 m/s. Without the trailing reach (reaction_time 0) the robot follows
    at 1 m/s (the gap stays). With 0.1 s: the fastest action that keeps
    (1 + v)(0.1 + v / 2) <= 0.6 m solves v^2 + 1.2 v - 1 = 0, v = 0.566 m/s (less the
    p_th reach of the small covariance). Head-on (walking toward the robot) the reach is not
    applied: the decision is the same with and without it."""
    x = PL.robot_radius + 0.3 + GP.person_margin + 0.6
    away = person(x, 0.0, 1.0, 0.0, sp=0.02, sv=0.02)
    off = dc.replace(GP, reaction_time=0.0)
    free = decide(np.zeros((0, 2)), tracks=away, params=off)
    assert free.accepted[0]
    np.testing.assert_allclose(free.command, [1.0, 0.0])
    kept = decide(np.zeros((0, 2)), tracks=away)
    assert not kept.accepted[0]
    v_bound = (-1.2 + np.sqrt(1.2**2 + 4.0)) / 2.0
    assert 0.35 < kept.command[0] <= v_bound
    head_on = person(x + 2.0, 0.0, -1.0, 0.0, sp=0.02, sv=0.02)
    a = decide(np.zeros((0, 2)), tracks=head_on)
    b = decide(np.zeros((0, 2)), tracks=head_on, params=off)
    np.testing.assert_array_equal(a.command, b.command)
    np.testing.assert_array_equal(a.accepted, b.accepted)


def test_standing_headway_slows_the_robot_only_beside_people_who_stand():
    """A person 0.6 m between surfaces beside the straight way (closest point reached within
    the people window). Standing, with standing_headway 0.5 s: at 1 m/s the straight action
    must keep 0.5 m more than person_margin + the p_th reach (about 0.89 m: rejected), at
    0.25 m/s 0.125 m more (at most 0.53 m: accepted). The same track flagged walking (its
    velocity still zero) gets no extra reach (accepted at 1 m/s); without flags every track
    counts as walking (the paper's GVO)."""
    y = 0.6 + 0.3 + PL.robot_radius
    tracks = person(0.6, y, 0.0, 0.0, sv=0.02)
    params = dc.replace(GP, standing_headway=0.5)

    def at(v, moving):
        return gvo_decide(
            ORIGIN, np.array([v, 0.0]), np.zeros((0, 2)), *tracks, params, PL,
            track_moving=moving,
        )  # fmt: skip

    stands, walks = np.array([False]), np.array([True])
    assert not at(1.0, stands).accepted[0]
    assert at(0.25, stands).accepted[0]
    assert at(1.0, walks).accepted[0]
    assert at(1.0, None).accepted[0]
    with pytest.raises(ValueError, match=r"track_moving: shape \(2,\), expected \(1,\)"):
        at(1.0, np.array([True, False]))


def test_system_slows_beside_a_track_that_stands_and_not_one_that_walks():
    """GVOSelector passes the tracks' moving flags: the same person beside the way (as
    above), flagged standing, slows the robot below 1 m/s; flagged walking, it is followed at
    1 m/s (standing_headway 0.5 s; the default, 0, is off)."""
    y = 0.6 + 0.3 + PL.robot_radius
    m, c, r = person(0.6, y, 0.0, 0.0, sv=0.02)
    commands = []
    for moving in (False, True):
        dut = GVOSelector(dc.replace(GP, standing_headway=0.5), PL, period=1.0 / 15.0)
        context = dut.CreateDefaultContext()
        dut.GetInputPort("reference_action").FixValue(context, np.array([1.0, 0.0]))
        dut.GetInputPort("robot_pose").FixValue(context, ORIGIN)
        dut.GetInputPort("robot_velocity").FixValue(context, np.array([1.0, 0.0]))
        dut.GetInputPort("static_points").FixValue(context, np.zeros((0, 2)))
        tracks = Tracks([3], m, c, [5.0], [50], [0], [moving], [True], radii=r)
        dut.GetInputPort("tracks").FixValue(context, tracks)
        Simulator(dut, context).AdvanceTo(0.01)
        commands.append(dut.GetOutputPort("command").Eval(context))
    standing, walking = commands
    assert standing[0] < 0.9
    np.testing.assert_allclose(walking, [1.0, 0.0])


def _at_rest(points, u_star):
    return gvo_decide(
        ORIGIN, np.asarray(u_star, float), points, *NO_TRACKS, GP, PL,
        velocity=np.zeros(2), acceleration_window=0.3,
    )  # fmt: skip


def test_nothing_forward_admissible_turns_away_from_a_wall_end():
    """A wall's end ahead on the left (0.29 m from the centre, 60 degrees left; the wall runs
    on at 41 degrees): outside robot radius + static margin (0.227 m, after the distance
    grid's slack), but the forward arcs near the reference that the robot at rest reaches in
    the acceleration window enter it. The reference asks to go on, turning left
    toward the wall: the accepted action nearest it would be a slow turn toward the wall (in
    the paper's scene4 the robot stood like that at a wall's end to the timeout); instead it
    turns away, right. The mirror image turns left; with points ahead on both sides (a
    passage) it does not turn away."""
    end = 0.29 * np.array([np.cos(np.pi / 3), np.sin(np.pi / 3)])
    left = line(end, end + 1.5 * np.array([np.cos(np.deg2rad(41)), np.sin(np.deg2rad(41))]))
    d = _at_rest(left, (0.8, 0.1))
    assert d.mode == "avoid" and "turn away" in d.reason and "on the left" in d.reason
    assert d.command[1] < 0.0  # away, right
    # ... and if it stands, it turns at TURN_IN_PLACE_MIN at least (it was 0.04 rad/s).
    assert d.command[0] > 0.05 or d.command[1] <= -TURN_IN_PLACE_MIN
    assert d.accepted[np.flatnonzero(np.all(d.actions == d.command, axis=1))].all()
    # Without it: the accepted action nearest the reference, a slow turn left.
    nearest = np.argmin(
        np.where(d.accepted, (d.actions[:, 0] - 0.8) ** 2 + 0.3 * (d.actions[:, 1] - 0.1) ** 2, 9)
    )
    assert d.actions[nearest, 0] <= 0.05 and d.actions[nearest, 1] > 0.0
    right = left * np.array([1.0, -1.0])
    d = _at_rest(right, (0.8, -0.1))
    assert d.command[1] > 0.0  # away, left (here the grid leaves a forward arc that way)
    d = _at_rest(np.vstack([left, right]), (0.8, 0.1))
    assert "turn away" not in d.reason


def test_inside_the_margin_facing_a_wall_turns_in_place_to_escape():
    """Stopped against a wall it faces (0.2 m ahead: inside robot radius + margin): every arc
    the robot at rest reaches comes closer, and standing violates, so the escape of slow arcs
    has nothing and the robot would stop for good (the paper's scene4, seed 1, to the
    timeout). A turn in place moves no part of the round robot: it is the escape here; boxed
    in (test_boxed_in_stops) it is not offered."""
    wall = line([0.2, -3.0], [0.2, 3.0], 600)

    def facing(params):
        return gvo_decide(
            ORIGIN, np.array([0.5, 0.0]), wall, *NO_TRACKS, params, PL, np.zeros(2), 0.3
        )

    d = facing(GP)
    assert d.mode == "avoid" and d.reason.startswith("escape")
    assert d.command[0] == 0.0 and abs(d.command[1]) >= 0.2
    moving = d.accepted & (d.actions[:, 0] > 0.0)
    assert not moving.any()  # no arc escapes: the turn is the last resort


def test_the_turn_in_place_escape_turns_away_from_the_wall():
    """Inside the margin with a wall across its front left (0.21 m off, 45 degrees left) and a
    reference that turns a little left: the turn in place turns right, away from the wall.
    The turn nearest the reference (left, toward it) opens no forward arc, and a robot that
    took it and then the turn back swung to and fro beside a wall for 35 s (scene3 seed 7)."""
    t = np.linspace(-3.0, 3.0, 600)
    wall = np.column_stack([0.15 + t, 0.15 - t])  # the line x + y = 0.3
    d = gvo_decide(ORIGIN, np.array([0.7, 0.05]), wall, *NO_TRACKS, GP, PL, np.zeros(2), 0.3)
    assert d.mode == "avoid" and d.reason.startswith("escape")
    assert d.command[0] == 0.0 and d.command[1] <= -0.2


def people(*rows, sp=0.05, sv=0.1):
    """Several tracks [x, y, vx, vy], radius 0.3 m."""
    means = np.array(rows, float)
    covs = np.repeat(np.diag([sp**2, sp**2, sv**2, sv**2])[None], len(means), 0)
    return means, covs, np.full(len(means), 0.3)


def crossing_committed(v0=1.4):
    """The robot at 1.4 m/s along +x is crossing a walker's line: the walker, 0.85 m to its
    left and 5 cm ahead (0.37 m between surfaces, under person_margin + its reach), walks
    at 1.2 m/s toward the robot's line."""
    return ORIGIN, np.array([v0, 0.0]), person(0.05, 0.85, 0.0, -1.2, sp=0.02, sv=0.05)


def braking_contact(v0, a, ped_x, ped_y0, ped_v, r_sum, t_end=2.0):
    """Robot braking from v0 at a along +x; a person at (ped_x, ped_y0) walking along -y at
    ped_v: the first contact time and the robot's speed then (None if none)."""
    for t in np.arange(0.0, t_end, 0.001):
        tb = min(t, v0 / a)
        x = v0 * tb - 0.5 * a * tb * tb
        y = ped_y0 - ped_v * t
        if np.hypot(x - ped_x, y) < r_sum:
            return t, max(v0 - a * t, 0.0)
    return None


def test_contact_fallback_goes_on_where_a_stop_is_walked_into():
    pose, vel, tracks = crossing_committed()
    r_sum = PL.robot_radius + 0.3
    # The physics, independent of the GVO: braking at a_max from here, the walker reaches
    # the robot while it still moves faster than 0.1 m/s.
    hit = braking_contact(vel[0], PL.a_max, 0.05, 0.85, 1.2, r_sum)
    assert hit is not None and hit[1] > 0.1
    u_star = vel.copy()
    args = dict(velocity=vel, acceleration_window=GP.acceleration_window)
    no_fallback = dc.replace(GP, contact_fallback=False)
    paper = gvo_decide(pose, u_star, np.zeros((0, 2)), *tracks, no_fallback, PL, **args)
    assert paper.mode == "stop"
    d = gvo_decide(pose, u_star, np.zeros((0, 2)), *tracks, GP, PL, **args)
    assert d.mode == "avoid" and "touching no one" in d.reason
    v, w = d.command
    assert 1.0 < v <= vel[0] + 1e-9  # goes on, never faster than now
    # Along the chosen arc the walker (straight on at 1.2 m/s) never touches the robot.
    t = np.arange(0.0, 2.7, 0.01)
    xy = arc_poses(pose, np.array([[v]]), np.array([[w]]), t[None])[0, :, :2]
    gap = np.hypot(xy[:, 0] - 0.05, xy[:, 1] - (0.85 - 1.2 * t)) - r_sum
    assert gap.min() > 0.05


def test_contact_fallback_never_speeds_up():
    """The same walker, the robot at 1.0 m/s: only faster arcs (up to 1.6 m/s in the
    acceleration window) would pass in front touching no one, so it does not take them
    (speeding up on the estimate of a walker just seen is how an emergency becomes a
    collision at speed)."""
    pose, vel, tracks = crossing_committed(1.0)
    d = gvo_decide(
        pose,
        np.array([1.4, 0.0]),
        np.zeros((0, 2)),
        *tracks,
        GP,
        PL,
        velocity=vel,
        acceleration_window=GP.acceleration_window,
    )
    assert d.actions[:, 0].max() > 1.3
    assert d.command[0] <= 1.0 + 1e-9


def accelerating_gap(v, w, ped, t_end=2.7, a=PL.a_max):
    """The least gap between the surfaces of the robot and a walker (x, y, vx, vy) walking
    straight on, the robot starting at rest at the origin along +x and speeding up at a to
    the arc (v, w) (forward Euler, 1 ms)."""
    x = y = th = speed = 0.0
    gap = np.inf
    for t in np.arange(0.0, t_end, 0.001):
        px, py = ped[0] + ped[2] * t, ped[1] + ped[3] * t
        gap = min(gap, np.hypot(x - px, y - py) - PL.robot_radius - 0.3)
        speed = min(speed + a * 0.001, v)
        x, y = x + speed * np.cos(th) * 0.001, y + speed * np.sin(th) * 0.001
        th += (w * speed / v if v > 0 else w) * 0.001
    return gap


def test_hit_escape_leaves_the_line_of_a_walker_who_would_walk_into_the_standing_robot():
    """A robot at rest; a walker 1.6 m to its left walks at 1 m/s straight at it. No action
    keeps person_margin; standing still, the walker reaches it (the physics, independent of
    the GVO). Without ``hit_escape`` the paper's longest-lasting action is taken, a tight arc
    that curls back into the walker; with it the robot drives off an arc that, speeding up at
    a_max from rest, never touches them."""
    ped = (0.0, 1.6, 0.0, -1.0)
    tracks = person(*ped, sp=0.1, sv=0.14)
    assert np.hypot(ped[0], ped[1] + ped[3] * 1.5) < PL.robot_radius + 0.3  # standing: hit
    args = dict(velocity=np.zeros(2), acceleration_window=GP.acceleration_window)
    u_star = np.array([0.8, 0.0])
    off = gvo_decide(ORIGIN, u_star, np.zeros((0, 2)), *tracks, GP, PL, **args)
    assert not GP.hit_escape and not off.accepted.any() and "longest" in off.reason
    assert accelerating_gap(*off.command, ped) < 0.0  # that arc curls back into the walker
    on = gvo_decide(
        ORIGIN, u_star, np.zeros((0, 2)), *tracks, dc.replace(GP, hit_escape=True), PL, **args
    )
    assert on.mode == "avoid" and "standing here a person reaches the robot" in on.reason
    v, w = on.command
    assert v > 0.3
    assert accelerating_gap(v, w, ped) > 0.0


def test_hit_escape_never_goes_faster_than_now_or_than_asked():
    """The same walker with the follower asking 0.5 m/s of a robot at rest: the arcs that
    keep off the walker are faster (0.8 m/s), so the escape takes none of them; the paper's
    choice stands."""
    ped = (0.0, 1.6, 0.0, -1.0)
    tracks = person(*ped, sp=0.1, sv=0.14)
    args = dict(velocity=np.zeros(2), acceleration_window=GP.acceleration_window)
    on = dc.replace(GP, hit_escape=True)
    fast = gvo_decide(ORIGIN, np.array([0.8, 0.0]), np.zeros((0, 2)), *tracks, on, PL, **args)
    assert "standing here" in fast.reason and fast.command[0] > 0.5
    slow = gvo_decide(ORIGIN, np.array([0.5, 0.0]), np.zeros((0, 2)), *tracks, on, PL, **args)
    assert "standing here" not in slow.reason
    off = gvo_decide(ORIGIN, np.array([0.5, 0.0]), np.zeros((0, 2)), *tracks, GP, PL, **args)
    np.testing.assert_array_equal(slow.command, off.command)


def test_longest_speed_cap_takes_the_longest_lasting_arc_no_faster_than_now_or_asked():
    """A walker crossing 1.5 m ahead from the left of a robot at 0.8 m/s: no action keeps the
    margins, and the paper's longest-lasting arc speeds up to 1.4 m/s. With
    ``longest_speed_cap`` the choice is the longest-lasting of the arcs no faster than 0.8
    m/s (now and u*), and the robot goes no faster than it does."""
    tracks = person(1.5, 1.5, -0.5, -1.2, sp=0.1, sv=0.14)
    gp = dc.replace(GP, brake_aware_fallback=False, contact_fallback=False)
    args = dict(velocity=np.array([0.8, 0.0]), acceleration_window=GP.acceleration_window)
    u_star = np.array([0.8, 0.0])
    off = gvo_decide(ORIGIN, u_star, np.zeros((0, 2)), *tracks, gp, PL, **args)
    assert not off.accepted.any() and "longest" in off.reason
    assert off.command[0] > 1.2
    on = gvo_decide(
        ORIGIN, u_star, np.zeros((0, 2)), *tracks, dc.replace(gp, longest_speed_cap=True), PL,
        **args,
    )  # fmt: skip
    assert "no faster than now or u*" in on.reason
    assert on.command[0] <= 0.8 + 1e-9
    slow = on.actions[:, 0] <= 0.8 + 1e-9
    assert on.chosen_t_min == pytest.approx(on.t_min[slow].max())
    assert on.chosen_t_min < off.chosen_t_min  # it gives up time for speed


def test_hit_escape_keeps_the_paper_choice_where_standing_is_safe():
    """A walker crossing 1 m ahead of the robot (at 0.8 m/s) would pass a robot standing
    here: the choice is the same with or without ``hit_escape``."""
    tracks = person(1.0, 0.8, 0.0, -1.0, sp=0.1, sv=0.14)
    args = dict(velocity=np.array([0.8, 0.0]), acceleration_window=GP.acceleration_window)
    u_star = np.array([0.8, 0.0])
    off = gvo_decide(ORIGIN, u_star, np.zeros((0, 2)), *tracks, GP, PL, **args)
    on = gvo_decide(
        ORIGIN, u_star, np.zeros((0, 2)), *tracks, dc.replace(GP, hit_escape=True), PL, **args
    )
    assert not off.accepted.any()  # the fallbacks' case
    np.testing.assert_array_equal(on.command, off.command)
    assert (on.mode, on.reason) == (off.mode, off.reason)


#: Six walkers [x, y, vx, vy] closing in on a robot at the origin from every side.
SIX_WALKERS = np.array(
    [
        [-2.0, 0.0, 1.0, 0.0],
        [0.0, 2.0, 0.0, -0.8],
        [0.0, -2.0, 0.0, 0.8],
        [3.5, 0.0, -1.0, 0.0],
        [2.45, 2.4, -0.7, -0.7],
        [2.45, -2.4, -0.7, 0.7],
    ]
)


def test_no_action_clear_takes_the_longest_lasting_one_nearest_the_reference():
    """Six walkers closing in from every side: no action keeps clear over the 2.7 s window.
    The paper's rule (``brake_aware_fallback`` off) takes the action whose first violation
    comes last; t_min is a multiple of dt, so many tie, and of those the one
    nearest u* is taken."""
    tracks = people(*SIX_WALKERS)
    u_star = np.array([0.3, 0.5])
    paper = dc.replace(GP, brake_aware_fallback=False)
    d = decide(np.zeros((0, 2)), u_star=u_star, tracks=tracks, params=paper)
    assert not d.accepted.any() and d.mode == "avoid"
    longest = np.flatnonzero(d.t_min == d.t_min.max())
    assert len(longest) > 1
    cost = (d.actions[longest, 0] - 0.3) ** 2 + GP.w_w * (d.actions[longest, 1] - 0.5) ** 2
    np.testing.assert_allclose(d.command, d.actions[longest[np.argmin(cost)]])
    assert d.chosen_t_min == d.t_min.max()


def test_no_action_clear_keeps_the_most_time_in_hand_to_brake():
    """The six walkers, u* slow (0.1 m/s). An action's time in hand is its t_min less the
    v / a_max it takes to brake to rest from its speed. Where they start 2-3.5 m off, the
    paper's longest-lasting action (0.64 m/s, t_min 1.6 s) leaves more than t_c_th in hand,
    and with ``brake_aware_fallback`` on it is taken too. Where they start at 0.6 of
    that, the paper's (0.96 m/s, t_min 0.7 s) leaves 0.22 s, under t_c_th: the one taken
    instead has the most whole steps of time in hand of all (within dt of the best), is
    slower, and among those ties is the one nearest u*."""
    rows = SIX_WALKERS.copy()
    u_star = np.array([0.1, 0.0])
    t_c = derived_thresholds(GP, PL).t_c_th
    assert GP.brake_aware_fallback
    off = dc.replace(GP, brake_aware_fallback=False)

    paper = decide(np.zeros((0, 2)), u_star, tracks=people(*rows), params=off)
    assert paper.chosen_t_min - paper.command[0] / PL.a_max > t_c
    d = decide(np.zeros((0, 2)), u_star, tracks=people(*rows))
    np.testing.assert_array_equal(d.command, paper.command)
    assert d.reason == "no safe action: the longest-lasting one"

    rows[:, :2] *= 0.6
    paper = decide(np.zeros((0, 2)), u_star, tracks=people(*rows), params=off)
    assert paper.chosen_t_min - paper.command[0] / PL.a_max < t_c
    d = decide(np.zeros((0, 2)), u_star, tracks=people(*rows))
    assert not d.accepted.any() and "the most time in hand to brake" in d.reason
    in_hand = d.t_min - np.maximum(d.actions[:, 0], 0.0) / PL.a_max
    k = int(np.flatnonzero(np.all(d.actions == d.command, axis=1))[0])
    assert in_hand[k] > in_hand.max() - GP.dt
    assert d.command[0] < paper.command[0] - 0.2
    steps = np.floor(in_hand / GP.dt + 1e-9)
    best = np.flatnonzero(steps == steps.max())
    cost = (d.actions[best, 0] - 0.1) ** 2 + GP.w_w * d.actions[best, 1] ** 2
    np.testing.assert_allclose(d.command, d.actions[best[np.argmin(cost)]])


# --- the paper's stages and the switches of the additions ------------------------------------


def test_turn_away_off_takes_the_papers_nearest_action():
    """With ``turn_away`` off, the wall's end case takes the accepted action nearest u* (the
    paper's rule; computed here from the verdicts with the weights 1 and 0.3)."""
    end = 0.29 * np.array([np.cos(np.pi / 3), np.sin(np.pi / 3)])
    left = line(end, end + 1.5 * np.array([np.cos(np.deg2rad(41)), np.sin(np.deg2rad(41))]))
    d = gvo_decide(
        ORIGIN, np.array([0.8, 0.1]), left, *NO_TRACKS, dc.replace(GP, turn_away=False), PL,
        velocity=np.zeros(2), acceleration_window=0.3,
    )  # fmt: skip
    cost = (d.actions[:, 0] - 0.8) ** 2 + 0.3 * (d.actions[:, 1] - 0.1) ** 2
    nearest = np.argmin(np.where(d.accepted, cost, np.inf))
    assert "turn away" not in d.reason
    np.testing.assert_array_equal(d.command, d.actions[nearest])
    assert d.command[1] > 0.0  # toward the wall, as the paper's rule does


def test_with_every_fallback_off_no_safe_action_is_the_longest_lasting_or_a_stop():
    """Algorithm 3's last lines, by hand from the verdicts: no action accepted -> the one with
    the largest t_min (ties to the nearest u*); a stop where that t_min < t_c_th."""
    off = dc.replace(GP, turn_away=False, brake_aware_fallback=False, contact_fallback=False)
    th = derived_thresholds(off, PL)
    # A person walking at the robot head-on, 1.2 m away: nothing the box holds avoids them.
    tracks = people([1.2, 0.0, -1.0, 0.0])
    d = gvo_decide(ORIGIN, np.array([0.8, 0.0]), np.zeros((0, 2)), *tracks, off, PL)
    assert not d.accepted.any()
    longest = d.t_min >= d.t_min.max() - 1e-9
    cost = (d.actions[:, 0] - 0.8) ** 2 + 0.3 * d.actions[:, 1] ** 2
    k = np.flatnonzero(longest)[np.argmin(cost[longest])]
    if d.t_min[k] < th.t_c_th:
        assert d.mode == "stop" and np.all(d.command == 0.0)
    else:
        assert d.mode == "avoid" and d.reason == "no safe action: the longest-lasting one"
        np.testing.assert_array_equal(d.command, d.actions[k])
    # Nearer, so that every action collides within t_c_th: a stop.
    near = people([0.62, 0.0, -1.5, 0.0])
    d = gvo_decide(ORIGIN, np.array([0.8, 0.0]), np.zeros((0, 2)), *near, off, PL)
    assert d.t_min.max() < th.t_c_th and d.mode == "stop"


def test_trailing_reach_switch_off_is_the_papers_margin():
    """``trailing_reach`` off gives the same verdicts as a zero reaction time and the
    reference behind a walker walking away is accepted at speed; on, it is not."""
    walker = people([1.0, 0.0, 0.6, 0.0])
    args = (ORIGIN, np.array([1.0, 0.0]), np.zeros((0, 2)), *walker)
    on = gvo_decide(*args, GP, PL, track_moving=np.array([True]))
    off = gvo_decide(
        *args, dc.replace(GP, trailing_reach=False), PL, track_moving=np.array([True])
    )
    zero = gvo_decide(*args, dc.replace(GP, reaction_time=0.0), PL, track_moving=np.array([True]))
    np.testing.assert_array_equal(off.accepted, zero.accepted)
    assert off.accepted.sum() > on.accepted.sum()


def test_path_static_range_shrinks_dis_sta_to_what_the_cruise_speed_reaches():
    """dis_sta = v t_s_th + robot radius + static margin with v = v_max (1.6 m/s) without a
    path; with ``path_static_range`` and a path followed at 0.8 m/s, v = 0.8: by hand,
    t_s_th = 1.5 x 1.6 / 2 = 1.2 s, so 2.147 m and 1.187 m."""
    on = dc.replace(GP, path_static_range=True)
    assert derived_thresholds(on, PL).dis_sta == pytest.approx(1.6 * 1.2 + 0.177 + 0.05)
    assert derived_thresholds(on, PL, 0.8).dis_sta == pytest.approx(0.8 * 1.2 + 0.177 + 0.05)
    assert derived_thresholds(GP, PL, 0.8).dis_sta == pytest.approx(1.6 * 1.2 + 0.177 + 0.05)
    # A wall 1.5 m ahead: inside the full range (u* is checked against it: not "follow"),
    # outside the shrunk one (ignored: "follow").
    wall = line([1.5, -2.0], [1.5, 2.0])
    u = np.array([0.8, 0.0])
    assert gvo_decide(ORIGIN, u, wall, *NO_TRACKS, on, PL).mode == "avoid"
    assert gvo_decide(ORIGIN, u, wall, *NO_TRACKS, on, PL, cruise_speed=0.8).mode == "follow"


def test_static_range_reach_checks_every_action_against_what_its_arc_reaches():
    """With ``path_static_range`` and a path followed at 0.8 m/s, a robot already at 1.5 m/s
    (dodging) samples the acceleration window's 0.9-1.6 m/s (0.3 s at 2 m/s^2). A wall 1.6
    m ahead lies beyond the cruise speed's range (0.8 x 1.2 + 0.227 = 1.187 m, by hand), so
    the paper's suppression accepts driving straight at it at 1.6 m/s (1.92 m in t_s_th =
    1.2 s: into it). With ``static_range_reach`` the range is the fastest action's (1.6 x
    1.2 + 0.227 = 2.147 m) and every accepted action's arc keeps the robot radius + static
    margin from the wall over t_s_th (checked here on the arcs, not on the GVO's grid)."""
    paper = dc.replace(GP, path_static_range=True, static_range_reach=False)
    on = dc.replace(paper, static_range_reach=True)
    assert derived_thresholds(on, PL, 0.8).dis_sta == pytest.approx(0.8 * 1.2 + 0.227)
    assert derived_thresholds(on, PL, 0.8, 1.6).dis_sta == pytest.approx(1.6 * 1.2 + 0.227)
    assert derived_thresholds(paper, PL, 0.8, 1.6).dis_sta == pytest.approx(0.8 * 1.2 + 0.227)
    assert derived_thresholds(on, PL, 0.8, 0.5).dis_sta == pytest.approx(0.8 * 1.2 + 0.227)
    wall = line([1.6, -3.0], [1.6, 3.0], n=1200)
    limit = PL.robot_radius + GP.static_margin
    times = np.arange(1, 13) * 0.1  # t_s_th = 1.2 s

    def reaches_wall(action) -> bool:
        xy = arc_poses(ORIGIN, np.array([[action[0]]]), np.array([[action[1]]]), times[None])
        gaps = np.linalg.norm(xy[0, :, None, :2] - wall[None], axis=2)
        return bool(gaps.min() < limit - 0.01)

    kwargs = dict(velocity=np.array([1.5, 0.0]), acceleration_window=0.3, cruise_speed=0.8)
    u = np.array([1.6, 0.0])
    off = gvo_decide(ORIGIN, u, wall, *NO_TRACKS, paper, PL, **kwargs)
    assert off.mode == "follow" and reaches_wall(off.command)  # into the wall
    d = gvo_decide(ORIGIN, u, wall, *NO_TRACKS, on, PL, **kwargs)
    assert d.mode == "avoid" and d.accepted.any()
    for action in d.actions[d.accepted]:
        assert not reaches_wall(action), action
    assert not reaches_wall(d.command)
    # Without a path (no suppression) the switch changes nothing.
    plain = gvo_decide(
        ORIGIN, u, wall, *NO_TRACKS, on, PL, velocity=kwargs["velocity"], acceleration_window=0.3
    )
    ref = gvo_decide(
        ORIGIN,
        u,
        wall,
        *NO_TRACKS,
        paper,
        PL,
        velocity=kwargs["velocity"],
        acceleration_window=0.3,
    )
    np.testing.assert_array_equal(plain.accepted, ref.accepted)


def _selector_inputs(dut, context, u_star, tracks):
    dut.GetInputPort("reference_action").FixValue(context, u_star)
    dut.GetInputPort("robot_pose").FixValue(context, ORIGIN)
    dut.GetInputPort("robot_velocity").FixValue(context, u_star)
    dut.GetInputPort("static_points").FixValue(context, np.zeros((0, 2)))
    dut.GetInputPort("tracks").FixValue(context, tracks)


def test_system_stale_stop_switch():
    """Tracks 1 s old (no scans): the default stops ("perception stale"); with ``stale_stop``
    off the GVO decides on the last tracks (none here: u* passes through)."""
    stale = dc.replace(Tracks.empty(), t=0.0)
    u_star = np.array([0.5, 0.0])
    for params, mode in ((GP, "stop"), (dc.replace(GP, stale_stop=False), "follow")):
        dut = GVOSelector(params, PL, period=1.0 / 15.0)
        context = dut.CreateDefaultContext()
        _selector_inputs(dut, context, u_star, stale)
        Simulator(dut, context).AdvanceTo(1.0)
        diag = dut.GetOutputPort("diagnostics").Eval(context)
        assert diag.mode == mode, (params.stale_stop, diag.reason)
        if mode == "stop":
            assert diag.reason.startswith("perception stale")


def test_system_static_map_switch_ignores_the_map():
    """The mapped wall of test_system_avoids_a_mapped_wall_the_scan_cannot_see, with
    ``static_map`` off: the hard left turn into it is followed (the paper's scan-only GVO)."""
    from drake_nav.messages import StaticMap

    log_odds = np.zeros((100, 100))
    log_odds[59, 30:70] = 3.0
    wall_map = StaticMap(np.array([-2.5, -2.5]), 0.05, log_odds, 0.5, t=1.0)
    u_star = np.array([0.8, 2.0])
    dut = GVOSelector(dc.replace(GP, static_map=False), PL, period=1.0 / 15.0)
    context = dut.CreateDefaultContext()
    _selector_inputs(dut, context, u_star, Tracks.empty())
    dut.GetInputPort("static_map").FixValue(context, wall_map)
    Simulator(dut, context).AdvanceTo(0.01)
    assert dut.GetOutputPort("diagnostics").Eval(context).mode == "follow"
    np.testing.assert_allclose(dut.GetOutputPort("command").Eval(context), u_star)


def test_a_robot_inside_a_standing_persons_reach_moves_away_rather_than_freezes():
    """A person standing 2 cm behind the robot's back (centres 0.5 m apart, the robot facing
    away): every action is inside their reach at its first step. The paper's GVO (and
    person_escape off) stops; with person_escape the arcs that never come closer to them are
    admissible, and the robot drives on, away (every forward arc from the origin facing +x
    moves away from a point on -x: the distance grows as x grows)."""
    tracks = person(-(PL.robot_radius + 0.3 + 0.02), 0.0, 0.0, 0.0, sv=0.02)
    off = decide(np.zeros((0, 2)), u_star=(0.8, 0.0), tracks=tracks,
                 params=dc.replace(GP, person_escape=False))  # fmt: skip
    assert off.mode == "stop" and not off.accepted.any()
    on = decide(np.zeros((0, 2)), u_star=(0.8, 0.0), tracks=tracks)
    assert on.mode != "stop" and on.command[0] > 0.0
    # what it accepts moves away: along each accepted arc the distance never shrinks
    means = tracks[0]
    times = np.arange(1, 28) * GP.dt
    for v, w in on.actions[on.accepted]:
        xy = arc_poses(ORIGIN, np.array([[v]]), np.array([[w]]), times[None, :])[0, :, :2]
        d = np.linalg.norm(xy - means[0, :2], axis=1)
        assert np.all(np.diff(np.concatenate([[np.linalg.norm(means[0, :2])], d])) >= -1e-9)


def test_person_escape_never_lets_the_robot_close_on_a_walker():
    """The same, but the person walks at the robot at 1 m/s: no arc (the robot cannot
    reverse, v >= 0) keeps its distance from a centre closing at 1 m/s, so it stops."""
    tracks = person(-(PL.robot_radius + 0.3 + 0.02), 0.0, 1.0, 0.0, sv=0.02)
    on = decide(np.zeros((0, 2)), u_star=(0.0, 0.0), tracks=tracks)
    assert not on.accepted[np.abs(on.actions[:, 0]) < 1.0].any()


def test_yield_speed_brakes_where_the_paper_dashes_ahead_of_a_crossing_walker():
    """The robot at 0.8 m/s along +x; a walker 1 m ahead and 1.4 m to its left walks toward
    its line at 1.1 m/s. Every arc no faster than now crosses the walker's predicted line;
    the paper's nearest accepted action is a dash ahead of them. With ``yield_speed`` the
    robot does not speed up, and braking (at a_max, the walker straight on) keeps clear."""
    vel, walker = np.array([0.8, 0.0]), (1.0, 1.4, 0.0, -1.1)
    tracks = person(*walker, sp=0.02, sv=0.05)
    args = dict(velocity=vel, acceleration_window=GP.acceleration_window)
    paper = gvo_decide(ORIGIN, vel.copy(), np.zeros((0, 2)), *tracks, GP, PL, **args)
    assert not GP.yield_speed and paper.command[0] > vel[0] + 0.3  # the dash
    on = dc.replace(GP, yield_speed=True)
    d = gvo_decide(ORIGIN, vel.copy(), np.zeros((0, 2)), *tracks, on, PL, **args)
    assert d.command[0] <= vel[0] + 1e-9
    assert not d.accepted[d.actions[:, 0] > vel[0] + 1e-9].any()
    # The physics, independent of the GVO: braking from 0.8 m/s at a_max to the command.
    t = np.arange(0.0, 3.0, 0.001)
    v = np.maximum(vel[0] - PL.a_max * t, d.command[0])
    x = np.concatenate([[0.0], np.cumsum(v[:-1]) * 0.001])
    gap = np.hypot(x - walker[0], walker[1] + walker[3] * t) - PL.robot_radius - 0.3
    assert gap.min() > 0.0


def test_yield_speed_keeps_the_paper_choice_where_no_person_rejects_a_slower_arc():
    on = dc.replace(GP, yield_speed=True)
    vel = np.array([0.8, 0.0])
    args = dict(velocity=vel, acceleration_window=GP.acceleration_window)
    wall = line((2.0, -1.0), (2.0, 1.0))
    for tracks in (NO_TRACKS, person(-6.0, 5.0, 0.0, 0.0)):
        for u_star in (np.array([1.2, 0.0]), np.array([0.8, 0.5])):
            paper = gvo_decide(ORIGIN, u_star, wall, *tracks, GP, PL, **args)
            d = gvo_decide(ORIGIN, u_star, wall, *tracks, on, PL, **args)
            np.testing.assert_array_equal(d.command, paper.command)
            assert d.mode == paper.mode


def test_stop_after_admits_going_on_toward_what_the_robot_can_stop_short_of():
    """A person standing 2.5 m straight ahead: held for the whole horizon, u* (0.8 m/s
    straight on) reaches them and is rejected. Held 1 s and braked (0.8 m + 0.16 m), it stops
    1.5 m short of their centre, clear of their reach: with ``stop_after`` u* is admissible,
    and the robot keeps its way instead of turning off it."""
    tracks = person(2.5, 0.0, 0.0, 0.0, sp=0.05, sv=0.05)
    u_star = np.array([0.8, 0.0])
    off = decide(np.zeros((0, 2)), u_star=u_star, tracks=tracks)
    assert not off.accepted[0] and abs(off.command[1]) > 0.1
    on = decide(
        np.zeros((0, 2)), u_star=u_star, tracks=tracks, params=dc.replace(GP, stop_after=1.0)
    )
    assert on.accepted[0]
    np.testing.assert_allclose(on.command, u_star)
    assert on.accepted.sum() > off.accepted.sum()


def test_stop_after_still_rejects_standing_in_a_walkers_way():
    """A walker coming head-on at 1.2 m/s from 3 m: the robot braking to rest on its line is
    met there (the walker arrives within the horizon), so neither u* held nor u* then stopped
    is admissible, and the robot turns away as without the switch."""
    tracks = person(3.0, 0.0, -1.2, 0.0)
    on = decide(
        np.zeros((0, 2)), u_star=(0.8, 0.0), tracks=tracks, params=dc.replace(GP, stop_after=1.0)
    )
    assert not on.accepted[0]
    assert on.mode == "avoid" and abs(on.command[1]) > 0.1
