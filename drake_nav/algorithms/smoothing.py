"""Algorithm 1's last step, "generate trace points by spline interpolation": the tree's path
shortcut under the same clearance and turn checks, then a smoothing spline that keeps the
clearance and the curvature bound (:func:`smooth_path`), with straight lines and circular
fillets where none fits (:func:`fillet_path`); resampled with heading, curvature and arc length.
"""

import itertools

import numpy as np
from scipy import interpolate

from drake_nav.algorithms.clearance import ClearanceMap
from drake_nav.algorithms.kinematics import wrap_angle

__all__ = [
    "END_TOLERANCE",
    "END_WEIGHT",
    "FILLET_MERGE",
    "SMOOTHING_ROOM",
    "fillet_path",
    "shortcut_path",
    "smooth_path",
]


def _min_clearance(path: np.ndarray, cmap: ClearanceMap, ends) -> float:
    """m, the smallest clearance along a polyline (every 5 cm) beyond 0.5 m of its ends
    (near start and goal the thresholds relax: the robot may be parked close to a wall)."""
    path = np.asarray(path, float)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    inner = np.arange(0.5, s[-1] - 0.5, 0.05)
    if len(inner) == 0:
        return np.inf
    pts = np.column_stack([np.interp(inner, s, path[:, 0]), np.interp(inner, s, path[:, 1])])
    return float(np.min(cmap.clearance(pts)))


def _length(path: np.ndarray) -> float:
    return float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))


def shortcut_path(
    raw: np.ndarray,
    yaw: float | None,
    cmap: ClearanceMap,
    dis_th: float,
    angle_th: float,
    end_threshold: tuple[float, float] | None = None,
    strict: bool = False,
) -> np.ndarray | None:
    """Greedy shortcutting of the tree's path under the same checks.

    From each kept node, jump to the farthest later node whose segment keeps the clearance and
    whose turns (into the segment, and out of it toward the next node) stay under angle_th; the
    first turn is against the robot's yaw (None: free, the robot turns in place first). The
    tree's few hundred nodes leave a zigzag that
    this straightens before the spline (beyond the paper, which smooths the tree's path).

    A tree's path passes the checks already, so the next node is always a way on. With
    ``strict`` (a path from elsewhere, e.g. :func:`grid_routes`) that step is checked too, and
    None is returned where no later node passes.
    """
    pts = np.asarray(raw, float)
    if len(pts) <= 2:
        return pts
    th_start, th_goal = end_threshold or (dis_th, dis_th)
    out = [pts[0]]
    i, heading = 0, yaw
    last = len(pts) - 1
    step = np.diff(pts, axis=0)
    step_angle = np.arctan2(step[:, 1], step[:, 0])  # raw node j -> j + 1

    def farthest(i: int, heading: float | None, among: np.ndarray) -> int:
        """The farthest of the later nodes ``among`` (descending) that passes, or -1: in
        batches of growing size (a long route's farthest visible node is rarely among the
        nearest), turns first, then segments."""
        size = 32
        while len(among):
            js, among = among[:size], among[size:]
            size *= 4
            v = pts[js] - pts[i]
            ang = np.arctan2(v[:, 1], v[:, 0])
            ok = np.ones(len(js), bool)
            if heading is not None:
                ok &= np.abs(wrap_angle(ang - heading)) < angle_th
            inner = js < last
            ok[inner] &= np.abs(wrap_angle(step_angle[js[inner]] - ang[inner])) < angle_th
            cand = np.flatnonzero(ok)
            if len(cand) == 0:
                continue
            thr = np.where(js[cand] == last, th_goal, dis_th)
            if i == 0:
                thr = np.full(len(cand), th_start)
            free = cmap.segments_free(np.repeat(pts[i][None], len(cand), 0), pts[js[cand]], thr)
            if free.any():
                return int(js[cand[np.argmax(free)]])
        return -1

    while i < last:
        chosen = farthest(i, heading, np.arange(last, i if strict else i + 1, -1))
        if chosen < 0 and not strict:
            chosen = i + 1
        if chosen < 0:
            return None
        v = pts[chosen] - pts[i]
        heading = float(np.arctan2(v[1], v[0]))
        out.append(pts[chosen])
        i = chosen
    return np.array(out)


def fillet_path(
    pts: np.ndarray, radius: float, spacing: float, merge: float | None = None
) -> dict | None:
    """The polyline with each corner replaced by a circular arc of ``radius`` (a fillet).

    Curvature is 0 on the straights and 1 / radius on the arcs, so the curvature bound holds
    by construction; the arc cuts inside each corner by ``radius (1 / cos(turn / 2) - 1)``.
    Nodes closer than ``merge`` (m; default a fillet's reach at a 60 degree turn, x 1.25) to
    the last kept one are dropped first (the tree's steered nodes can be very close; dropping
    one moves the path off it). Returns None when a fillet does not fit between its
    neighbours.
    """
    p = np.asarray(pts, float)
    if merge is None:
        merge = 2.5 * radius * np.tan(np.pi / 6)
    merged = [p[0]]
    for q in p[1:-1]:
        if np.linalg.norm(q - merged[-1]) >= merge:
            merged.append(q)
    merged.append(p[-1])
    p = np.array(merged)
    keep = np.concatenate([[True], np.linalg.norm(np.diff(p, axis=0), axis=1) > 1e-6])
    p = p[keep]
    if len(p) < 2:
        return None
    pieces = []  # (kind, data): ("line", (a, b)) or ("arc", (centre, r, a0, a1))
    cursor = p[0]
    for i in range(1, len(p) - 1):
        d_in, d_out = p[i] - p[i - 1], p[i + 1] - p[i]
        u_in, u_out = d_in / np.linalg.norm(d_in), d_out / np.linalg.norm(d_out)
        turn = float(wrap_angle(np.arctan2(u_out[1], u_out[0]) - np.arctan2(u_in[1], u_in[0])))
        if abs(turn) < 1e-6:
            continue
        tangent = radius * np.tan(abs(turn) / 2)
        if (
            tangent > np.linalg.norm(p[i] - cursor) + 1e-9
            or tangent > 0.5 * np.linalg.norm(d_out) + 1e-9
        ):
            return None
        t_in, t_out = p[i] - u_in * tangent, p[i] + u_out * tangent
        normal = np.array([-u_in[1], u_in[0]]) * np.sign(turn)
        centre = t_in + normal * radius
        a0 = np.arctan2(*(t_in - centre)[::-1])
        pieces.append(("line", (cursor, t_in)))
        pieces.append(("arc", (centre, radius, a0, turn)))
        cursor = t_out
    pieces.append(("line", (cursor, p[-1])))
    xs, ys, th, kappa = [], [], [], []
    for kind, data in pieces:
        if kind == "line":
            a, b = data
            n = max(int(np.ceil(np.linalg.norm(b - a) / 0.005)), 1)
            t = np.linspace(0, 1, n, endpoint=False)
            xs.append(a[0] + (b[0] - a[0]) * t)
            ys.append(a[1] + (b[1] - a[1]) * t)
            th.append(np.full(n, np.arctan2(b[1] - a[1], b[0] - a[0])))
            kappa.append(np.zeros(n))
        else:
            c, r, a0, turn = data
            n = max(int(np.ceil(abs(turn) * r / 0.005)), 2)
            ang = a0 + turn * np.linspace(0, 1, n, endpoint=False)
            xs.append(c[0] + r * np.cos(ang))
            ys.append(c[1] + r * np.sin(ang))
            th.append(ang + np.sign(turn) * np.pi / 2)
            kappa.append(np.full(n, np.sign(turn) / r))
    x = np.concatenate([*xs, [p[-1, 0]]])
    y = np.concatenate([*ys, [p[-1, 1]]])
    theta = np.concatenate([*th, [th[-1][-1]]])
    curv = np.concatenate([*kappa, [0.0]])
    s_dense = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    n = max(int(np.ceil(s_dense[-1] / spacing)), 1)
    s = np.linspace(0.0, s_dense[-1], n + 1)
    idx = np.clip(np.searchsorted(s_dense, s), 0, len(x) - 1)
    return dict(
        x=np.interp(s, s_dense, x),
        y=np.interp(s, s_dense, y),
        theta=np.unwrap(theta)[idx] if len(theta) else theta,
        curvature=curv[idx],
        s=s,
    )


#: m, nodes closer than this are merged before the first fillet tried.
FILLET_MERGE = 0.02

#: m of extra clearance the shortcut path keeps, so that smoothing can round its corners.
SMOOTHING_ROOM = 0.05

#: A smoothing spline's start and goal weigh this many times the points between.
END_WEIGHT = 100.0

#: m, the farthest a smoothing spline's ends may lie from the start and goal.
END_TOLERANCE = 0.005


def _resample(tck, length_hint: float, spacing: float, u_max: float = 1.0):
    """Dense evaluation of a spline, then resampling at fixed arc-length spacing."""
    n_dense = max(int(np.ceil(length_hint / 0.005)), 50)
    u = np.linspace(0.0, u_max, n_dense)
    x, y = interpolate.splev(u, tck)
    seg = np.hypot(np.diff(x), np.diff(y))
    s_dense = np.concatenate([[0.0], np.cumsum(seg)])
    total = s_dense[-1]
    n = max(int(np.ceil(total / spacing)), 1)
    s = np.linspace(0.0, total, n + 1)
    uu = np.interp(s, s_dense, u)
    x, y = interpolate.splev(uu, tck)
    dx, dy = interpolate.splev(uu, tck, der=1)
    ddx, ddy = interpolate.splev(uu, tck, der=2)
    speed = np.maximum(np.hypot(dx, dy), 1e-12)
    curvature = (dx * ddy - dy * ddx) / speed**3
    theta = np.arctan2(dy, dx)
    return dict(x=np.asarray(x), y=np.asarray(y), theta=theta, curvature=curvature, s=s)


def smooth_path(
    raw: np.ndarray,
    cmap: ClearanceMap,
    dis_th: float,
    kappa_max: float,
    spacing: float,
    end_threshold: tuple[float, float] | None = None,
) -> dict | None:
    """A smoothing spline through the raw path that keeps clearance and curvature.

    Tries ``scipy.interpolate.splprep`` with decreasing smoothing (from a fit that may stray
    a few centimetres from the raw path down to one through every node); the first spline whose
    samples (every 1 cm) keep clearance > dis_th (end_threshold near the ends) and
    |curvature| <= kappa_max wins. Returns x, y, theta, curvature, s at ``spacing``, or None.
    """
    pts = np.asarray(raw, float)
    keep = np.concatenate([[True], np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-6])
    pts = pts[keep]
    if len(pts) < 2:
        return None
    length = float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))
    if len(pts) == 2:
        n = max(int(np.ceil(length / spacing)), 1)
        t = np.linspace(0, 1, n + 1)
        xy = pts[0] + (pts[1] - pts[0]) * t[:, None]
        ang = np.arctan2(*(pts[1] - pts[0])[::-1])
        out = dict(
            x=xy[:, 0],
            y=xy[:, 1],
            theta=np.full(n + 1, ang),
            curvature=np.zeros(n + 1),
            s=t * length,
        )
        return out if _path_ok(out, cmap, dis_th, kappa_max, end_threshold) else None
    # Densify long edges so the spline cannot bulge between far-apart nodes.
    dense = [pts[0]]
    for p, q in itertools.pairwise(pts):
        m = max(int(np.ceil(np.linalg.norm(q - p) / 0.2)), 1)
        dense.extend(p + (q - p) * (i / m) for i in range(1, m + 1))
    dense = np.array(dense)
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(dense, axis=0), axis=1))])
    u = chord / chord[-1]
    k = min(3, len(dense) - 1)
    # The ends weigh END_WEIGHT times the other points: a smoothing fit may stray from the
    # raw path in between, not at the start and goal (a fit that does is not used).
    weights = np.ones(len(dense))
    weights[[0, -1]] = END_WEIGHT
    for tol in (0.08, 0.05, 0.03, 0.015, 0.0):  # m, RMS deviation allowed from the raw path
        try:
            tck, _ = interpolate.splprep(
                [dense[:, 0], dense[:, 1]], w=weights, u=u, k=k, s=len(dense) * tol**2
            )
        except (ValueError, TypeError):
            continue
        ends = np.column_stack(interpolate.splev([0.0, 1.0], tck))
        if np.max(np.linalg.norm(ends - pts[[0, -1]], axis=1)) > END_TOLERANCE:
            continue
        # Checked every 1 cm first (most fits fail), then resampled at the output spacing.
        if not _path_ok(_resample(tck, length, 0.01), cmap, dis_th, kappa_max, end_threshold):
            continue
        out = _resample(tck, length, spacing)
        # Pin the ends exactly on start and goal (they are within END_TOLERANCE).
        out["x"][0], out["y"][0] = pts[0]
        out["x"][-1], out["y"][-1] = pts[-1]
        if _path_ok(out, cmap, dis_th, kappa_max, end_threshold):
            return out
    return None


def _path_ok(path, cmap, dis_th, kappa_max, end_threshold) -> bool:
    if np.max(np.abs(path["curvature"])) > kappa_max:
        return False
    xy = np.column_stack([path["x"], path["y"]])
    s = path["s"]
    th = np.full(len(xy), dis_th)
    if end_threshold is not None:
        # Near start and goal the threshold relaxes to what those points have.
        total = s[-1]
        th = np.where(s < 0.5, np.minimum(th, end_threshold[0]), th)
        th = np.where(s > total - 0.5, np.minimum(th, end_threshold[1]), th)
    return bool(np.all(cmap.clearance(xy) > th))
