"""Scan clustering and the static map (paper Sec. III-A and Algorithm 3, line 2). Pure numpy.

One scan is processed in these steps (each a function below, driven by :func:`process_scan`):

1. :func:`scan_points_world` — the scan's valid returns as world points, from the ranges, the
   beam angles and the robot's pose (odometry). NaN, inf, zero and negative ranges are dropped.
2. :func:`explained_by_map` — points on (or next to) cells the static map holds as confidently
   occupied are static without clustering (background subtraction). This keeps DBSCAN cheap:
   in steady state it only sees the returns the map does not explain.
3. :func:`dbscan_labels` — DBSCAN (scikit-learn) on the remaining points.
4. :func:`cluster_stats`, :func:`extends_mapped_surface`, :func:`arc_is_convex` and
   :func:`fit_circle` — per cluster: centroid, extent and count; a person-sized cluster
   (extent <= max_person_extent) that stands out from the mapped background and bulges like
   the near side of a person gets its centre from a circle fit, with its covariance (the
   tracker's measurement and R).
5. :func:`update_log_odds` — the bounded occupancy grid: log-odds up on the cells of static
   returns, down on the cells each beam crosses (free-space clearing), so the ghost of a person
   who stood somewhere clears once the space is seen empty.
"""

import dataclasses as dc

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components
from sklearn.cluster import DBSCAN

__all__ = [
    "CircleFit",
    "MapGrid",
    "cluster_stats",
    "dbscan_labels",
    "explained_by_map",
    "extends_mapped_surface",
    "fit_circle",
    "fit_circles",
    "near_moving_tracks",
    "scan_points_world",
    "update_log_odds",
]


def scan_points_world(
    ranges: np.ndarray, angles: np.ndarray, pose: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """World points of the valid returns.

    Args:
        ranges: (M,) m; inf, NaN, zero and negative values are not returns.
        angles: (M,) rad in the sensor frame (the sensor sits on the robot's origin, x ahead).
        pose: [x, y, yaw] of the robot (m, m, rad).

    Returns:
        beam indices (K,) of the valid returns and their world points (K, 2).
    """
    r = np.asarray(ranges, float)
    valid = np.isfinite(r) & (r > 0)
    idx = np.flatnonzero(valid)
    th = pose[2] + np.asarray(angles, float)[idx]
    pts = np.column_stack([pose[0] + r[idx] * np.cos(th), pose[1] + r[idx] * np.sin(th)])
    return idx, pts


def near_moving_tracks(points: np.ndarray, predicted: np.ndarray, gate: float) -> np.ndarray:
    """(K,) bool: points within ``gate`` (m) of any predicted moving-track position (T, 2)."""
    if len(points) == 0 or len(predicted) == 0:
        return np.zeros(len(points), bool)
    d2 = np.sum((points[:, None, :] - predicted[None, :, :]) ** 2, axis=2)
    return np.any(d2 <= gate**2, axis=1)


@dc.dataclass(frozen=True)
class MapGrid:
    """Geometry of the occupancy grid: rows are y, columns are x (as in StaticMap)."""

    origin: np.ndarray  # (2,) m, lower-left corner
    resolution: float  # m
    shape: tuple[int, int]  # (rows, cols)

    @classmethod
    def around(cls, bounds: list[float], margin: float, resolution: float) -> "MapGrid":
        """A grid covering ``bounds`` (x_min, y_min, x_max, y_max) plus ``margin`` (m)."""
        x0, y0, x1, y1 = bounds
        origin = np.array([x0 - margin, y0 - margin])
        cols = int(np.ceil((x1 - x0 + 2 * margin) / resolution))
        rows = int(np.ceil((y1 - y0 + 2 * margin) / resolution))
        return cls(origin, float(resolution), (rows, cols))

    def flat_index(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Flat cell indices of points and a mask of those inside the grid."""
        ij = np.floor((np.asarray(points, float) - self.origin) / self.resolution).astype(np.int64)
        rows, cols = self.shape
        inside = (ij[:, 0] >= 0) & (ij[:, 0] < cols) & (ij[:, 1] >= 0) & (ij[:, 1] < rows)
        return ij[:, 1] * cols + ij[:, 0], inside


def explained_by_map(
    points: np.ndarray, log_odds: np.ndarray, grid: MapGrid, threshold: float
) -> np.ndarray:
    """(K,) bool: points on or next to (8-neighbourhood) a cell with log-odds >= threshold.

    The neighbourhood absorbs the scatter of a surface's returns over adjacent cells (range
    noise, grazing incidence), so a wall seen at a slant does not break into unexplained
    fragments that look like people.
    """
    ij = np.floor((np.asarray(points, float) - grid.origin) / grid.resolution).astype(np.int64)
    rows, cols = grid.shape
    out = np.zeros(len(points), bool)
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            c, r = ij[:, 0] + dj, ij[:, 1] + di
            inside = (c >= 0) & (c < cols) & (r >= 0) & (r < rows)
            out[inside] |= log_odds[r[inside], c[inside]] >= threshold
    return out


def seen_free(
    points: list[np.ndarray], log_odds: np.ndarray, grid: MapGrid, level: float, share: float
) -> np.ndarray:
    """(C,) bool: at least ``share`` of each cluster's returns fell on cells the map had seen
    free (log-odds at most ``-level``; cells off the grid count as unknown, 0).

    The evidence of motion: a person who walked somewhere stands where the beams went through
    a moment before, so the returns of their near side fall on floor seen free. A static
    surface's returns fall on cells no beam ever passed (beams stop at a surface), however its
    cluster grows and its fitted centre slides as the robot reveals it; range noise spills a
    minority of them into the free cell in front. (The fitted centre is no such cue: behind a
    thin pillar or a small block's corner lies floor the robot saw from elsewhere.)
    """
    out = np.zeros(len(points), bool)
    flat_lo = log_odds.ravel()
    for k, pts in enumerate(points):
        if len(pts) == 0:
            continue
        flat, inside = grid.flat_index(pts)
        values = np.where(inside, flat_lo[np.where(inside, flat, 0)], 0.0)
        out[k] = bool(np.mean(values <= -level) >= share)
    return out


def add_pose_uncertainty(
    centers: np.ndarray,
    covs: np.ndarray,
    sensor: np.ndarray,
    position_std: float,
    yaw_std: float,
) -> np.ndarray:
    """(C, 2, 2) the covariances of world-frame points measured from an uncertain pose.

    A point at range r from the sensor, measured from a pose with white position noise
    ``position_std`` (m, per axis) and yaw noise ``yaw_std`` (rad), moves by the position error
    and by r times the yaw error across the line of sight (first order):
    ``cov + position_std^2 I + (r yaw_std)^2 n n^T``, n the unit normal to the line of sight.
    """
    centers = np.asarray(centers, float).reshape(-1, 2)
    covs = np.asarray(covs, float).reshape(-1, 2, 2)
    d = centers - np.asarray(sensor, float)[:2]
    r = np.linalg.norm(d, axis=1)
    n = np.column_stack([-d[:, 1], d[:, 0]]) / np.maximum(r, 1e-9)[:, None]
    across = (r * yaw_std) ** 2
    return (
        covs + position_std**2 * np.eye(2) + across[:, None, None] * np.einsum("ki,kj->kij", n, n)
    )


def dbscan_labels(points: np.ndarray, eps: float, min_samples: int) -> np.ndarray:
    """DBSCAN cluster labels (K,), -1 for noise; no work when there are too few points.

    scikit-learn's DBSCAN, except for small sets (at most SMALL_DBSCAN points — the usual case
    once the map explains the background), where its fixed cost (about 0.5 ms) dominates:
    those are clustered by :func:`_dbscan_small`, the same algorithm on a dense neighbour
    matrix (a test checks both agree).
    """
    if len(points) < min_samples:
        return np.full(len(points), -1, np.int64)
    if len(points) <= SMALL_DBSCAN:
        return _dbscan_small(points, eps, min_samples)
    # Brute force is the fastest neighbour search for a few hundred points.
    algorithm = "brute" if len(points) <= 300 else "ball_tree"
    db = DBSCAN(eps=eps, min_samples=min_samples, algorithm=algorithm)
    return db.fit(points).labels_.astype(np.int64)


#: Point sets at most this large are clustered without scikit-learn's overhead.
SMALL_DBSCAN = 64


def _dbscan_small(points: np.ndarray, eps: float, min_samples: int) -> np.ndarray:
    """DBSCAN on a dense neighbour matrix: core points (>= min_samples neighbours within eps,
    itself included) connected through eps-neighbourhoods form clusters; a border point joins
    the cluster of its first core neighbour; the rest is noise."""
    d2 = np.sum((points[:, None, :] - points[None, :, :]) ** 2, axis=2)
    near = d2 <= eps * eps
    core = near.sum(axis=1) >= min_samples
    labels = np.full(len(points), -1, np.int64)
    idx = np.flatnonzero(core)
    if len(idx) == 0:
        return labels
    _, comp = connected_components(csr_matrix(near[np.ix_(idx, idx)]), directed=False)
    labels[idx] = comp
    border = ~core & near[:, core].any(axis=1)
    first_core = np.argmax(near[np.ix_(np.flatnonzero(border), idx)], axis=1)
    labels[border] = comp[first_core]
    return labels


def cluster_stats(
    points: np.ndarray, labels: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[np.ndarray]]:
    """Per cluster (labels >= 0): centroid (C, 2), extent (C,), count (C,), member indices.

    The extent is the largest distance between two members.
    """
    ids = np.unique(labels[labels >= 0])
    centroids = np.zeros((len(ids), 2))
    extents = np.zeros(len(ids))
    counts = np.zeros(len(ids), np.int64)
    members = []
    for k, c in enumerate(ids):
        m = np.flatnonzero(labels == c)
        p = points[m]
        centroids[k] = p.mean(axis=0)
        counts[k] = len(m)
        if len(m) > 1:
            # The two ends of a scan arc are nearly the farthest pair; check all pairs only
            # when the cluster is small, else bound it by the bounding-box diagonal.
            if len(m) <= 64:
                d = p[:, None, :] - p[None, :, :]
                extents[k] = float(np.sqrt(np.max(np.sum(d * d, axis=2))))
            else:
                extents[k] = float(np.linalg.norm(p.max(axis=0) - p.min(axis=0)))
        members.append(m)
    return centroids, extents, counts, members


@dc.dataclass(frozen=True)
class CircleFit:
    """A person's centre from the visible arc of a circle."""

    center: np.ndarray  # (2,) m
    radius: float  # m
    cov: np.ndarray  # (2, 2) m^2, covariance of the centre
    rms: float  # m, RMS of the radial residuals
    radius_meas: float = float("nan")  # m, this arc's own radius estimate (prior removed)
    radius_meas_var: float = float("inf")  # m^2, its variance (inf: the arc tells nothing)


#: Floor on |cos(beam, circle normal)| in the circle fit's noise model.
GRAZING_FLOOR = 0.3


def _centre_guess(points: np.ndarray, sensor: np.ndarray, radius: float) -> np.ndarray:
    """The centroid pushed away from the sensor by 2r/pi (a half arc's centroid offset)."""
    centroid = points.mean(axis=0)
    view = centroid - sensor
    dist = np.linalg.norm(view)
    u = view / dist if dist > 1e-9 else np.array([1.0, 0.0])
    return centroid + (2.0 / np.pi) * radius * u


def fit_circle(
    points: np.ndarray,
    sensor: np.ndarray,
    radius_prior: float,
    radius_std: float,
    noise_std: float,
    floor_std: float,
    iterations: int = 8,
    known_radius: tuple[float, float] | None = None,
    initial_center: np.ndarray | None = None,
) -> CircleFit:
    """Fit a circle to the visible arc of a person; the centre is the measurement.

    The lidar sees only the near side of a person: the centroid of the arc sits short of the
    centre (by about 0.19 m for a 0.3 m cylinder seen across its width), so the centre is
    fitted. Gauss-Newton on the radial residuals ``|p_i - c| - r`` with a Gaussian prior on the
    radius (``radius_prior`` +- ``radius_std``), started from the centroid pushed away from the
    sensor by ``2 r / pi`` (or from ``initial_center``). Range noise moves a return along its
    beam, so each residual's noise is ``noise_std * |cos(beam, normal)|`` (floored at
    GRAZING_FLOOR where the beam grazes the circle).

    The covariance of the centre is ``s^2 (J^T W J + prior)^-1`` marginalised to the centre,
    with ``s`` the larger of ``noise_std`` and the fit's RMS residual (in range-noise units),
    plus ``floor_std^2`` on each axis for the model error (people are not cylinders).

    The arc's own information on the radius (the fit with the population prior removed) is
    returned as ``radius_meas`` +- ``radius_meas_var`` for the tracker, which learns each
    person's radius; ``known_radius`` = (mean, variance) from that track then conditions the
    centre (a Gaussian update of the joint centre-radius estimate), shrinking its uncertainty
    along the line of sight. :func:`fit_circles` does the same for many arcs at once.

    Args:
        points: (K, 2) the cluster's world points (K >= 1).
        sensor: (2,) the sensor's world position.
        radius_prior, radius_std: m, population prior on a person's radius.
        noise_std: m, range noise of the lidar.
        floor_std: m, floor on the centre's standard deviation per axis.
        iterations: Gauss-Newton iterations.
        known_radius: (m, m^2) the track's radius estimate, or None.
        initial_center: (2,) m, a starting guess (the track's prediction), or None.
    """
    return fit_circles(
        [points],
        sensor,
        radius_prior,
        radius_std,
        noise_std,
        floor_std,
        iterations,
        [known_radius],
        [initial_center],
    )[0]


def fit_circles(
    point_sets: list[np.ndarray],
    sensor: np.ndarray,
    radius_prior: float,
    radius_std: float,
    noise_std: float,
    floor_std: float,
    iterations: int = 8,
    known_radii: list | None = None,
    initial_centers: list | None = None,
) -> list[CircleFit]:
    """:func:`fit_circle` for many arcs at once (vectorised over arcs; same results)."""
    n = len(point_sets)
    if n == 0:
        return []
    sensor = np.asarray(sensor, float)
    known_radii = known_radii or [None] * n
    initial_centers = initial_centers or [None] * n
    kmax = max(len(p) for p in point_sets)
    P = np.zeros((n, kmax, 2))
    M = np.zeros((n, kmax))
    for i, pts in enumerate(point_sets):
        P[i, : len(pts)] = pts
        M[i, : len(pts)] = 1.0
    counts = M.sum(axis=1)
    c = np.empty((n, 2))
    r = np.empty(n)
    for i, pts in enumerate(point_sets):
        c[i] = (
            _centre_guess(np.asarray(pts, float), sensor, radius_prior)
            if initial_centers[i] is None
            else initial_centers[i]
        )
        r[i] = radius_prior if known_radii[i] is None else known_radii[i][0]
    w_prior = (noise_std / radius_std) ** 2  # the prior as a pseudo-residual weight
    rays = P - sensor
    rays /= np.maximum(np.linalg.norm(rays, axis=2), 1e-9)[..., None]
    H = np.tile(np.eye(3), (n, 1, 1))
    for _ in range(iterations):
        diff = P - c[:, None, :]
        norm = np.maximum(np.linalg.norm(diff, axis=2), 1e-9)
        res = (norm - r[:, None]) * M
        J = np.stack([-diff[..., 0] / norm, -diff[..., 1] / norm, -np.ones_like(norm)], -1)
        proj = np.maximum(np.abs(np.sum(rays * diff, axis=2) / norm), GRAZING_FLOOR)
        w = M / proj**2
        Jw = J * w[..., None]
        H = np.einsum("nki,nkj->nij", Jw, J)
        H[:, 2, 2] += w_prior
        g = np.einsum("nki,nk->ni", Jw, res)
        g[:, 2] += w_prior * (r - radius_prior)
        step = np.linalg.solve(H + 1e-9 * np.eye(3), -g[..., None])[..., 0]
        c = c + step[:, :2]
        r = np.clip(r + step[:, 2], 0.3 * radius_prior, 2.0 * radius_prior)
        if np.max(np.abs(step)) < 1e-5:  # 10 um: far below the noise
            break
    diff = P - c[:, None, :]
    norm = np.maximum(np.linalg.norm(diff, axis=2), 1e-9)
    proj = np.maximum(np.abs(np.sum(rays * diff, axis=2) / norm), GRAZING_FLOOR)
    rms = np.sqrt(np.sum((((norm - r[:, None]) / proj) ** 2) * M, axis=1) / counts)
    s2 = np.maximum(noise_std, rms) ** 2
    cov3s = s2[:, None, None] * np.linalg.inv(H + 1e-12 * np.eye(3))
    fits = []
    for i in range(n):
        cov3 = cov3s[i]
        theta = np.array([c[i, 0], c[i, 1], r[i]])
        # The arc's own radius information: the posterior's minus the population prior's.
        prior_var = radius_std**2 * s2[i] / noise_std**2
        info = 1.0 / cov3[2, 2] - 1.0 / prior_var
        r_meas, r_meas_var = float("nan"), float("inf")
        if info > 1e-9:
            r_meas_var = 1.0 / info
            r_meas = r_meas_var * (r[i] / cov3[2, 2] - radius_prior / prior_var)
        known = known_radii[i]
        if known is not None and np.isfinite(known[1]):
            gain = cov3[:, 2] / (cov3[2, 2] + known[1])
            theta = theta + gain * (known[0] - theta[2])
            cov3 = cov3 - np.outer(gain, cov3[2, :])
        cov = cov3[:2, :2]
        cov = 0.5 * (cov + cov.T) + floor_std**2 * np.eye(2)
        fits.append(
            CircleFit(
                center=theta[:2],
                radius=float(theta[2]),
                cov=cov,
                rms=float(rms[i]),
                radius_meas=float(r_meas),
                radius_meas_var=float(r_meas_var),
            )
        )
    return fits


def _beam_spacing(unit: np.ndarray) -> float:
    """Angle (rad) between neighbouring beams (the smallest, at least 1e-6)."""
    if len(unit) < 2:
        return np.pi
    ang = np.unwrap(np.arctan2(unit[:, 1], unit[:, 0]))
    return float(max(np.min(np.abs(np.diff(ang))), 1e-6))


def update_log_odds(
    log_odds: np.ndarray,
    grid: MapGrid,
    sensor: np.ndarray,
    beam_ends: np.ndarray,
    beam_hit: np.ndarray,
    static_hit: np.ndarray,
    *,
    hit: float,
    miss: float,
    clamp: float,
    clear_range: float,
) -> np.ndarray:
    """One scan's occupancy update (log-odds), returning a new array.

    Every beam clears the cells it crosses up to one cell short of its end (or up to
    ``clear_range`` for beams with no return); static returns raise their end cell. A cell is
    changed once per scan however many beams cross it. Values are clamped to
    ``[-clamp, clamp]`` so that the map can always clear again.

    Args:
        log_odds: (rows, cols) current map (not modified).
        grid: its geometry.
        sensor: (2,) sensor position.
        beam_ends: (B, 2) end points of the beams (the hit point, or the point at
            clear_range for beams with no return).
        beam_hit: (B,) bool, the beam ended on a return.
        static_hit: (B,) bool, the beam's return is static (raises its cell).
        hit, miss: log-odds added / removed.
        clamp: bound on |log-odds|.
        clear_range: m, how far free space is cleared along a beam.
    """
    out = log_odds.copy()
    flat_out = out.ravel()
    sensor = np.asarray(sensor, float)
    vec = beam_ends - sensor
    norm = np.maximum(np.linalg.norm(vec, axis=1), 1e-9)
    length = np.minimum(norm, clear_range)
    unit = vec / norm[:, None]
    res = grid.resolution
    # Free space: a sample every cell width along each beam, stopping one cell short of a hit;
    # odd beams are sampled half a cell later than even ones, so that a cell whose corner one
    # beam crosses between two samples is caught by its neighbour. Near the sensor neighbouring
    # beams cross the same cells, so only every k-th beam is sampled there, k the largest
    # power of two with k * spacing * distance <= a cell width.
    ds = res
    stop = np.where(beam_hit, length - res, length)
    free = np.zeros(flat_out.size, bool)
    rows, cols = grid.shape
    spacing = _beam_spacing(unit)
    ox, oy = sensor[0] - grid.origin[0], sensor[1] - grid.origin[1]
    d0 = 0.0
    k = 1
    while 2 * k * spacing * ds <= ds:  # the first band's k at distance ds
        k *= 2
    n_beams = len(stop)
    all_beams = np.arange(n_beams)
    while True:
        d1 = ds / (spacing * k) if k > 1 else np.inf  # beyond d1 the band's k is too sparse
        # Representatives (every k-th beam) are sampled over the band; a beam in between that
        # reaches farther than its representative (a depth jump) is sampled from where the
        # representative stops, so nothing it crosses is missed.
        rep = np.minimum(all_beams - all_beams % k, n_beams - 1)
        is_rep = all_beams % k == 0
        start_d = np.where(is_rep, d0, np.maximum(d0, stop[rep]))
        end_d = np.minimum(stop, d1 - 1e-12)
        j0 = np.maximum(np.ceil(start_d / ds), 1).astype(np.int64)
        j1 = np.floor(np.minimum(end_d, 1e6) / ds).astype(np.int64)
        counts = np.maximum(j1 - j0 + 1, 0)
        total = int(counts.sum())
        if total:
            b = np.repeat(all_beams, counts)
            first = np.repeat(np.cumsum(counts) - counts, counts)
            stagger = 0.5 * ((b // k) % 2)
            dist = (np.arange(total) - first + np.repeat(j0, counts) - stagger) * ds
            cx = np.floor((ox + unit[b, 0] * dist) / res).astype(np.int64)
            cy = np.floor((oy + unit[b, 1] * dist) / res).astype(np.int64)
            inside = (cx >= 0) & (cx < cols) & (cy >= 0) & (cy < rows)
            free[cy[inside] * cols + cx[inside]] = True
        if k == 1:
            break
        d0, k = d1, k // 2
    occupied = np.zeros(flat_out.size, bool)
    flat, inside = grid.flat_index(beam_ends[beam_hit & static_hit])
    occupied[flat[inside]] = True
    free &= ~occupied
    flat_out[free] -= miss
    flat_out[occupied] += hit
    np.clip(out, -clamp, clamp, out=out)
    return out


#: Per-beam classes of a processed scan.
NO_RETURN, STATIC, DYNAMIC = -1, 0, 1


@dc.dataclass(frozen=True)
class ScanClassification:
    """The result of :func:`process_scan` for one scan.

    Attributes:
        beam_class: (M,) per beam: NO_RETURN, STATIC or DYNAMIC.
        static_points: (S, 2) m, this scan's static returns (world frame).
        centroids, extents, counts: per person-sized cluster (C, 2), (C,), (C,).
        centers, center_covs: fitted person centres (C, 2) and covariances (C, 2, 2).
        radii, radius_vars: each arc's own radius estimate (m) and variance (m^2; inf when
            the arc is too short to tell).
        dynamic: (C,) bool, the cluster belongs to a moving track.
        seen_free: (C,) bool, most of the cluster's returns fell on cells the map had seen
            free before this scan (:func:`seen_free`), or None.
        log_odds: the updated occupancy grid.
        clustered: number of points DBSCAN saw (the work it did).
        owners: per cell, the id of the track whose returns marked it (-1: none), or None.
    """

    beam_class: np.ndarray
    static_points: np.ndarray
    centroids: np.ndarray
    extents: np.ndarray
    counts: np.ndarray
    centers: np.ndarray
    center_covs: np.ndarray
    radii: np.ndarray
    radius_vars: np.ndarray
    dynamic: np.ndarray
    log_odds: np.ndarray
    clustered: int
    owners: np.ndarray | None = None
    seen_free: np.ndarray | None = None


def extends_mapped_surface(
    points: np.ndarray, members: np.ndarray, explained: np.ndarray, reach: float
) -> bool:
    """Whether a cluster continues a surface the map already holds.

    ``points`` are the scan's returns in beam order. A person stands out from what is behind
    it: at both ends of its arc the neighbouring beams jump in depth. A fragment of wall
    revealed as a person walks on, or seen past an occluder, instead touches returns the map
    explains: the return just beyond one of its ends is explained and within ``reach`` (m).
    """
    lo, hi = int(members.min()), int(members.max())
    for end, neighbour in ((lo, lo - 1), (hi, hi + 1)):
        if 0 <= neighbour < len(points) and explained[neighbour]:
            if np.linalg.norm(points[neighbour] - points[end]) <= reach:
                return True
    return False


def arc_is_convex(points: np.ndarray, sensor: np.ndarray, radius: float, noise_std: float):
    """Whether a cluster bulges toward the sensor like the near side of a person.

    The visible side of a cylinder of radius r seen with chord c bulges toward the sensor by
    the sagitta ``r - sqrt(r^2 - c^2 / 4)``; a flat wall fragment does not bulge. Chords too
    short to tell (expected sagitta under three noise deviations) pass.
    """
    p = np.asarray(points, float)
    if len(p) < 3:
        return True
    to_sensor = np.asarray(sensor, float) - p.mean(axis=0)
    n = to_sensor / max(np.linalg.norm(to_sensor), 1e-9)
    along = np.array([-n[1], n[0]])
    s = p @ along
    a, b = p[np.argmin(s)], p[np.argmax(s)]
    chord = float(np.linalg.norm(b - a))
    half = min(chord / 2.0, radius)
    expected = radius - np.sqrt(radius**2 - half**2)
    if expected < 3.0 * noise_std:
        return True
    bulge = float(
        np.max(
            (p - a) @ n
            - ((b - a) @ n) * np.clip((s - s.min()) / max(s.max() - s.min(), 1e-9), 0, 1)
        )
    )
    return bulge >= 0.4 * expected


def clear_footprints(
    log_odds: np.ndarray, grid: MapGrid, centers: np.ndarray, radii: np.ndarray
) -> None:
    """Unmark (in place, to at most 0: unknown) the cells whose centres lie within ``radii`` of
    ``centers``: where a walking person is, nothing static can be.

    This is what frees the spot where a person stood long enough to be mapped and then walked
    off toward the robot, hiding that spot from the lidar with its own body (the beams that
    would clear it end on the person). Callers pass the person's radius less one cell, so the
    surface cells of a wall the person brushes past stay marked.
    """
    res = grid.resolution
    rows, cols = log_odds.shape
    for (cx, cy), r in zip(np.asarray(centers, float), np.asarray(radii, float), strict=True):
        if not (np.isfinite(cx) and np.isfinite(cy)) or r <= 0:
            continue
        i0 = max(int(np.floor((cy - r - grid.origin[1]) / res)), 0)
        i1 = min(int(np.ceil((cy + r - grid.origin[1]) / res)), rows)
        j0 = max(int(np.floor((cx - r - grid.origin[0]) / res)), 0)
        j1 = min(int(np.ceil((cx + r - grid.origin[0]) / res)), cols)
        if i0 >= i1 or j0 >= j1:
            continue
        yc = grid.origin[1] + (np.arange(i0, i1) + 0.5) * res
        xc = grid.origin[0] + (np.arange(j0, j1) + 0.5) * res
        inside = (xc[None, :] - cx) ** 2 + (yc[:, None] - cy) ** 2 <= r * r
        block = log_odds[i0:i1, j0:j1]
        block[inside] = np.minimum(block[inside], 0.0)


def process_scan(
    ranges: np.ndarray,
    angles: np.ndarray,
    pose: np.ndarray,
    track_xy: np.ndarray,
    track_moving: np.ndarray,
    track_settled: np.ndarray,
    log_odds: np.ndarray,
    grid: MapGrid,
    params,
    noise_std: float,
    track_radius: np.ndarray | None = None,
    track_claim: np.ndarray | None = None,
    *,
    track_ids: np.ndarray | None = None,
    cell_owners: np.ndarray | None = None,
) -> ScanClassification:
    """Classify one scan's returns static / dynamic, cluster candidates, update the map.

    Rules, per return:

    - on (or next to) a confidently occupied cell -> static (explained by the map, not
      clustered), unless it lies on a tracked person (within person_radius + claim_margin of
      a recent track's predicted centre);
    - else clustered with DBSCAN. Clusters larger than a person, and unclustered returns, are
      static and mark the map. A person-sized cluster that bulges like a person is a
      measurement for the tracker; it is dynamic if the nearest recent track is moving, static
      otherwise, and marks the map only once its track has stood still for ``settle_time``, so
      that a walking person, tracked but not yet flagged moving, leaves no trail in the map.

    Where a person stood (and was mapped) is freed once it walks off: the cells its returns
    marked (``cell_owners``, with ``track_ids``; its own track moving, or a moving track
    overlapping its standing track's body) and the cells inside a moving track's body (its
    radius less one cell) are set to at most 0. Walking straight at the robot, the person
    hides the spot it left with its own body, so no beam would clear it.

    Args:
        ranges, angles: the scan (sensor frame).
        pose: the robot's [x, y, yaw] (odometry); the sensor sits on its origin.
        track_xy: (T, 2) predicted positions, at the scan's time, of the recently updated tracks.
        track_moving: (T,) bool, confirmed and moving.
        track_settled: (T,) bool, has stood still for settle_time.
        track_radius: (T, 2) each track's radius estimate (m) and its variance (m^2), or None.
        track_claim: (T,) m, radius around each predicted centre within which returns are the
            track's (default person_radius + claim_margin; larger for coasting tracks).
        log_odds: the occupancy grid before this scan.
        grid: its geometry.
        params: ClustererParams.
        noise_std: m, the lidar's range noise.
        track_ids: (T,) int ids of the tracks (with ``cell_owners``).
        cell_owners: (rows, cols) int, per cell the id of the track whose returns marked it, -1
            none (not modified; the result carries the updated grid).
    """
    m = len(ranges)
    beam_class = np.full(m, NO_RETURN, np.int64)
    idx, pts = scan_points_world(ranges, angles, pose)
    sensor = np.asarray(pose[:2], float)
    dist = np.linalg.norm(pts - sensor, axis=1)
    moving_xy = track_xy[track_moving]
    # Gated clustering: returns on a tracked person are that track's cluster without DBSCAN —
    # unexplained ones within its claim radius (person radius + margin, wider while it
    # coasts), mapped ones only within its radius + 5 cm (a person who stood still and was
    # mapped keeps its track and is followed the moment it walks off, without taking in a
    # wall beside it). DBSCAN clusters the rest of the unexplained returns.
    if track_claim is None:
        track_claim = np.full(len(track_xy), params.person_radius + params.claim_margin)
    on_map = explained_by_map(pts, log_odds, grid, params.log_odds_explained)
    claimed = np.zeros(len(pts), bool)
    labels = np.full(len(pts), -1, np.int64)
    if len(pts) and len(track_xy):
        d = np.sqrt(np.sum((pts[:, None, :] - track_xy[None, :, :]) ** 2, axis=2))
        nearest = np.argmin(d, axis=1)
        dn = d[np.arange(len(pts)), nearest]
        body = params.person_radius + 0.05
        if track_radius is not None:
            body = track_radius[nearest, 0] + 0.05
        claimed = np.where(on_map, dn <= body, dn <= track_claim[nearest])
        labels[claimed] = nearest[claimed]
    explained = on_map & ~claimed
    to_cluster = ~explained & ~claimed & (dist <= params.cluster_range)
    sub = np.flatnonzero(to_cluster)
    free_labels = dbscan_labels(pts[sub], params.eps, params.min_samples)
    labels[sub] = np.where(free_labels >= 0, free_labels + len(track_xy), -1)
    centroids, extents, counts, members = cluster_stats(pts, labels)
    point_dynamic = np.zeros(len(pts), bool)
    point_unmarked = np.zeros(len(pts), bool)  # static but not (yet) marking the map
    point_owner = np.full(len(pts), -1, np.int64)  # the settled track a marking return is on
    keep, owners, knowns, starts = [], [], [], []
    for k in np.flatnonzero(extents <= params.max_person_extent):
        mem = members[k]
        if not np.any(claimed[mem]) and extends_mapped_surface(
            pts, mem, explained, 1.5 * params.eps
        ):
            continue  # newly revealed static surface (e.g. behind a person who walked on)
        if not arc_is_convex(pts[mem], sensor, params.person_radius, noise_std):
            continue  # flat: a piece of wall, not a person
        owner = -1
        if len(track_xy):
            guess = _centre_guess(pts[mem], sensor, params.person_radius)
            d = np.linalg.norm(track_xy - guess, axis=1)
            j = int(np.argmin(d))
            owner = j if d[j] <= params.track_gate else -1
        keep.append(k)
        owners.append(owner)
        knowns.append(
            (float(track_radius[owner, 0]), float(track_radius[owner, 1]))
            if owner >= 0 and track_radius is not None
            else None
        )
        starts.append(track_xy[owner] if owner >= 0 else None)
    fits = fit_circles(
        [pts[members[k]] for k in keep],
        sensor,
        params.person_radius,
        params.person_radius_std,
        noise_std,
        params.center_floor_std,
        known_radii=knowns,
        initial_centers=starts,
    )
    dynamic = []
    for k, owner in zip(keep, owners, strict=True):
        mem = members[k]
        is_dyn = owner >= 0 and bool(track_moving[owner])
        dynamic.append(is_dyn)
        if is_dyn:
            point_dynamic[mem] = True
        elif owner < 0 or not track_settled[owner]:
            point_unmarked[mem] = True
        elif track_ids is not None:
            point_owner[mem] = int(track_ids[owner])
    # Unexplained returns near a moving track that no person cluster took: the person's loose
    # returns (within a person's radius of the predicted centre, plus a margin).
    loose = to_cluster & ~point_dynamic & (labels < 0)
    if np.any(loose) and len(moving_xy):
        d = np.min(np.linalg.norm(pts[loose, None, :] - moving_xy[None], axis=2), axis=1)
        near = np.flatnonzero(loose)[d <= params.person_radius + 0.15]
        point_dynamic[near] = True
    is_static = ~point_dynamic
    beam_class[idx] = np.where(is_static, STATIC, DYNAMIC)
    # Map: every beam clears free space; static returns (but pending people) mark their cell.
    th = pose[2] + np.asarray(angles, float)
    r = np.asarray(ranges, float)
    hit = np.isfinite(r) & (r > 0)
    far = np.where(hit, np.minimum(r, params.clear_range), params.clear_range)
    ends = sensor + far[:, None] * np.column_stack([np.cos(th), np.sin(th)])
    marks = np.zeros(m, bool)
    marks[idx] = is_static & ~point_unmarked
    within = hit & (r <= params.clear_range)
    new_log_odds = update_log_odds(
        log_odds,
        grid,
        sensor,
        ends,
        within,
        marks,
        hit=params.log_odds_hit,
        miss=params.log_odds_miss,
        clamp=params.log_odds_max,
        clear_range=params.clear_range,
    )
    beyond = hit & marks & ~within
    if np.any(beyond):
        ends_far = sensor + r[beyond, None] * np.column_stack(
            [np.cos(th[beyond]), np.sin(th[beyond])]
        )
        flat, inside = grid.flat_index(ends_far)
        flat_lo = new_log_odds.ravel()
        flat_lo[np.unique(flat[inside])] += params.log_odds_hit
        np.clip(new_log_odds, -params.log_odds_max, params.log_odds_max, out=new_log_odds)
    new_owners = None
    if cell_owners is not None:
        new_owners = cell_owners.copy()
        flat_owner = new_owners.ravel()
        beam_owner = np.full(m, -1, np.int64)
        beam_owner[idx] = point_owner
        flat, inside = grid.flat_index(ends[marks])
        flat_owner[flat[inside]] = beam_owner[marks][inside]
        if track_ids is not None and np.any(track_moving):
            # A moving track frees what its own returns marked, and what a standing track's
            # returns marked where it overlaps that track's body: two people cannot overlap, so
            # they are one person who walked off (the tracker may have started a new track).
            r = np.full(len(track_xy), params.person_radius)
            if track_radius is not None:
                r = np.asarray(track_radius, float)[:, 0]
            gap = np.linalg.norm(track_xy[:, None, :] - moving_xy[None, :, :], axis=2)
            overlap = np.any(gap < r[:, None] + r[track_moving][None, :], axis=1)
            release = np.asarray(track_ids)[track_moving | overlap]
            freed = np.isin(flat_owner, release)
            new_log_odds.ravel()[freed] = np.minimum(new_log_odds.ravel()[freed], 0.0)
            flat_owner[freed] = -1
    if len(moving_xy):
        radii = np.full(len(track_xy), params.person_radius)
        if track_radius is not None:
            radii = np.asarray(track_radius, float)[:, 0]
        clear_footprints(new_log_odds, grid, moving_xy, radii[track_moving] - grid.resolution)
    keep = np.array(keep, np.int64)
    n = len(fits)
    centers = np.array([f.center for f in fits]).reshape(n, 2)
    free = seen_free(
        [pts[members[k]] for k in keep], log_odds, grid, params.free_log_odds, params.free_share
    )
    return ScanClassification(
        beam_class=beam_class,
        static_points=pts[is_static],
        centroids=centroids[keep].reshape(-1, 2),
        extents=extents[keep],
        counts=counts[keep],
        centers=centers,
        center_covs=np.array([f.cov for f in fits]).reshape(n, 2, 2),
        radii=np.array([f.radius_meas for f in fits], float),
        radius_vars=np.array([f.radius_meas_var for f in fits], float),
        dynamic=np.array(dynamic, bool),
        log_odds=new_log_odds,
        clustered=len(sub),
        owners=new_owners,
        seen_free=free,
    )
