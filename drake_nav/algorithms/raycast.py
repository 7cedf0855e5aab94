"""Analytic ray casting against boxes, cylinders and spheres in any pose (pure numpy).

Drake's ``QueryObject`` has no ray cast, so the lidar casts its beams against the shapes the
SceneGraph holds. Each ``ray_*`` function takes rays (origin ``o`` (3,), unit directions ``d``
(M, 3)) and a stack of N shapes, and returns (N, M) distances along the rays to the first
surface hit at t >= 0 (``inf`` where a ray misses). A ray starting inside a shape hits it at 0.

:func:`cast_rays` uses an exact 2D fast path when the rays are horizontal and a shape stands
upright (its z axis vertical), as walls, boxes, posts and people do: the scan plane then cuts the
shape in a rectangle or a circle (or misses it, above or below). Any other pose takes the general
3D path. Both give the same distances; the 2D path is several times faster.
"""

import dataclasses as dc

import numpy as np

__all__ = [
    "ShapeSet",
    "cast_rays",
    "ray_boxes",
    "ray_circles_2d",
    "ray_cylinders",
    "ray_rects_2d",
    "ray_spheres",
]

_EPS = 1e-12


def _to_local(o: np.ndarray, d: np.ndarray, R: np.ndarray, p: np.ndarray):
    """Ray origins (N, 3) and directions (N, M, 3) in each shape's frame."""
    o_local = np.einsum("nji,nj->ni", R, o[None, :] - p)  # R^T (o - p)
    d_local = np.matmul(d[None, :, :], R)  # (R^T d)^T = d^T R
    return o_local, d_local


def ray_rects_2d(o2: np.ndarray, d2: np.ndarray, R2: np.ndarray, p2: np.ndarray, half2):
    """2D distances to N rectangles (rotations R2 (N, 2, 2), centres p2 (N, 2), half sizes)."""
    o_l = np.einsum("nji,nj->ni", R2, o2[None, :] - p2)
    d_l = np.matmul(d2[None, :, :], R2)  # (N, M, 2)
    d_safe = np.where(np.abs(d_l) < _EPS, np.where(d_l < 0, -_EPS, _EPS), d_l)
    inv = 1.0 / d_safe
    lo = (-half2[:, None, :] - o_l[:, None, :]) * inv
    hi = (half2[:, None, :] - o_l[:, None, :]) * inv
    t_near = np.maximum(np.minimum(lo[..., 0], hi[..., 0]), np.minimum(lo[..., 1], hi[..., 1]))
    t_far = np.minimum(np.maximum(lo[..., 0], hi[..., 0]), np.maximum(lo[..., 1], hi[..., 1]))
    t_near = np.maximum(t_near, 0.0)
    return np.where(t_far >= t_near, t_near, np.inf)


def ray_circles_2d(o2: np.ndarray, d2: np.ndarray, p2: np.ndarray, radius: np.ndarray):
    """2D distances to N circles (centres p2 (N, 2), radius (N,))."""
    oc = o2[None, :] - p2
    b = oc @ d2.T
    c = np.sum(oc**2, axis=1)[:, None] - radius[:, None] ** 2
    disc = b**2 - c
    t = -b - np.sqrt(np.maximum(disc, 0.0))
    t = np.where(c <= 0, 0.0, t)
    return np.where((disc >= 0) & (t >= 0), t, np.inf)


def ray_boxes(o: np.ndarray, d: np.ndarray, R: np.ndarray, p: np.ndarray, half: np.ndarray):
    """Distances to N boxes (rotations R (N, 3, 3), centres p (N, 3), half sizes (N, 3))."""
    if len(p) == 0:
        return np.full((0, len(d)), np.inf)
    o_l, d_l = _to_local(o, d, R, p)
    d_safe = np.where(np.abs(d_l) < _EPS, np.where(d_l < 0, -_EPS, _EPS), d_l)
    inv = 1.0 / d_safe
    t1 = (-half[:, None, :] - o_l[:, None, :]) * inv
    t2 = (half[:, None, :] - o_l[:, None, :]) * inv
    lo, hi = np.minimum(t1, t2), np.maximum(t1, t2)
    # Over the three axes, pairwise (a reduction along a length-3 axis is slow in numpy).
    t_near = np.maximum(np.maximum(lo[..., 0], lo[..., 1]), lo[..., 2])
    t_far = np.minimum(np.minimum(hi[..., 0], hi[..., 1]), hi[..., 2])
    hit = t_far >= np.maximum(t_near, 0.0)
    return np.where(hit, np.maximum(t_near, 0.0), np.inf)


def ray_cylinders(
    o: np.ndarray,
    d: np.ndarray,
    R: np.ndarray,
    p: np.ndarray,
    radius: np.ndarray,
    half_length: np.ndarray,
):
    """Distances to N finite cylinders, axis z of their frames, radius and half length (N,)."""
    if len(p) == 0:
        return np.full((0, len(d)), np.inf)
    o_l, d_l = _to_local(o, d, R, p)
    ox, oy, oz = (o_l[:, None, i] for i in range(3))
    dx, dy, dz = (d_l[..., i] for i in range(3))
    r = radius[:, None]
    h = half_length[:, None]
    inside_xy = ox**2 + oy**2 <= r**2
    inside_z = np.abs(oz) <= h
    # Side: |(o + t d)_xy| = r.
    a = dx**2 + dy**2
    b = 2.0 * (ox * dx + oy * dy)
    c = ox**2 + oy**2 - r**2
    disc = b**2 - 4.0 * a * c
    a_safe = np.where(a < _EPS, 1.0, a)
    sq = np.sqrt(np.maximum(disc, 0.0))
    t_side = (-b - sq) / (2.0 * a_safe)
    z_side = oz + t_side * dz
    side_ok = (a >= _EPS) & (disc >= 0) & (t_side >= 0) & (np.abs(z_side) <= h)
    best = np.where(side_ok, t_side, np.inf)
    # Caps: z = +-h.
    dz_safe = np.where(np.abs(dz) < _EPS, _EPS, dz)
    for sign in (-1.0, 1.0):
        t_cap = (sign * h - oz) / dz_safe
        x = ox + t_cap * dx
        y = oy + t_cap * dy
        cap_ok = (np.abs(dz) >= _EPS) & (t_cap >= 0) & (x**2 + y**2 <= r**2)
        best = np.where(cap_ok, np.minimum(best, t_cap), best)
    return np.where(inside_xy & inside_z, 0.0, best)


def ray_spheres(o: np.ndarray, d: np.ndarray, p: np.ndarray, radius: np.ndarray):
    """Distances to N spheres (centres p (N, 3), radius (N,))."""
    if len(p) == 0:
        return np.full((0, len(d)), np.inf)
    oc = o[None, :] - p  # (N, 3)
    b = oc @ d.T  # (N, M), half the linear coefficient
    c = np.sum(oc**2, axis=1)[:, None] - radius[:, None] ** 2
    disc = b**2 - c
    sq = np.sqrt(np.maximum(disc, 0.0))
    t = -b - sq
    t = np.where(c <= 0, 0.0, t)  # inside
    return np.where((disc >= 0) & (t >= 0), t, np.inf)


@dc.dataclass
class ShapeSet:
    """Shapes to cast against, grouped by kind; each shape carries an integer label.

    Poses (``*_R`` (N, 3, 3), ``*_p`` (N, 3)) are set before each cast; sizes are fixed.
    """

    box_half: np.ndarray = dc.field(default_factory=lambda: np.zeros((0, 3)))
    box_labels: np.ndarray = dc.field(default_factory=lambda: np.zeros(0, np.int64))
    cyl_radius: np.ndarray = dc.field(default_factory=lambda: np.zeros(0))
    cyl_half_length: np.ndarray = dc.field(default_factory=lambda: np.zeros(0))
    cyl_labels: np.ndarray = dc.field(default_factory=lambda: np.zeros(0, np.int64))
    sph_radius: np.ndarray = dc.field(default_factory=lambda: np.zeros(0))
    sph_labels: np.ndarray = dc.field(default_factory=lambda: np.zeros(0, np.int64))

    @property
    def size(self) -> int:
        return len(self.box_labels) + len(self.cyl_labels) + len(self.sph_labels)


def _upright(R: np.ndarray) -> np.ndarray:
    """(N,) True where a shape's z axis is vertical (up or down)."""
    return np.abs(np.abs(R[:, 2, 2]) - 1.0) < 1e-9


def cast_rays(
    o: np.ndarray,
    d: np.ndarray,
    shapes: ShapeSet,
    box_pose: tuple[np.ndarray, np.ndarray],
    cyl_pose: tuple[np.ndarray, np.ndarray],
    sph_p: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """First hit of each ray among all shapes.

    Args:
        o: (3,) ray origin (world).
        d: (M, 3) unit ray directions (world).
        shapes: sizes and labels.
        box_pose, cyl_pose: (R (N, 3, 3), p (N, 3)) world poses of the boxes and cylinders.
        sph_p: (N, 3) sphere centres.

    Returns:
        ranges (M,) (``inf`` on a miss) and labels (M,) of the shape hit (-1 on a miss).
    """
    m = len(d)
    flat = bool(np.all(np.abs(d[:, 2]) < 1e-12))
    o2, d2, z = o[:2], d[:, :2], o[2]
    best = np.full(m, np.inf)
    best_label = np.full(m, -1, np.int64)

    def merge(dist: np.ndarray, labels: np.ndarray) -> None:
        if len(dist) == 0:
            return
        k = np.argmin(dist, axis=0)
        t = dist[k, np.arange(m)]
        closer = t < best
        best[closer] = t[closer]
        best_label[closer] = labels[k][closer]

    R, p = box_pose
    half, labels = shapes.box_half, shapes.box_labels
    fast = _upright(R) & flat if len(p) else np.zeros(0, bool)
    if np.any(fast):
        cut = fast & (np.abs(z - p[:, 2]) <= half[:, 2])
        if np.any(cut):
            merge(
                ray_rects_2d(o2, d2, R[cut][:, :2, :2], p[cut][:, :2], half[cut][:, :2]),
                labels[cut],
            )
    if np.any(~fast):
        merge(ray_boxes(o, d, R[~fast], p[~fast], half[~fast]), labels[~fast])

    R, p = cyl_pose
    radius, hl, labels = shapes.cyl_radius, shapes.cyl_half_length, shapes.cyl_labels
    fast = _upright(R) & flat if len(p) else np.zeros(0, bool)
    if np.any(fast):
        cut = fast & (np.abs(z - p[:, 2]) <= hl)
        if np.any(cut):
            merge(ray_circles_2d(o2, d2, p[cut][:, :2], radius[cut]), labels[cut])
    if np.any(~fast):
        merge(ray_cylinders(o, d, R[~fast], p[~fast], radius[~fast], hl[~fast]), labels[~fast])

    if len(sph_p):
        if flat:
            dz = z - sph_p[:, 2]
            cut = np.abs(dz) <= shapes.sph_radius
            if np.any(cut):
                r2 = np.sqrt(shapes.sph_radius[cut] ** 2 - dz[cut] ** 2)
                merge(ray_circles_2d(o2, d2, sph_p[cut][:, :2], r2), shapes.sph_labels[cut])
        else:
            merge(ray_spheres(o, d, sph_p, shapes.sph_radius), shapes.sph_labels)
    return best, best_label
