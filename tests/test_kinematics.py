"""Unicycle kinematics (paper eq. 1, 7-8) against closed-form geometry."""

import numpy as np
import pytest

from drake_nav.algorithms.kinematics import (
    arc_poses,
    integrate_unicycle,
    stopping_arcs,
    wrap_angle,
)
from drake_nav.params import PlatformParams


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


def test_stopping_arcs_hold_then_brake_to_rest():
    """Straight at 1.2 m/s, held 1 s, braked at a_max = 2 m/s^2: 1.2 m, then v^2 / 2a = 0.36 m
    more, reached 0.6 s later, and at rest after. Turning, the held part is the arc of eq. 7-8
    (within 2 mm: the steps' midpoint heading) and the robot comes to rest too."""
    pl = PlatformParams()
    times = np.arange(1, 31) * 0.1
    pose = np.array([0.5, -1.0, 0.4])
    xy = stopping_arcs(pose, np.array([[1.2, 0.0]]), times, 1.0, pl)[0]
    u = np.array([np.cos(0.4), np.sin(0.4)])
    run = (xy - pose[:2]) @ u
    np.testing.assert_allclose(run[:10], 1.2 * times[:10], atol=1e-12)
    assert run[15] == pytest.approx(1.2 + 1.2**2 / (2 * pl.a_max), abs=1e-9)
    np.testing.assert_allclose(xy[15:], np.repeat(xy[15:16], 15, axis=0), atol=1e-12)
    w = 1.5
    arc = arc_poses(pose, np.array([[0.6]]), np.array([[w]]), times[None, :10])[0, :, :2]
    turning = stopping_arcs(pose, np.array([[0.6, w]]), times, 1.0, pl)[0]
    np.testing.assert_allclose(turning[:10], arc, atol=2e-3)
    end = turning[-1] - turning[-2]
    assert np.hypot(*end) < 1e-12  # at rest
