"""The RRT* tree of the paper's Algorithm 1 and its growth, in plain Python scalars.

One sample at a time, as RRT* is written (Karaman & Frazzoli 2011; the paper's loop):

1. :meth:`Tree.nearest` — the node nearest the sample (a bucket grid of cell ``max_edge``,
   numpy over every node only when no node lies in the sample's 3 x 3 block of buckets); or,
   beyond the paper (``reachable_nearest``), :meth:`Tree.nearest_reachable` — the nearest
   node from which the sample lies within STEER_TURN of the turn limit of its heading;
2. :func:`steer` — "adjust A to ensure that A is close to at least one node": within
   ``max_edge`` of that node (and, beyond the paper, ``steer_turn``: where no node can reach
   the sample, turned to within STEER_TURN of the turn limit of its nearest node's heading);
3. :meth:`Tree.near` — the nodes within ``max_edge`` of A (its 3 x 3 buckets);
4. :func:`_choose_parent` — the near node B of least cost through which the edge B -> A keeps
   clearance > dis_th and turns less than angle_th from B's own edge (C -> B);
5. :func:`_rewire` — A becomes the parent of near nodes it shortens, with the same checks for
   the new edge and for the rewired node's children ("curvature check and collision check
   during rewiring").

Each step works on Python floats: the per-sample work is a few dozen scalar operations, where
numpy's per-call overhead on arrays of a few nodes would cost more than the arithmetic.
Edge clearance comes from :class:`ScalarClearance`, which reads the same cells as
:meth:`ClearanceMap.clearance` and samples a segment no less densely than
:meth:`ClearanceMap.segments_free` near obstacles, in longer steps where the map proves the
points between free (the lookup is 1-Lipschitz up to one cell diagonal).

Budgets are node counts and sample counts, never seconds: a seed fixes the tree.
"""

import math

import numpy as np

__all__ = [
    "HALF_DIAGONAL",
    "STALL_ATTEMPTS",
    "STEER_TURN",
    "ScalarClearance",
    "Tree",
    "connect_goal",
    "grow",
    "steer",
]

#: Fraction of the turn limit a steered node may turn from its nearest node's heading.
STEER_TURN = 0.9

#: Samples in a row that add no node before a tree's growth ends (at least; see :func:`grow`).
STALL_ATTEMPTS = 2000

_TWO_PI = 2.0 * math.pi

#: Half a square cell's diagonal, in cells (rounded up): the farthest a point is from its
#: cell's centre.
HALF_DIAGONAL = 0.70711

#: Nodes nearest a sample checked one by one before every node is (Tree.nearest_reachable).
_FEW = 8

#: Up to this many nodes, Tree.nearest_reachable ranks every node in plain Python.
_SCAN = 512

#: Below this many nodes Tree.nearest_reachable scans them all without the buckets.
_RINGS_FROM = 24

#: Bucket keys are row x _STRIDE + column; the offsets of a bucket's 3 x 3 block, and of the
#: ring of 16 round that block.
_STRIDE = 1 << 20
_BLOCK3 = tuple(di * _STRIDE + dj for di in (-1, 0, 1) for dj in (-1, 0, 1))
_RING5 = tuple(
    di * _STRIDE + dj for di in range(-2, 3) for dj in range(-2, 3) if max(abs(di), abs(dj)) == 2
)


def _turn(heading_in: float, heading_out: float) -> float:
    """|heading_out - heading_in| wrapped to [0, pi]."""
    return abs((heading_out - heading_in + math.pi) % _TWO_PI - math.pi)


class ScalarClearance:
    """Clearance lookups of a :class:`~drake_nav.algorithms.rrt_star.ClearanceMap` one point
    at a time, from a Python list of its padded cells (no numpy call per lookup).

    ``at(x, y)`` equals ``cmap.clearance_at(x, y)``. The lookup is 1-Lipschitz up to
    ``lip`` (one cell diagonal: two points are each within half a diagonal of their cells'
    centres, and the distance at the centres is 1-Lipschitz), so a point with clearance c
    proves every point within c - th - lip of it clears th on the map too.
    """

    def __init__(self, cmap) -> None:
        padded = cmap._padded  # max(distance - slack, 0) with a zero border
        self._rows = cmap._rows
        self._ox, self._oy = (float(c) for c in cmap.origin)
        self._inv = 1.0 / float(cmap.resolution)
        self._jmax = padded.shape[1] - 1
        self._imax = padded.shape[0] - 1
        self.lip = 2.0 * HALF_DIAGONAL * float(cmap.resolution)
        self.step = 0.5 * float(cmap.resolution)  # the smallest step: segments_free's spacing

    def at(self, x: float, y: float) -> float:
        # int() truncates toward zero: below the grid it gives 0 or less, the zero border
        # after the clamp, as floor would.
        j = int((x - self._ox) * self._inv + 1.0)
        i = int((y - self._oy) * self._inv + 1.0)
        j = 0 if j < 0 else (self._jmax if j > self._jmax else j)
        i = 0 if i < 0 else (self._imax if i > self._imax else i)
        return self._rows[i][j]

    def segment_free(
        self, ax: float, ay: float, bx: float, by: float, th: float, ca: float | None = None
    ) -> bool:
        """Whether a -> b clears th (m): samples from a, each at most ``step`` (half a cell)
        from the next where the map proves nothing more, whose clearance must exceed th.

        After a sample with clearance c the next is max(c - th - lip, step) further on (the
        map proves the points between clear th), the last at b. As
        :meth:`ClearanceMap.segments_free`, a free segment's true clearance exceeds th less
        a quarter cell (a point is within step / 2 of a sample). ``ca``: a's clearance where
        known.
        """
        dx, dy = bx - ax, by - ay
        length = math.hypot(dx, dy)
        c = self.at(ax, ay) if ca is None else ca
        if c <= th:
            return False
        if length <= 0.0:
            return True
        ux, uy = dx / length, dy / length
        lip, step, at = self.lip, self.step, self.at
        t = 0.0
        while True:
            jump = c - th - lip
            t += jump if jump > step else step
            if t >= length:
                return at(bx, by) > th
            c = at(ax + ux * t, ay + uy * t)
            if c <= th:
                return False


class Tree:
    """An RRT* tree: node positions, parents, costs (path length from the root), the heading
    of each node's incoming edge (the root's: the robot's yaw) and each node's clearance.

    The growth works on Python lists; ``nodes``, ``parent``, ``cost`` and ``heading`` are numpy
    copies for plots and tests. ``goal`` is the index of the goal node (-1: not joined).
    """

    def __init__(self, start, yaw: float, clearance: float, cell: float, capacity: int = 64):
        x, y = float(start[0]), float(start[1])
        self.xs, self.ys = [x], [y]
        self.par = [-1]
        self.cst = [0.0]
        self.hdg = [float(yaw)]
        self.clr = [float(clearance)]
        self.kids: list[list[int]] = [[]]
        self.goal = -1
        self._cell = float(cell)
        self._inv = 1.0 / float(cell)
        self._buckets: dict[int, list[int]] = {self._key(x, y): [0]}
        self._xy = np.empty((max(int(capacity), 16), 2))
        self._xy[0] = x, y
        self._h = np.empty(len(self._xy))  # hdg as numpy (nearest_reachable)
        self._h[0] = yaw

    @property
    def n(self) -> int:
        return len(self.xs)

    @property
    def nodes(self) -> np.ndarray:
        return self._xy[: self.n].copy()

    @property
    def parent(self) -> np.ndarray:
        return np.array(self.par, np.int64)

    @property
    def cost(self) -> np.ndarray:
        return np.array(self.cst)

    @property
    def heading(self) -> np.ndarray:
        return np.array(self.hdg)

    def _key(self, x: float, y: float) -> int:
        """The bucket of (x, y): cells of ``max_edge``, as one int (row x _STRIDE + column)."""
        return math.floor(y * self._inv) * _STRIDE + math.floor(x * self._inv)

    def path_to(self, k: int) -> np.ndarray:
        """(K, 2) the nodes from the root to node k (track back, Algorithm 1)."""
        out = []
        while k >= 0:
            out.append((self.xs[k], self.ys[k]))
            k = self.par[k]
        return np.array(out[::-1])

    def add(self, x: float, y: float, parent: int, cost: float, heading: float, clear: float):
        k = len(self.xs)
        self.xs.append(x)
        self.ys.append(y)
        self.par.append(parent)
        self.cst.append(cost)
        self.hdg.append(heading)
        self.clr.append(clear)
        self.kids.append([])
        self.kids[parent].append(k)
        self._buckets.setdefault(self._key(x, y), []).append(k)
        if k >= len(self._xy):
            self._xy = np.concatenate([self._xy, np.empty_like(self._xy)])
            self._h = np.concatenate([self._h, np.empty_like(self._h)])
        self._xy[k] = x, y
        self._h[k] = heading
        return k

    def reparent(self, k: int, parent: int, heading: float, cost: float) -> None:
        """Node k now hangs from ``parent``; its subtree's costs drop with its own."""
        self.kids[self.par[k]].remove(k)
        self.kids[parent].append(k)
        self.par[k] = parent
        self.hdg[k] = heading
        self._h[k] = heading
        delta = self.cst[k] - cost
        stack = [k]
        cst, kids = self.cst, self.kids
        while stack:
            j = stack.pop()
            cst[j] -= delta
            stack.extend(kids[j])

    def nearest(self, x: float, y: float) -> tuple[int, float]:
        """(index, distance) of the node nearest (x, y) (the lowest index on a tie)."""
        key = self._key(x, y)
        best, best_d2 = -1, math.inf
        xs, ys, buckets = self.xs, self.ys, self._buckets
        for off in _BLOCK3:
            for k in buckets.get(key + off, ()):
                d2 = (xs[k] - x) ** 2 + (ys[k] - y) ** 2
                if d2 < best_d2 or (d2 == best_d2 and k < best):
                    best, best_d2 = k, d2
        # Any node outside the 3 x 3 block is at least a cell away.
        if best_d2 <= self._cell * self._cell:
            return best, math.sqrt(best_d2)
        diff = self._xy[: self.n] - (x, y)
        d2 = np.einsum("ij,ij->i", diff, diff)
        best = int(np.argmin(d2))
        return best, math.sqrt(float(d2[best]))

    def nearest_reachable(
        self, x: float, y: float, limit: float, free_root: bool
    ) -> tuple[int, float, bool]:
        """(index, distance, reachable): the nearest node from which (x, y) lies within
        ``limit`` (rad) of the node's heading (any direction from a free root), or where no
        node has it so, the nearest node (reachable False)."""
        xs, ys, hdg = self.xs, self.ys, self.hdg
        n = self.n
        if n > _RINGS_FROM:
            best = self._reachable_in_rings(x, y, limit, free_root)
            if best is not None:
                return best
        if n <= _SCAN:
            # Few nodes: one pass in Python floats costs less than numpy's calls.
            best, best_d2 = -1, math.inf
            near_k, near_d2 = -1, math.inf
            for k in range(n):
                dx, dy = x - xs[k], y - ys[k]
                d2 = dx * dx + dy * dy
                if d2 < near_d2:
                    near_k, near_d2 = k, d2
                if d2 < best_d2 and (
                    (free_root and k == 0) or _turn(hdg[k], math.atan2(dy, dx)) < limit
                ):
                    best, best_d2 = k, d2
            if best >= 0:
                return best, math.sqrt(best_d2), True
            return near_k, math.sqrt(near_d2), False
        diff = (x, y) - self._xy[:n]
        d2 = np.einsum("ij,ij->i", diff, diff)
        # The nearest few first (most samples' nearest reachable node is among them), then
        # every node.
        few = np.argpartition(d2, _FEW)[:_FEW] if n > _FEW else np.arange(n)
        for k in few[np.argsort(d2[few], kind="stable")].tolist():
            if (free_root and k == 0) or _turn(hdg[k], math.atan2(y - ys[k], x - xs[k])) < limit:
                # (no closer node is reachable: the closer ones are all among the few)
                return k, math.sqrt(float(d2[k])), True
        turn = np.abs((np.arctan2(diff[:, 1], diff[:, 0]) - self._h[:n] + np.pi) % _TWO_PI - np.pi)
        ok = turn < limit
        if ok.any():
            k = int(np.argmin(np.where(ok, d2, np.inf)))
            return k, math.sqrt(float(d2[k])), True
        k = int(np.argmin(d2))
        return k, math.sqrt(float(d2[k])), False

    def _reachable_in_rings(self, x: float, y: float, limit: float, free_root: bool):
        """:meth:`nearest_reachable`'s answer where it lies in the sample's 5 x 5 buckets,
        else None. The 3 x 3 block, then the ring round it: a node outside the block is at
        least a cell away, outside the ring two."""
        key = self._key(x, y)
        best, best_d2 = -1, math.inf
        xs, ys, hdg, buckets = self.xs, self.ys, self.hdg, self._buckets
        cell2 = self._cell * self._cell
        for ring, reach2 in ((_BLOCK3, cell2), (_RING5, 4.0 * cell2)):
            for off in ring:
                for k in buckets.get(key + off, ()):
                    d2 = (xs[k] - x) ** 2 + (ys[k] - y) ** 2
                    if d2 > best_d2 or (d2 == best_d2 and k > best):
                        continue
                    if (free_root and k == 0) or _turn(
                        hdg[k], math.atan2(y - ys[k], x - xs[k])
                    ) < limit:
                        best, best_d2 = k, d2
            if best_d2 <= reach2:
                return best, math.sqrt(best_d2), True
        return None

    def near(self, x: float, y: float, radius: float) -> list[tuple[int, float]]:
        """[(index, distance)] of the nodes within radius (<= the bucket cell) of (x, y)."""
        key = self._key(x, y)
        r2 = radius * radius
        out = []
        xs, ys, buckets = self.xs, self.ys, self._buckets
        for off in _BLOCK3:
            for k in buckets.get(key + off, ()):
                d2 = (xs[k] - x) ** 2 + (ys[k] - y) ** 2
                if d2 <= r2:
                    out.append((k, math.sqrt(d2)))
        return out


def steer(
    tree: Tree,
    nearest: int,
    dn: float,
    sx: float,
    sy: float,
    goal: tuple[float, float],
    max_edge: float,
    limit: float = 0.0,
) -> tuple[float, float]:
    """Adjust the sample (sx, sy) toward its nearest node (at dn m): within max_edge of it,
    and with ``limit`` > 0 (rad; beyond the paper, which moves A only in distance) turned to
    within limit of that node's heading. A goal sample within reach stays the goal (steering
    it by the turn limit would spiral nodes round the goal, each pointing elsewhere)."""
    if dn <= max_edge and sx == goal[0] and sy == goal[1]:
        return sx, sy
    nx, ny = tree.xs[nearest], tree.ys[nearest]
    if limit <= 0.0:
        if dn <= max_edge:
            return sx, sy
        f = max_edge / dn
        return nx + f * (sx - nx), ny + f * (sy - ny)
    direction = math.atan2(sy - ny, sx - nx)
    h = tree.hdg[nearest]
    turn = (direction - h + math.pi) % _TWO_PI - math.pi
    if turn > limit:
        direction = h + limit
    elif turn < -limit:
        direction = h - limit
    step = dn if dn < max_edge else max_edge
    return nx + step * math.cos(direction), ny + step * math.sin(direction)


def _edge_free(look: ScalarClearance, tree: Tree, k: int, x, y, c, d, th) -> bool:
    """Edge node k -> (x, y) (length d, clearance c at its end) clears th: free without
    sampling where both ends clear it by half its length plus the lookup's slack."""
    ck = tree.clr[k]
    if (ck if ck < c else c) - 0.5 * d - look.lip > th:
        return True
    return look.segment_free(tree.xs[k], tree.ys[k], x, y, th, ck)


def _choose_parent(tree, look, near, x, y, c, dis_th, th_start, angle_th, free_root):
    """(parent, cost, heading) of the cheapest near node whose edge to (x, y) keeps the
    clearance and turn checks, or None. Candidates in order of cost, so only the checks up to
    the first that passes are made."""
    order = sorted(near, key=lambda kd: tree.cst[kd[0]] + kd[1])
    xs, ys, hdg = tree.xs, tree.ys, tree.hdg
    for k, d in order:
        if d <= 1e-12:
            continue
        ang = math.atan2(y - ys[k], x - xs[k])
        if not (free_root and k == 0) and _turn(hdg[k], ang) >= angle_th:
            continue
        th = min(th_start, dis_th) if k == 0 else dis_th
        if _edge_free(look, tree, k, x, y, c, d, th):
            return k, tree.cst[k] + d, ang
    return None


def _rewire(tree, look, k, near, dis_th, th_goal, angle_th) -> None:
    """New node k becomes the parent of the near nodes it shortens, where the edge k -> x
    keeps the clearance (th_goal into the goal node) and turns less than angle_th from k's
    heading, and x's children's edges turn less than angle_th from it."""
    xk, yk = tree.xs[k], tree.ys[k]
    hk, cost_k = tree.hdg[k], tree.cst[k]
    par, cst, hdg, kids = tree.par, tree.cst, tree.hdg, tree.kids
    for x, d in near:
        if x == 0 or x == par[k]:
            continue
        new_cost = cost_k + d
        if new_cost >= cst[x] - 1e-9:
            continue
        ang = math.atan2(tree.ys[x] - yk, tree.xs[x] - xk)
        if _turn(hk, ang) >= angle_th:
            continue
        if any(_turn(ang, hdg[child]) >= angle_th for child in kids[x]):
            continue
        th = th_goal if x == tree.goal else dis_th
        if not _edge_free(look, tree, k, tree.xs[x], tree.ys[x], tree.clr[x], d, th):
            continue
        tree.reparent(x, k, ang, new_cost)


def connect_goal(
    tree: Tree,
    look: ScalarClearance,
    goal,
    *,
    max_edge: float,
    th_goal: float,
    angle_th: float,
    free_root: bool = False,
) -> int:
    """Join the goal to the tree through its cheapest near node that passes the checks (or
    keep a goal node already there where it is cheaper); returns tree.goal."""
    gx, gy = float(goal[0]), float(goal[1])
    cg = look.at(gx, gy)
    near = [(k, d) for k, d in tree.near(gx, gy, max_edge + 1e-9) if d > 1e-9]
    best = _choose_parent(tree, look, near, gx, gy, cg, th_goal, th_goal, angle_th, free_root)
    if best is not None:
        k, cost, ang = best
        if tree.goal < 0:
            tree.goal = tree.add(gx, gy, k, cost, ang, cg)
        elif cost < tree.cst[tree.goal] - 1e-9 and not tree.kids[tree.goal]:
            tree.reparent(tree.goal, k, ang, cost)
    return tree.goal


def grow(
    tree: Tree,
    look: ScalarClearance,
    sampler,
    nodes: int,
    goal,
    *,
    max_edge: float,
    dis_th: float,
    angle_th: float,
    end_threshold: tuple[float, float],
    free_root: bool = False,
    steer_turn: bool = True,
    reachable_nearest: bool = True,
    max_attempts: int | None = None,
    batch: int = 64,
) -> int:
    """Add up to ``nodes`` nodes to the tree from ``sampler`` (callable(n) -> (n, 2)).

    Args:
        max_edge: m, the largest edge (steering, parents and rewiring use the nodes within
            it).
        dis_th: m, the clearance every edge keeps (robot radius + margin).
        angle_th: rad, the largest turn between consecutive edges.
        end_threshold: (start, goal) clearance thresholds of the edges that touch them (a
            robot parked near a wall may leave it).
        free_root: edges out of the root may leave in any direction (the robot turns in
            place first); every other turn keeps angle_th.
        steer_turn: a new node is also turned to within STEER_TURN x angle_th of its nearest
            node's heading (beyond the paper, which moves it only in distance).
        reachable_nearest: the node extended is the nearest from which the sample lies
            within STEER_TURN x angle_th of its heading (beyond the paper: the nearest node
            may point away from the sample, and a node steered off its line toward it
            lands where the sample did not ask).
        max_attempts: cap on samples drawn (default 20 x nodes): never a hang. The growth also
            ends after max(2 x nodes, STALL_ATTEMPTS) samples in a row that added no node (a
            tree that cannot grow stays as it is: a failed sample changes nothing).
        batch: samples drawn per sampler call (the sampler may change between calls).

    Returns:
        the number of samples drawn.
    """
    th_start, th_goal = end_threshold
    node_floor = min(dis_th, th_start, th_goal)
    g = (float(goal[0]), float(goal[1]))
    max_attempts = max_attempts or 20 * nodes
    stall = max(2 * nodes, STALL_ATTEMPTS)
    target = tree.n + nodes
    attempts = grew_at = 0
    radius = max_edge + 1e-9
    limit = STEER_TURN * angle_th
    pending: list = []
    while tree.n < target and attempts < max_attempts and attempts - grew_at < stall:
        if not pending:
            drawn = sampler(min(batch, max_attempts - attempts))
            if len(drawn) == 0:
                break  # the sampler has nothing left to give
            pending = np.asarray(drawn, float).tolist()[::-1]
        sx, sy = pending.pop()
        attempts += 1
        if tree.goal >= 0 and sx == g[0] and sy == g[1]:
            continue  # the goal is joined: rewiring shortens its way
        if reachable_nearest:
            nearest, dn, reach = tree.nearest_reachable(sx, sy, limit, free_root)
        else:
            (nearest, dn), reach = tree.nearest(sx, sy), False
        if dn < 1e-9:
            continue
        clamp = steer_turn and not reach and not (free_root and nearest == 0)
        x, y = steer(tree, nearest, dn, sx, sy, g, max_edge, limit if clamp else 0.0)
        c = look.at(x, y)
        if c <= node_floor:
            continue  # the new node itself is too close to an obstacle
        near = tree.near(x, y, radius)
        on_goal = x == g[0] and y == g[1]
        th = th_goal if on_goal else dis_th
        best = _choose_parent(tree, look, near, x, y, c, th, th_start, angle_th, free_root)
        if best is None:
            continue
        parent, cost, ang = best
        k = tree.add(x, y, parent, cost, ang, c)
        if on_goal and tree.goal < 0:
            tree.goal = k
        grew_at = attempts
        _rewire(tree, look, k, near, dis_th, th_goal, angle_th)
    return attempts
