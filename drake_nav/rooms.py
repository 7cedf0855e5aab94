"""Random cluttered rooms: scenario files drawn per seed, for benchmarks on rooms never seen.

``random_room(seed)`` draws a walled room with blocks (random size and yaw) and pillars, a
robot start near one side and a goal near the other that a robot can reach (checked on a grid
with the obstacles grown by the robot's radius and a margin), and 1-5 walkers, each on a route
of 2-4 waypoints through free space (every leg clear of the obstacles by the person's radius
and a margin), at a walking speed and start time of its own. It returns the scenario as YAML
text (``write_room`` writes it to a file), so a room is a file like any other: checked by the
loader, copied into each episode's directory, resumable in a bench.

The draws are from ``numpy.random.default_rng(seed)`` alone: the same seed gives the same room.
"""

import dataclasses as dc
from pathlib import Path

import numpy as np

__all__ = ["RoomSpec", "random_room", "write_room"]


@dc.dataclass(frozen=True)
class RoomSpec:
    """The distribution rooms are drawn from (ranges are inclusive)."""

    size: tuple[float, float] = (10.0, 10.0)  # m, x and y extent
    blocks: tuple[int, int] = (6, 15)  # how many boxes
    block_side: tuple[float, float] = (0.3, 1.2)  # m, each side of a box
    pillars: tuple[int, int] = (0, 8)  # how many cylinders
    pillar_radius: tuple[float, float] = (0.1, 0.3)  # m
    walkers: tuple[int, int] = (1, 5)
    walker_speed: tuple[float, float] = (0.5, 1.3)  # m/s
    walker_start: tuple[float, float] = (0.0, 6.0)  # s, when each starts walking
    person_radius: float = 0.25  # m
    robot_radius: float = 0.177  # m, for the reachability check (Kobuki)
    margin: float = 0.25  # m, beyond the robot's radius, for reachability and the start/goal
    time_limit: float = 60.0  # s

    def __post_init__(self) -> None:
        for name in ("blocks", "block_side", "pillars", "pillar_radius", "walkers"):
            lo, hi = getattr(self, name)
            if not 0 <= lo <= hi:
                raise ValueError(f"RoomSpec.{name} = {(lo, hi)!r}: must be 0 <= low <= high")
        for name in ("walker_speed", "walker_start"):
            lo, hi = getattr(self, name)
            if not 0 <= lo <= hi:
                raise ValueError(f"RoomSpec.{name} = {(lo, hi)!r}: must be 0 <= low <= high")
        if min(self.size) < 4.0:
            raise ValueError(f"RoomSpec.size = {self.size!r}: each side must be >= 4 m")
        if self.walkers[0] < 1 or self.block_side[0] <= 0 or self.pillar_radius[0] <= 0:
            raise ValueError("RoomSpec: walkers >= 1, block sides and pillar radii > 0")


def _occupancy(boxes, cylinders, size, res) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(occupied grid (H, W) bool, cell-centre xs (W,), ys (H,)) of the room, walls included."""
    xs = np.arange(res / 2, size[0], res)
    ys = np.arange(res / 2, size[1], res)
    X, Y = np.meshgrid(xs, ys)
    occ = np.zeros(X.shape, bool)
    for (cx, cy), (sx, sy), yaw in boxes:
        c, s = np.cos(yaw), np.sin(yaw)
        lx = c * (X - cx) + s * (Y - cy)
        ly = -s * (X - cx) + c * (Y - cy)
        occ |= (np.abs(lx) <= sx / 2) & (np.abs(ly) <= sy / 2)
    for (cx, cy), r in cylinders:
        occ |= (X - cx) ** 2 + (Y - cy) ** 2 <= r**2
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True  # the walls
    return occ, xs, ys


def _clearance(occ: np.ndarray, res: float) -> np.ndarray:
    """Distance (m) from each cell to the nearest occupied one."""
    from scipy.ndimage import distance_transform_edt

    return distance_transform_edt(~occ) * res


def _cell(p, res, shape) -> tuple[int, int]:
    i = min(max(int(p[1] / res), 0), shape[0] - 1)
    j = min(max(int(p[0] / res), 0), shape[1] - 1)
    return i, j


def _free_point(rng, clear, res, size, need, x_range=None, tries=400):
    lo_x, hi_x = x_range if x_range is not None else (0.0, size[0])
    for _ in range(tries):
        p = np.array([rng.uniform(lo_x, hi_x), rng.uniform(0.0, size[1])])
        if clear[_cell(p, res, clear.shape)] >= need:
            return p
    return None


def _leg_clear(a, b, clear, res, need) -> bool:
    n = max(int(np.linalg.norm(b - a) / (res / 2)), 2)
    for u in np.linspace(0.0, 1.0, n):
        if clear[_cell(a + u * (b - a), res, clear.shape)] < need:
            return False
    return True


def random_room(seed: int, spec: RoomSpec = RoomSpec(), name: str | None = None) -> str:
    """A random cluttered room as scenario YAML (see the module docstring).

    Raises:
        ValueError: no room with a reachable goal after 200 draws (a spec too crowded).
    """
    from scipy.ndimage import label

    rng = np.random.default_rng(seed)
    size = spec.size
    res = 0.05
    robot_need = spec.robot_radius + spec.margin
    for _attempt in range(200):
        boxes = []
        for _ in range(rng.integers(spec.blocks[0], spec.blocks[1] + 1)):
            side = rng.uniform(*spec.block_side, size=2)
            centre = rng.uniform([0.5, 0.5], [size[0] - 0.5, size[1] - 0.5])
            boxes.append((tuple(centre), tuple(side), float(rng.uniform(0, np.pi))))
        cylinders = []
        for _ in range(rng.integers(spec.pillars[0], spec.pillars[1] + 1)):
            centre = rng.uniform([0.5, 0.5], [size[0] - 0.5, size[1] - 0.5])
            cylinders.append((tuple(centre), float(rng.uniform(*spec.pillar_radius))))
        occ, _xs, _ys = _occupancy(boxes, cylinders, size, res)
        clear = _clearance(occ, res)
        start = _free_point(rng, clear, res, size, robot_need + 0.2, (0.6, 0.2 * size[0]))
        goal = _free_point(rng, clear, res, size, robot_need + 0.2, (0.8 * size[0], size[0] - 0.6))
        if start is None or goal is None:
            continue
        parts, _n = label(clear >= robot_need)
        a, b = parts[_cell(start, res, occ.shape)], parts[_cell(goal, res, occ.shape)]
        if a == 0 or a != b:
            continue
        walkers = []
        person_need = spec.person_radius + 0.1
        for _ in range(rng.integers(spec.walkers[0], spec.walkers[1] + 1)):
            for _try in range(100):
                n_way = int(rng.integers(2, 5))
                pts = [_free_point(rng, clear, res, size, person_need + 0.1)]
                while pts[-1] is not None and len(pts) < n_way:
                    q = _free_point(rng, clear, res, size, person_need + 0.1)
                    if q is None or np.linalg.norm(q - pts[-1]) < 2.0:
                        continue
                    if not _leg_clear(pts[-1], q, clear, res, person_need):
                        pts.append(None)
                        break
                    pts.append(q)
                if any(p is None for p in pts) or np.linalg.norm(pts[0] - start) < 1.5:
                    continue
                walkers.append(
                    (
                        pts,
                        float(rng.uniform(*spec.walker_speed)),
                        float(rng.uniform(*spec.walker_start)),
                    )
                )
                break
        if not walkers:
            continue
        return _yaml(name or f"room_{seed}", spec, size, boxes, cylinders, start, goal, walkers)
    raise ValueError(f"random_room(seed={seed}): no room with a reachable goal in 200 draws")


def _yaml(name, spec, size, boxes, cylinders, start, goal, walkers) -> str:
    yaw = float(np.arctan2(goal[1] - start[1], goal[0] - start[0]))
    lines = [
        f"# A random cluttered room (drake_nav.rooms.random_room), {len(boxes)} blocks, "
        f"{len(cylinders)} pillars, {len(walkers)} walkers.",
        f"name: {name}",
        f"time_limit: {spec.time_limit:g}",
        "world:",
        f"  bounds: [0.0, 0.0, {size[0]:g}, {size[1]:g}]",
        "  boxes:",
    ]
    lines += [
        f"    - {{center: [{c[0]:.3f}, {c[1]:.3f}], size: [{s[0]:.3f}, {s[1]:.3f}], yaw: {y:.4f}}}"
        for c, s, y in boxes
    ]
    lines.append("  cylinders:" if cylinders else "  cylinders: []")
    lines += [f"    - {{center: [{c[0]:.3f}, {c[1]:.3f}], radius: {r:.3f}}}" for c, r in cylinders]
    lines += [
        "robot:",
        f"  start: [{start[0]:.3f}, {start[1]:.3f}, {yaw:.4f}]",
        f"  goal: [{goal[0]:.3f}, {goal[1]:.3f}]",
        "pedestrians:",
    ]
    for pts, speed, t0 in walkers:
        way = ", ".join(f"[{p[0]:.3f}, {p[1]:.3f}]" for p in pts)
        lines.append(
            f"  - {{waypoints: [{way}], speed: {speed:.3f}, start_time: {t0:.2f}, "
            f"radius: {spec.person_radius:g}}}"
        )
    return "\n".join(lines) + "\n"


def write_room(path: "str | Path", seed: int, spec: RoomSpec = RoomSpec()) -> Path:
    """Write ``random_room(seed, spec)`` to ``path`` (named after the file's stem)."""
    path = Path(path)
    path.write_text(random_room(seed, spec, name=path.stem), encoding="utf-8")
    return path
