"""Unicycle kinematics (paper eq. 1, 7-8) against closed-form geometry."""

import numpy as np
import pytest

from drake_nav.algorithms.kinematics import arc_poses, integrate_unicycle, wrap_angle


def test_full_circle_returns_to_start():
    v, w = 0.8, 0.5
    period = 2 * np.pi / w
    end = arc_poses(np.array([1.0, 2.0, 0.3]), v, w, period)
    np.testing.assert_allclose(end[:2], [1.0, 2.0], atol=1e-12)
    half = arc_poses(np.array([0.0, 0.0, 0.0]), v, w, period / 2)
    # Half a circle of radius v / w turning left from heading 0: the point (0, 2 v / w).
    np.testing.assert_allclose(half[:2], [0.0, 2 * v / w], atol=1e-12)


def test_straight_line_is_exact_and_continuous():
    pose = np.array([1.0, -1.0, np.pi / 3])
    straight = arc_poses(pose, 1.5, 0.0, 2.0)
    np.testing.assert_allclose(straight, [1.0 + 3.0 * 0.5, -1.0 + 3.0 * np.sqrt(3) / 2, np.pi / 3])
    nearly = arc_poses(pose, 1.5, 1e-7, 2.0)
    np.testing.assert_allclose(nearly[:2], straight[:2], atol=1e-6)


def test_broadcast_over_actions_and_times():
    v = np.array([[0.5], [1.0]])
    w = np.array([[0.0], [1.0]])
    t = np.linspace(0, 1, 5)
    poses = arc_poses(np.zeros(3), v, w, t)
    assert poses.shape == (2, 5, 3)
    np.testing.assert_allclose(poses[0, :, 0], 0.5 * t)


def test_integrate_piecewise_matches_single_arcs():
    times = np.array([0.0, 1.0, 3.0])
    cmds = np.array([[1.0, 0.0], [0.5, np.pi / 4], [0.0, 0.0]])
    poses = integrate_unicycle([0, 0, 0], times, cmds)
    np.testing.assert_allclose(poses[1], [1.0, 0.0, 0.0])
    r = 0.5 / (np.pi / 4)  # a quarter circle of radius r from (1, 0)
    np.testing.assert_allclose(poses[2], [1.0 + r, r, np.pi / 2], atol=1e-12)


@pytest.mark.parametrize("a,expected", [(3 * np.pi, -np.pi), (-0.5, -0.5), (2 * np.pi + 0.1, 0.1)])
def test_wrap_angle(a, expected):
    assert wrap_angle(a) == pytest.approx(expected)
