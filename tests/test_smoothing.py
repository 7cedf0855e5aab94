"""Algorithm 1's smoothing: fillets where no spline fits."""

import itertools

import numpy as np

from drake_nav.algorithms.smoothing import fillet_path


def test_a_fillet_keeps_corners_closer_than_its_merge_distance():
    """Two corners 0.3 m apart (a 20 degree turn each): with the merge distance of 2 cm the
    fillet keeps both and stays within radius (1 / cos(turn / 2) - 1) of the polyline; with
    the default (0.385 m at this radius) one corner is dropped and the path leaves it by
    more."""
    radius = 0.267
    turn = np.deg2rad(20.0)
    c1 = np.array([2.0, 0.0])
    c2 = c1 + 0.3 * np.array([np.cos(turn), np.sin(turn)])
    end = c2 + 2.0 * np.array([np.cos(2 * turn), np.sin(2 * turn)])
    poly = np.array([[0.0, 0.0], c1, c2, end])

    def off(path):  # largest distance from the fillet's points to the polyline
        p = np.column_stack([path["x"], path["y"]])
        d = np.full(len(p), np.inf)
        for a, b in itertools.pairwise(poly):
            t = np.clip((p - a) @ (b - a) / np.dot(b - a, b - a), 0.0, 1.0)
            d = np.minimum(d, np.linalg.norm(p - (a + t[:, None] * (b - a)), axis=1))
        return float(np.max(d))

    kept = fillet_path(poly, radius, 0.05, merge=0.02)
    merged = fillet_path(poly, radius, 0.05)
    assert off(kept) <= radius * (1.0 / np.cos(turn / 2) - 1.0) + 1e-3
    assert off(merged) > 2 * off(kept)
    assert np.max(np.abs(kept["curvature"])) <= 1.0 / radius + 1e-9
