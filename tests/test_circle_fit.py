"""The circle fit of a person's near-side arc (drake_nav.algorithms.circle_fit)."""

import numpy as np
import pytest
from perception_cases import arc

from drake_nav.algorithms.circle_fit import fit_circle


def test_circle_fit_finds_the_centre_not_the_centroid():
    center, sensor = np.array([3.0, 1.0]), np.array([0.0, 0.0])
    pts = arc(center, 0.3, sensor)
    # The centroid of the visible arc sits short of the centre (about 0.19 m for 0.3 m).
    assert np.linalg.norm(pts.mean(axis=0) - center) > 0.15
    f = fit_circle(pts, sensor, 0.3, 0.05, 0.02, 0.0)
    np.testing.assert_allclose(f.center, center, atol=1e-6)
    assert f.radius == pytest.approx(0.3, abs=1e-6)


def test_circle_fit_learns_another_radius_and_its_covariance_is_honest():
    rng = np.random.default_rng(1)
    center, sensor, noise = np.array([2.5, -1.0]), np.array([0.0, 0.0]), 0.02
    d2, radii = [], []
    for _ in range(400):
        # People's radii spread as the prior says (0.3 +- 0.05 m): the covariance is the
        # centre's uncertainty over that spread and the range noise.
        radius = rng.normal(0.3, 0.05)
        pts = arc(center, radius, sensor, n=30, noise=noise, rng=rng)
        f = fit_circle(pts, sensor, 0.3, 0.05, noise, 0.0)
        e = f.center - center
        d2.append(e @ np.linalg.solve(f.cov, e))
    for _ in range(100):
        pts = arc(center, 0.25, sensor, n=30, noise=noise, rng=rng)
        radii.append(fit_circle(pts, sensor, 0.3, 0.05, noise, 0.0).radius_meas)
    d2 = np.array(d2)
    # An honest 2-D covariance: about 68% inside d^2 <= 2.30 (a little more: the noise model
    # floors grazing returns), 95% inside 5.99.
    assert 0.58 <= np.mean(d2 <= 2.30) <= 0.85
    assert np.mean(d2 <= 5.99) >= 0.90
    # With the population prior removed, the arcs' own radius estimates centre on 0.25.
    assert np.median(radii) == pytest.approx(0.25, abs=0.01)


def test_circle_fit_with_a_known_radius_is_tighter_along_the_line_of_sight():
    rng = np.random.default_rng(2)
    center, sensor = np.array([3.0, 0.0]), np.array([0.0, 0.0])
    pts = arc(center, 0.3, sensor, n=20, noise=0.02, rng=rng)
    free = fit_circle(pts, sensor, 0.3, 0.05, 0.02, 0.0)
    known = fit_circle(pts, sensor, 0.3, 0.05, 0.02, 0.0, known_radius=(0.3, 1e-4))
    assert known.cov[0, 0] < 0.95 * free.cov[0, 0]  # x is the line of sight here
    assert np.linalg.norm(known.center - center) < 0.03
