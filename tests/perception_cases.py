"""Shared perception test cases: arcs of people, room scans, tracker runs."""

import numpy as np

from drake_nav.algorithms.tracking import TrackState, tracker_step
from drake_nav.params import TrackerParams


def arc(center, radius, sensor, n=25, noise=0.0, rng=None):
    """Points on the side of a circle visible from ``sensor`` (its near half)."""
    c, s = np.asarray(center, float), np.asarray(sensor, float)
    view = np.arctan2(*(s - c)[::-1])
    half = np.arccos(radius / np.linalg.norm(s - c))  # tangent points
    a = np.linspace(view - half * 0.97, view + half * 0.97, n)
    pts = c + radius * np.column_stack([np.cos(a), np.sin(a)])
    if noise:
        # Range noise: along the line of sight.
        d = pts - s
        r = np.linalg.norm(d, axis=1)
        pts = s + d / r[:, None] * (r + noise * rng.standard_normal(n))[:, None]
    return pts


def room_ranges(sensor, angles, size=(10.0, 8.0)):
    c, s = np.cos(angles), np.sin(angles)
    with np.errstate(divide="ignore"):
        tx = np.where(c > 0, (size[0] - sensor[0]) / c, np.where(c < 0, -sensor[0] / c, np.inf))
        ty = np.where(s > 0, (size[1] - sensor[1]) / s, np.where(s < 0, -sensor[1] / s, np.inf))
    return np.minimum(tx, ty)


# --- tracker -------------------------------------------------------------------------------

#: The tracker with both additions to the plain Kalman filter on (the default switches them
#: off: docs/gvo.md); the tests of each switch turn it off against this.
P = TrackerParams(maneuver=True, reacquire=True)
DT = 1.0 / 15.0
R = np.eye(2) * 0.01**2


def run_tracker(positions, rng=None, noise=0.01, drop=()):
    """Feed the tracker one measurement list per scan; return the states."""
    state = TrackState.empty(0.0)
    states = []
    for k, zs in enumerate(positions):
        t = k * DT
        z = np.array(zs, float).reshape(-1, 2)
        if rng is not None and len(z):
            z = z + noise * rng.standard_normal(z.shape)
        if k in drop:
            z = np.zeros((0, 2))
        state = tracker_step(state, t, z, np.repeat(R[None], len(z), 0), P)
        states.append(state)
    return states


def standing_then_walking(speed, lag, n=75, start=45):
    """A person stands at (4.5, 4.8) for ``start`` scans, then walks along -y at ``speed``;
    the first fix after the start shows only ``lag`` of the step (its returns partly on the
    cells mapped where it stood), the next ones the truth."""
    out = []
    for k in range(n):
        y = 0.0 if k < start else -speed * (k - start) * DT
        if k == start + 1:
            y *= lag
        out.append([[4.5, 4.8 + y]])
    return out


def _walk(seen, params, n=45):
    """A target at 1 m/s along x, its measurements seen free or not; the last state."""
    state = TrackState.empty(0.0)
    for k in range(n):
        z = np.array([[1.0 + k * DT, 2.0]])
        state = tracker_step(state, k * DT, z, R[None], params, seen_free=np.array([seen]))
    return state


def scan_on_empty_map(ranges, angles, pose, grid, params, noise_std=0.02):
    """process_scan of one scan with no tracks, on an empty map."""
    from drake_nav.algorithms.clustering import process_scan

    none = np.zeros(0, bool)
    return process_scan(
        ranges, angles, pose, np.zeros((0, 2)), none, none, np.zeros(grid.shape), grid, params,
        noise_std,
    )  # fmt: skip
