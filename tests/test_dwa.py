"""DWA baseline (Fox, Burgard, Thrun 1997): window, scoring, a closed-loop run."""

import numpy as np
import pytest

from drake_nav import load_scenario, run_episode
from drake_nav.algorithms.dwa import dwa_decide, dwa_scores, dynamic_window
from drake_nav.params import DWAParams, PlatformParams

DP, PL = DWAParams(), PlatformParams()
DT = 1.0 / 15.0


@pytest.mark.parametrize(
    "velocity,expect",
    [
        ([0.5, 0.0], ((0.5 - 2.0 * DT, 0.5 + 2.0 * DT), (-6.0 * DT, 6.0 * DT))),
        ([0.0, 0.0], ((0.0, 2.0 * DT), (-6.0 * DT, 6.0 * DT))),  # v_min = 0: no reversing
        ([1.6, 3.1], ((1.6 - 2.0 * DT, 1.6), (3.1 - 6.0 * DT, np.pi))),  # the platform's box
    ],
)
def test_dynamic_window_bounds(velocity, expect):
    (v_lo, v_hi), (w_lo, w_hi) = dynamic_window(np.array(velocity), PL, DT)
    np.testing.assert_allclose([v_lo, v_hi, w_lo, w_hi], [*expect[0], *expect[1]], atol=1e-12)


def test_scores_prefer_heading_to_the_goal_clearance_and_speed():
    actions = np.array([[0.5, 0.0], [0.5, 1.0], [0.2, 0.0]])
    ends = np.array([[1.0, 0.0, 0.0], [0.8, 0.4, 1.0], [0.4, 0.0, 0.0]])
    goal = np.array([5.0, 0.0])
    s = dwa_scores(actions, ends, np.array([2.0, 2.0, 2.0]), goal, DP, PL)
    assert s[0] > s[1]  # faces the goal
    assert s[0] > s[2]  # faster
    more_room = dwa_scores(actions, ends, np.array([0.3, 2.0, 2.0]), goal, DP, PL)
    assert more_room[0] < s[0]  # less clearance, lower score


def test_free_space_drives_at_the_goal_and_a_wall_turns_it():
    pose, vel, goal = np.array([0.0, 0.0, 0.0]), np.array([0.8, 0.0]), np.array([5.0, 0.0])
    d = dwa_decide(
        pose, vel, goal, np.zeros((0, 2)), np.zeros((0, 4)), np.zeros(0), DP, PL, DT, 0.25
    )
    assert d.mode == "dwa" and d.command[0] > 0.8 and abs(d.command[1]) < 0.2
    wall = np.column_stack([np.full(100, 0.9), np.linspace(-0.5, 0.5, 100)])
    d = dwa_decide(pose, vel, goal, wall, np.zeros((0, 4)), np.zeros(0), DP, PL, DT, 0.25)
    assert d.command[0] < 0.8  # braking in front of the wall
    assert not d.admissible[np.argmin(np.abs(d.actions[:, 1]) + 10 * (d.actions[:, 0] < 0.9))]


def test_non_finite_input_stops():
    d = dwa_decide(
        np.array([np.nan, 0, 0]),
        np.zeros(2),
        np.ones(2),
        np.zeros((0, 2)),
        np.zeros((0, 4)),
        np.zeros(0),
        DP,
        PL,
        DT,
        0.25,
    )
    assert d.mode == "invalid" and np.all(d.command == 0)


def test_dwa_reaches_the_goal_in_the_empty_room():
    r = run_episode(load_scenario("empty_room"), "dwa", seed=0)
    assert r.outcome == "success"
    T = r.trajectory
    assert np.min(np.hypot(T[:, 1] - 9.0, T[:, 2] - 4.0)) <= 0.25  # ground truth
