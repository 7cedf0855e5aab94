"""Scan clustering and the static map (paper Sec. III-A and Algorithm 3, line 2). Pure numpy.

One scan is processed in these steps (each a function, driven by :func:`process_scan`; the
map lives in :mod:`occupancy`, the circle fit in :mod:`circle_fit`):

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

from drake_nav.algorithms.circle_fit import _centre_guess, fit_circles
from drake_nav.algorithms.occupancy import (
    MapGrid,
    _update_map,
    _update_owners,
    clear_footprints,
    explained_by_map,
    seen_free,
    vacated_tracks,
)

__all__ = [
    "DYNAMIC",
    "NO_RETURN",
    "STATIC",
    "ScanClassification",
    "add_pose_uncertainty",
    "arc_is_convex",
    "beam_spacing",
    "cluster_stats",
    "dbscan_labels",
    "extends_mapped_surface",
    "person_beams",
    "process_scan",
    "scan_points_world",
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
        vacated: (V,) int, the tracks whose marked cells this scan's beams crossed
            (:func:`~drake_nav.algorithms.occupancy.vacated_tracks`; empty without owners).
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
    vacated: np.ndarray = dc.field(default_factory=lambda: np.zeros(0, np.int64))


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


def beam_spacing(angles: np.ndarray) -> float:
    """rad, the scan's angular step (the median between neighbouring beams; pi for fewer than
    two beams)."""
    a = np.asarray(angles, float)
    if len(a) < 2:
        return float(np.pi)
    return float(max(np.median(np.abs(np.diff(a))), 1e-9))


def person_beams(distance: np.ndarray, radius: float, spacing: float) -> np.ndarray:
    """How many beams, ``spacing`` rad apart, a cylinder of ``radius`` m at ``distance`` m
    (from the sensor to the returns' mean) subtends: 2 asin(r / d) / spacing (pi / spacing
    where the sensor is inside it)."""
    d = np.asarray(distance, float)
    ratio = np.clip(radius / np.maximum(d, 1e-9), 0.0, 1.0)
    return 2.0 * np.arcsin(ratio) / spacing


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

    Evidence of motion, per candidate: on floor seen free (:func:`seen_free`), and the tracks
    whose returns lie beyond their own marks (:func:`vacated_tracks`); with
    ``free_min_view``, only from candidates whose returns cover that share of the beams a
    person subtends at their range (:func:`person_beams`).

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
    if track_claim is None:
        track_claim = np.full(len(track_xy), params.person_radius + params.claim_margin)
    on_map = explained_by_map(pts, log_odds, grid, params.log_odds_explained)
    claimed, labels = _gate_to_tracks(pts, on_map, track_xy, track_radius, track_claim, params)
    explained = on_map & ~claimed
    to_cluster = ~explained & ~claimed & (dist <= params.cluster_range)
    sub = np.flatnonzero(to_cluster)
    free_labels = dbscan_labels(pts[sub], params.eps, params.min_samples)
    labels[sub] = np.where(free_labels >= 0, free_labels + len(track_xy), -1)
    centroids, extents, counts, members = cluster_stats(pts, labels)
    keep, owners, knowns, starts = _person_candidates(
        pts,
        members,
        extents,
        claimed,
        explained,
        sensor,
        track_xy,
        track_radius,
        params,
        noise_std,
    )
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
    dynamic, point_dynamic, point_unmarked, point_owner = _point_classes(
        len(pts), members, keep, owners, track_moving, track_settled, track_ids
    )
    _take_loose_returns(pts, to_cluster, labels, point_dynamic, moving_xy, params)
    is_static = ~point_dynamic
    beam_class[idx] = np.where(is_static, STATIC, DYNAMIC)
    marks = np.zeros(m, bool)
    marks[idx] = is_static & ~point_unmarked
    new_log_odds, ends = _update_map(ranges, angles, pose, sensor, marks, log_odds, grid, params)
    new_owners = None
    vacated = np.zeros(0, np.int64)
    if cell_owners is not None:
        beam_owner = np.full(len(marks), -1, np.int64)
        beam_owner[idx] = point_owner
        vacated = vacated_tracks(
            cell_owners, log_odds, params.log_odds_occupied, grid, sensor, ends, beam_owner
        )
        new_owners = _update_owners(
            cell_owners,
            new_log_odds,
            grid,
            beam_owner,
            ends,
            marks,
            track_xy,
            track_moving,
            track_radius,
            track_ids,
            params,
        )
    if len(moving_xy):
        radii = np.full(len(track_xy), params.person_radius)
        if track_radius is not None:
            radii = np.asarray(track_radius, float)[:, 0]
        clear_footprints(new_log_odds, grid, moving_xy, radii[track_moving] - grid.resolution)
    keep = np.array(keep, np.int64)
    n = len(fits)
    centers = np.array([f.center for f in fits]).reshape(n, 2)
    kept_points = [pts[members[k]] for k in keep]
    min_returns = None
    if params.free_min_view is not None:
        ranges_to = np.array([np.linalg.norm(p.mean(axis=0) - sensor) for p in kept_points])
        min_returns = params.free_min_view * person_beams(
            ranges_to, params.person_radius, beam_spacing(angles)
        )
    free = seen_free(
        kept_points, log_odds, grid, params.free_log_odds, params.free_share, min_returns
    )
    if min_returns is not None and len(vacated) and track_ids is not None:
        enough = {
            int(track_ids[o])
            for o, p, need in zip(owners, kept_points, min_returns, strict=True)
            if o >= 0 and len(p) >= need
        }
        vacated = vacated[np.isin(vacated, list(enough))]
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
        vacated=vacated,
    )


def _gate_to_tracks(pts, on_map, track_xy, track_radius, track_claim, params):
    """Gated clustering: returns on a tracked person are that track's cluster without DBSCAN.

    Unexplained returns within the track's claim radius (person radius + margin, wider while
    it coasts); mapped ones only within its radius + 5 cm (a person who stood still and was
    mapped keeps its track and is followed the moment it walks off, without taking in a wall
    beside it). Returns (claimed (N,) bool, labels (N,) the track index or -1).
    """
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
    return claimed, labels


def _person_candidates(
    pts, members, extents, claimed, explained, sensor, track_xy, track_radius, params, noise_std
):
    """The person-sized clusters that stand out from the map and bulge like a person, each
    with the track it belongs to (-1: none), that track's radius estimate and its position
    (the circle fit's start)."""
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
    return keep, owners, knowns, starts


def _point_classes(n, members, keep, owners, track_moving, track_settled, track_ids):
    """Per candidate whether it is dynamic (its track moves), and per return: dynamic, static
    but not marking the map (a person not settled), and the settled track it is on."""
    point_dynamic = np.zeros(n, bool)
    point_unmarked = np.zeros(n, bool)  # static but not (yet) marking the map
    point_owner = np.full(n, -1, np.int64)  # the settled track a marking return is on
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
    return dynamic, point_dynamic, point_unmarked, point_owner


def _take_loose_returns(pts, to_cluster, labels, point_dynamic, moving_xy, params) -> None:
    """Unexplained returns near a moving track that no person cluster took are the person's
    loose returns (within a person's radius of the predicted centre, plus a margin): dynamic
    (``point_dynamic`` is set in place)."""
    loose = to_cluster & ~point_dynamic & (labels < 0)
    if np.any(loose) and len(moving_xy):
        d = np.min(np.linalg.norm(pts[loose, None, :] - moving_xy[None], axis=2), axis=1)
        near = np.flatnonzero(loose)[d <= params.person_radius + 0.15]
        point_dynamic[near] = True
