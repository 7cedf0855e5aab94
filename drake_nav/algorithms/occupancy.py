"""The clusterer's static map: a bounded log-odds occupancy grid over the scenario's bounds.

Every beam clears the cells it crosses, static returns mark their cell, values clamp so cells can
always clear (:func:`update_log_odds`); the map explains returns on known structure
(:func:`explained_by_map`: background subtraction), says where the floor was seen free
(:func:`seen_free`), and frees the spot a person stood on once they walk off
(:func:`clear_footprints`, the owners of marked cells). Pure numpy.
"""

import dataclasses as dc

import numpy as np
from scipy import ndimage

from drake_nav.algorithms.grid import cell_index, grid_shape
from drake_nav.algorithms.grid import inside as grid_inside

__all__ = [
    "MapGrid",
    "clear_footprints",
    "explained_by_map",
    "free_person_cells",
    "seen_free",
    "update_log_odds",
    "vacated_tracks",
]


@dc.dataclass(frozen=True)
class MapGrid:
    """Geometry of the occupancy grid: rows are y, columns are x (as in StaticMap)."""

    origin: np.ndarray  # (2,) m, lower-left corner
    resolution: float  # m
    shape: tuple[int, int]  # (rows, cols)

    @classmethod
    def around(cls, bounds: list[float], margin: float, resolution: float) -> "MapGrid":
        """A grid covering ``bounds`` (x_min, y_min, x_max, y_max) plus ``margin`` (m)."""
        origin, shape = grid_shape(bounds, margin, resolution)
        return cls(origin, float(resolution), shape)

    def flat_index(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Flat cell indices of points and a mask of those inside the grid."""
        ij = cell_index(points, self.origin, self.resolution)
        return ij[:, 1] * self.shape[1] + ij[:, 0], grid_inside(ij, self.shape)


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
    points: list[np.ndarray],
    log_odds: np.ndarray,
    grid: MapGrid,
    level: float,
    share: float,
    min_returns: np.ndarray | None = None,
) -> np.ndarray:
    """(C,) bool: at least ``share`` of each cluster's returns fell on cells the map had seen
    free (log-odds at most ``-level``; cells off the grid count as unknown, 0).

    The evidence of motion: a person who walked somewhere stands where the beams went through
    a moment before, so the returns of their near side fall on floor seen free. A static
    surface's returns fall on cells no beam ever passed (beams stop at a surface), however its
    cluster grows and its fitted centre slides as the robot reveals it; range noise spills a
    minority of them into the free cell in front. (The fitted centre is no such cue: behind a
    thin pillar or a small block's corner lies floor the robot saw from elsewhere.)

    With ``min_returns`` ((C,) counts), a cluster with fewer returns than its count is never
    on floor seen free: a share of a handful of returns is no evidence.
    """
    out = np.zeros(len(points), bool)
    flat_lo = log_odds.ravel()
    for k, pts in enumerate(points):
        if len(pts) == 0 or (min_returns is not None and len(pts) < min_returns[k]):
            continue
        flat, inside = grid.flat_index(pts)
        values = np.where(inside, flat_lo[np.where(inside, flat, 0)], 0.0)
        out[k] = bool(np.mean(values <= -level) >= share)
    return out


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


def _update_map(ranges, angles, pose, sensor, marks, log_odds, grid, params):
    """Every beam clears the free space it crosses; the returns in ``marks`` mark their cell
    (also beyond ``clear_range``). Returns the new grid and every beam's end point."""
    th = pose[2] + np.asarray(angles, float)
    r = np.asarray(ranges, float)
    hit = np.isfinite(r) & (r > 0)
    if params.bounded_clearing:
        far = np.where(hit, np.minimum(r, params.clear_range), no_return_reach(r, params))
    else:
        far = np.where(hit, np.minimum(r, params.clear_range), params.clear_range)
    ends = sensor + far[:, None] * np.column_stack([np.cos(th), np.sin(th)])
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
    return new_log_odds, ends


def no_return_reach(ranges: np.ndarray, params) -> np.ndarray:
    """(M,) m: how far each beam without a return clears free space (``bounded_clearing``).

    A beam reading inf clears up to the nearest return among its ``clearing_window``
    neighbours on either side, one cell short, or ``clear_range`` where none of them returned
    either (open space); a NaN or zero reading, a faulty beam, clears nothing. Values for
    beams with a return are not used."""
    r = np.asarray(ranges, float)
    if len(r) == 0:
        return np.zeros(0)
    valid = np.where(np.isfinite(r) & (r > 0), r, np.inf)
    w = int(params.clearing_window)
    padded = np.pad(valid, w, constant_values=np.inf)
    nearest = np.lib.stride_tricks.sliding_window_view(padded, 2 * w + 1).min(axis=1)
    reach = np.where(
        np.isfinite(nearest),
        np.maximum(np.minimum(nearest, params.clear_range) - params.map_resolution, 0.0),
        params.clear_range,
    )
    return np.where(np.isposinf(r), reach, 0.0)


#: Distinct cells of one track's that the beams ending on its returns must cross for it to
#: count as vacated, and the stretch before each return they are looked for in (m).
VACATED_CELLS = 3
VACATED_REACH = 1.0


def vacated_tracks(
    cell_owners: np.ndarray,
    old_log_odds: np.ndarray,
    threshold: float,
    grid: "MapGrid",
    sensor: np.ndarray,
    ends: np.ndarray,
    beam_owner: np.ndarray,
) -> np.ndarray:
    """(V,) int: the ids of the tracks whose own returns this scan lie beyond their own marked
    cells: at least VACATED_CELLS distinct cells the track owns, occupied before the scan, that
    the beams ending on its returns (``beam_owner``, per beam the track its return is on, -1:
    none; ``ends`` (B, 2) m) cross from two cells to VACATED_REACH before their ends.

    The evidence of motion of a person walking straight away from the sensor, whose returns
    never fall on floor seen free (their near side steps where their own body hid the floor):
    the beams that reach their back now pass through where their back was. A static surface's
    returns are where they were: the beams ending on it do not cross its own marks.
    """
    sel = np.flatnonzero(beam_owner >= 0)
    if len(sel) == 0:
        return np.zeros(0, np.int64)
    res = grid.resolution
    back = np.arange(2.0 * res, VACATED_REACH, 0.5 * res)  # m before each end
    vec = ends[sel] - sensor
    length = np.linalg.norm(vec, axis=1)
    unit = vec / np.maximum(length, 1e-9)[:, None]
    pts = ends[sel][:, None, :] - unit[:, None, :] * back[None, :, None]  # (B, D, 2)
    flat, inside = grid.flat_index(pts.reshape(-1, 2))
    flat = np.where(inside, flat, 0)
    owner = np.repeat(beam_owner[sel], len(back))
    ok = (
        inside
        & (back[None, :] < length[:, None]).ravel()
        & (cell_owners.ravel()[flat] == owner)
        & (old_log_odds.ravel()[flat] > threshold)
    )
    if not ok.any():
        return np.zeros(0, np.int64)
    pairs = np.unique(np.column_stack([owner[ok], flat[ok]]), axis=0)
    ids, counts = np.unique(pairs[:, 0], return_counts=True)
    return ids[counts >= VACATED_CELLS].astype(np.int64)


def _update_owners(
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
):
    """Record which settled track's returns marked each cell, and free (in ``new_log_odds``,
    in place) what a moving track's own returns marked, and what a standing track's returns
    marked where a moving track overlaps its body: two people cannot overlap, so they are one
    person who walked off (the tracker may have started a new track)."""
    new_owners = cell_owners.copy()
    flat_owner = new_owners.ravel()
    flat, inside = grid.flat_index(ends[marks])
    flat_owner[flat[inside]] = beam_owner[marks][inside]
    if track_ids is not None and np.any(track_moving):
        moving_xy = track_xy[track_moving]
        r = np.full(len(track_xy), params.person_radius)
        if track_radius is not None:
            r = np.asarray(track_radius, float)[:, 0]
        gap = np.linalg.norm(track_xy[:, None, :] - moving_xy[None, :, :], axis=2)
        overlap = np.any(gap < r[:, None] + r[track_moving][None, :], axis=1)
        release = np.asarray(track_ids)[track_moving | overlap]
        freed = np.isin(flat_owner, release)
        new_log_odds.ravel()[freed] = np.minimum(new_log_odds.ravel()[freed], 0.0)
        flat_owner[freed] = -1
    return new_owners


def free_person_cells(
    occupied: np.ndarray, owners: np.ndarray | None, resolution: float, gap: float
) -> np.ndarray:
    """(H, W) bool: the occupied cells a standing person's returns marked (``owners`` >= 0),
    only for the people who stand free: no occupied cell that another source marked (a wall,
    a block) within ``gap`` m of any of their cells. A "person" against a wall or on a block's
    end is most often a piece of that structure the clusterer took for one, and it will not
    walk off. (The GVO asks the same of a track's scan points:
    :func:`drake_nav.algorithms.gvo_people.free_standing`.)"""
    if owners is None:
        return np.zeros(occupied.shape, bool)
    person = occupied & (owners >= 0)
    if not person.any():
        return person
    fixed = occupied & ~person
    if not fixed.any():
        return person
    owners = np.where(person, owners, -1)
    ids = np.unique(owners[person])
    # Per person, the distance (m) from its cells to the nearest fixed occupied cell, by a
    # distance transform over its cells' bounding box padded by more than gap (a fixed
    # cell farther out cannot be within gap: the same answer as over the whole map, at a
    # small part of its cost; this runs at every scan).
    pad = int(np.ceil(gap / resolution)) + 1
    h, w = person.shape
    slices = ndimage.find_objects(np.where(person, owners + 1, 0))
    attached = []
    for pid in ids:
        rows, cols = slices[pid]
        r0, r1 = max(rows.start - pad, 0), min(rows.stop + pad, h)
        c0, c1 = max(cols.start - pad, 0), min(cols.stop + pad, w)
        near = fixed[r0:r1, c0:c1]
        if not near.any():
            continue
        d = ndimage.distance_transform_edt(~near) * resolution
        if np.min(d[owners[r0:r1, c0:c1] == pid]) <= gap + 1e-9:
            attached.append(pid)
    return person & ~np.isin(owners, attached)
