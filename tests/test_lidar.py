"""Lidar2D against analytic geometry, and the ray casters against each other."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_nav import scenario_from_string
from drake_nav.algorithms.raycast import (
    ShapeSet,
    cast_rays,
    ray_boxes,
    ray_cylinders,
    ray_spheres,
)
from drake_nav.messages import LidarScan, ScanTruth
from drake_nav.open_loop import build_open_loop_diagram
from drake_nav.systems.lidar import beam_angles


def first_scan(text: str, seed: int = 0, t: float = 1e-3):
    """The robot stands still (zero command); return the scan and truth taken at time 0."""
    built = build_open_loop_diagram(scenario_from_string(text), 0.0, 0.0, seed=seed)
    simulator = Simulator(built.diagram)
    simulator.AdvanceTo(t)
    context = built.lidar.GetMyContextFromRoot(simulator.get_context())
    scan = built.lidar.GetOutputPort("scan").Eval(context)
    truth = built.lidar.GetOutputPort("scan_truth").Eval(context)
    return scan, truth, built


def square_room_ranges(x, y, yaw, size, angles):
    """Distance from (x, y) to the inside of the square [0, size]^2 along each beam."""
    th = yaw + angles
    c, s = np.cos(th), np.sin(th)
    with np.errstate(divide="ignore"):
        tx = np.where(c > 0, (size - x) / c, np.where(c < 0, -x / c, np.inf))
        ty = np.where(s > 0, (size - y) / s, np.where(s < 0, -y / s, np.inf))
    return np.minimum(tx, ty)


def test_square_room_ranges_within_noise():
    text = """
world: {bounds: [0, 0, 6, 6], walls: true}
robot: {start: [3, 3, 0.3], goal: [5, 5]}
"""
    scan, truth, _ = first_scan(text)
    assert isinstance(scan, LidarScan) and isinstance(truth, ScanTruth)
    assert len(scan.ranges) == 811
    np.testing.assert_allclose(np.rad2deg(scan.angles[[0, -1]]), [-135.0, 135.0])
    assert np.rad2deg(scan.angles[1] - scan.angles[0]) == pytest.approx(1 / 3)
    expected = square_room_ranges(3, 3, 0.3, 6.0, scan.angles)
    err = scan.ranges - expected
    assert np.all(np.isfinite(scan.ranges))
    assert np.max(np.abs(err)) < 5 * 0.02  # sigma = 0.02 m
    assert np.std(err) == pytest.approx(0.02, rel=0.15)
    assert abs(np.mean(err)) < 0.005
    assert np.all(truth.labels == ScanTruth.STATIC)
    # Truth points are the noise-free hits: on the walls.
    on_wall = np.min(np.abs(np.column_stack([truth.p_W, 6 - truth.p_W])), axis=1)
    assert np.max(on_wall) < 1e-9


NOISELESS = "params:\n  lidar: {noise_std: 0.0}\n"


def test_rotated_box_and_cylinder_exact_ranges():
    text = (
        """
world:
  bounds: [0, 0, 10, 10]
  walls: false
  boxes: [{center: [5, 2], size: [1, 2], yaw: 0.5}]
  cylinders: [{center: [2, 5], radius: 0.4}]
robot: {start: [2, 2, 0], goal: [8, 8]}
"""
        + NOISELESS
    )
    scan, truth, _ = first_scan(text)
    a = scan.angles
    # Beam 0 rad goes through the box's centre: inside the box frame its direction is
    # (cos 0.5, -sin 0.5), which leaves the box through the face x = 0.5 (half width).
    ahead = int(np.argmin(np.abs(a)))
    assert a[ahead] == pytest.approx(0.0, abs=1e-12)
    exit_dist = min(0.5 / np.cos(0.5), 1.0 / np.sin(0.5))
    assert scan.ranges[ahead] == pytest.approx(3.0 - exit_dist, abs=1e-9)
    # Beams at angle phi from the cylinder's bearing (pi/2), distance D = 3: the chord formula.
    left = np.abs(a - np.pi / 2) < np.deg2rad(6)
    phi = a[left] - np.pi / 2
    D, r = 3.0, 0.4
    chord = D * np.cos(phi) - np.sqrt(np.maximum(r**2 - (D * np.sin(phi)) ** 2, 0))
    hits = np.abs(D * np.sin(phi)) < r - 1e-6
    np.testing.assert_allclose(scan.ranges[left][hits], chord[hits], atol=1e-9)
    assert np.all(np.isinf(scan.ranges[left][np.abs(D * np.sin(phi)) > r + 1e-6]))
    assert set(np.unique(truth.labels)) == {-1, 0}


def test_pedestrian_beams_are_labelled_and_robot_is_never_hit():
    text = (
        """
world: {bounds: [0, 0, 8, 8], walls: true}
robot: {start: [2, 4, 0], goal: [7, 7]}
pedestrians:
  - {waypoints: [[5, 4], [7, 4]], speed: 1.0, start_time: 5.0}
  - {waypoints: [[2, 6.5], [2, 7]], speed: 1.0, start_time: 5.0, radius: 0.25}
"""
        + NOISELESS
    )
    scan, truth, _ = first_scan(text)
    a = scan.angles
    person0 = np.abs(np.sin(a)) * 3.0 < 0.3 - 1e-6  # within the first person's silhouette
    person0 &= np.cos(a) > 0
    assert np.all(truth.labels[person0] == 1)
    np.testing.assert_allclose(
        scan.ranges[np.argmin(np.abs(a))], 3.0 - 0.3, atol=1e-9
    )  # the near side of the person's cylinder
    facing_2 = np.abs(a - np.pi / 2) < np.arcsin(0.25 / 2.5) - 1e-3
    assert np.all(truth.labels[facing_2] == 2)
    assert set(np.unique(truth.labels)) == {0, 1, 2}
    # The robot's own 0.177 m body never shows up (the nearest wall is 2 m away).
    assert np.min(scan.ranges) > 1.9


def test_returns_beyond_range_max_are_inf():
    text = (
        """
world:
  bounds: [0, 0, 30, 30]
  walls: false
  boxes: [{center: [13.0, 15], size: [1, 1]}, {center: [15, 24.0], size: [1, 1]}]
robot: {start: [2, 15, 0], goal: [3, 3]}
"""
        + NOISELESS
    )
    scan, truth, _ = first_scan(text)
    ahead = int(np.argmin(np.abs(scan.angles)))
    assert np.isinf(scan.ranges[ahead])  # the box's face is 10.5 m away
    assert truth.labels[ahead] == -1 and np.all(np.isnan(truth.p_W[ahead]))
    assert np.all(np.isinf(scan.ranges))


def test_same_seed_same_scan():
    text = "world: {bounds: [0, 0, 6, 6]}\nrobot: {start: [3, 3, 0], goal: [5, 5]}\n"
    a, _, _ = first_scan(text, seed=5)
    b, _, _ = first_scan(text, seed=5)
    c, _, _ = first_scan(text, seed=6)
    np.testing.assert_array_equal(a.ranges, b.ranges)
    assert not np.array_equal(a.ranges, c.ranges)


def test_scans_follow_the_moving_pedestrian():
    text = (
        """
world: {bounds: [0, 0, 10, 6], walls: true}
robot: {start: [1, 3, 0], goal: [9, 5]}
pedestrians:
  - {waypoints: [[8, 3], [4, 3]], speed: 1.0}
"""
        + NOISELESS
    )
    scan, _, _ = first_scan(text, t=2.0)
    # The scan held at t = 2.0 was taken at the last tick before it (15 Hz): t = 1.9333.
    assert scan.t == pytest.approx(29 / 15)
    ahead = int(np.argmin(np.abs(scan.angles)))
    person_x = 8.0 - 1.0 * scan.t
    assert scan.ranges[ahead] == pytest.approx(person_x - 0.3 - 1.0, abs=0.01)


# --- the ray casters on their own -------------------------------------------------------


def rz(yaw):
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def test_tilted_box_3d():
    # A cube of side 2 at (5, 0, 0) tilted 45 deg about y: along +x from the origin the first
    # surface is its edge at x = 5 - sqrt(2).
    c, s = np.cos(np.pi / 4), np.sin(np.pi / 4)
    R = np.array([[[c, 0, s], [0, 1, 0], [-s, 0, c]]])
    d = ray_boxes(
        np.zeros(3), np.array([[1.0, 0, 0]]), R, np.array([[5.0, 0, 0]]), np.ones((1, 3))
    )
    assert d[0, 0] == pytest.approx(5 - np.sqrt(2))


def test_cylinder_caps_and_sphere():
    # Looking down a vertical cylinder from above hits its top cap.
    down = np.array([[0.0, 0.0, -1.0]])
    d = ray_cylinders(
        np.array([0, 0, 5.0]),
        down,
        np.eye(3)[None],
        np.zeros((1, 3)),
        np.array([0.5]),
        np.array([1.0]),
    )
    assert d[0, 0] == pytest.approx(4.0)
    d = ray_spheres(np.zeros(3), np.array([[0, 1.0, 0]]), np.array([[0, 3.0, 0]]), np.array([1.0]))
    assert d[0, 0] == pytest.approx(2.0)
    d = ray_spheres(np.zeros(3), np.array([[0, 1.0, 0]]), np.array([[0, 0.2, 0]]), np.array([1.0]))
    assert d[0, 0] == 0.0  # starts inside


def test_2d_fast_path_equals_3d_path():
    rng = np.random.default_rng(0)
    a = beam_angles(__import__("drake_nav").Params().lidar)
    d = np.column_stack([np.cos(a), np.sin(a), np.zeros_like(a)])
    o = np.array([0.0, 0.0, 0.3])
    nb, nc, ns = 12, 12, 4
    Rb = np.array([rz(y) for y in rng.uniform(-3, 3, nb)])
    pb = np.column_stack([rng.uniform(-6, 6, (nb, 2)), rng.uniform(0.0, 1.0, nb)])
    hb = rng.uniform(0.1, 0.8, (nb, 3))
    Rc = np.array([rz(y) for y in rng.uniform(-3, 3, nc)])
    pc = np.column_stack([rng.uniform(-6, 6, (nc, 2)), rng.uniform(0.0, 1.0, nc)])
    rc, hc = rng.uniform(0.1, 0.5, nc), rng.uniform(0.1, 0.8, nc)
    ps = np.column_stack([rng.uniform(-6, 6, (ns, 2)), rng.uniform(0.0, 0.6, ns)])
    rs = rng.uniform(0.1, 0.5, ns)
    shapes = ShapeSet(
        box_half=hb,
        box_labels=np.zeros(nb, int),
        cyl_radius=rc,
        cyl_half_length=hc,
        cyl_labels=np.arange(nc) + 1,
        sph_radius=rs,
        sph_labels=np.full(ns, 99),
    )
    fast, labels = cast_rays(o, d, shapes, (Rb, pb), (Rc, pc), ps)
    general = np.vstack(
        [
            ray_boxes(o, d, Rb, pb, hb),
            ray_cylinders(o, d, Rc, pc, rc, hc),
            ray_spheres(o, d, ps, rs),
        ]
    )
    ref = np.min(general, axis=0)
    assert np.any(np.isfinite(ref)) and np.any(np.isinf(ref))
    np.testing.assert_array_equal(np.isfinite(fast), np.isfinite(ref))
    np.testing.assert_allclose(fast[np.isfinite(ref)], ref[np.isfinite(ref)], atol=1e-9)
    all_labels = np.concatenate([np.zeros(nb, int), np.arange(nc) + 1, np.full(ns, 99)])
    hit = np.isfinite(ref)
    np.testing.assert_array_equal(labels[hit], all_labels[np.argmin(general, axis=0)][hit])


@pytest.mark.parametrize("height,hits", [(0.30, True), (1.20, False)])
def test_mount_height_sets_the_scan_plane(height, hits):
    text = (
        "world: {bounds: [0, 0, 6, 6], boxes: [{center: [4, 3], size: [1, 1], height: 1.0}]}\n"
        "robot: {start: [1, 3, 0], goal: [2, 2]}\n"
        f"params:\n  lidar: {{mount_height: {height}, noise_std: 0.0}}\n"
    )
    scan, _, _ = first_scan(text)
    ahead = scan.ranges[int(np.argmin(np.abs(scan.angles)))]
    if hits:  # the box's near face is 2.5 m ahead
        assert ahead == pytest.approx(2.5, abs=1e-9)
    else:  # the scan plane passes over the 1 m box (and the 1 m walls)
        assert np.isinf(ahead)
