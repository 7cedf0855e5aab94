"""The RRT* tree core (drake_nav.algorithms.rrt_tree): lookups, neighbours, growth invariants,
each against a brute-force or dense reference computed here."""

import math

import numpy as np
import pytest

from drake_nav.algorithms.clearance import ClearanceMap, rasterize
from drake_nav.algorithms.kinematics import wrap_angle
from drake_nav.algorithms.rrt_tree import (
    STEER_TURN,
    ScalarClearance,
    Tree,
    connect_goal,
    grow,
    steer,
)

ANGLE_TH = np.deg2rad(60.0)
MAX_EDGE = 0.6


def blocks(seed: int):
    """The exact distance (N, 2) -> (N,) to 4 random discs and 4 random boxes in 6 x 6 m."""
    rng = np.random.default_rng(seed)
    discs = rng.uniform(0.5, 5.5, (4, 2)), rng.uniform(0.2, 0.6, 4)
    boxes = rng.uniform(0.5, 5.5, (4, 2)), rng.uniform(0.2, 0.8, (4, 2))

    def distance(p):
        d = np.full(len(p), np.inf)
        for c, r in zip(*discs, strict=True):
            d = np.minimum(d, np.linalg.norm(p - c, axis=1) - r)
        for c, h in zip(*boxes, strict=True):
            q = np.abs(p - c) - h
            d = np.minimum(d, np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(1), 0))
        return d

    return distance


def blocks_map(seed: int, resolution: float = 0.05) -> ClearanceMap:
    """The occupancy map of :func:`blocks` (the lidar's kind)."""
    return rasterize(blocks(seed), [0, 0, 6, 6], resolution, 0.5)


def dense(a, b, spacing: float = 0.002) -> np.ndarray:
    """Points every ``spacing`` m from a to b, both included."""
    n = int(np.ceil(np.linalg.norm(b - a) / spacing)) + 1
    return a + (b - a) * np.linspace(0, 1, n)[:, None]


@pytest.mark.parametrize("seed", range(3))
def test_scalar_lookups_are_the_maps(seed):
    cmap = blocks_map(seed)
    look = ScalarClearance(cmap)
    pts = np.random.default_rng(seed).uniform(-1.5, 7.5, (3000, 2))  # off the grid too
    expected = cmap.clearance(pts)
    got = np.array([look.at(x, y) for x, y in pts])
    np.testing.assert_array_equal(got, expected)
    assert all(look.at(x, y) == cmap.clearance_at(x, y) for x, y in pts[:200])


@pytest.mark.parametrize("seed", range(3))
def test_a_free_segment_clears_its_threshold(seed):
    """Against the exact geometry and a dense check (every 2 mm): a segment said free keeps
    its true clearance above the threshold less a quarter cell (its samples on the map, at
    most half a cell apart, each clear it, and the map never says more than the truth); one
    whose every point clears the threshold plus the lookup's one-diagonal slack on the map is
    said free."""
    truth = blocks(seed)
    cmap = blocks_map(seed)
    look = ScalarClearance(cmap)
    rng = np.random.default_rng(100 + seed)
    said_free = 0
    for _ in range(1500):
        a = rng.uniform(0, 6, 2)
        b = a + rng.uniform(-1.5, 1.5, 2)
        th = rng.uniform(0.05, 0.5)
        pts = dense(a, b)
        free = look.segment_free(*a, *b, th)
        if free:
            said_free += 1
            assert np.all(truth(pts) > th - 0.25 * cmap.resolution)
        if np.all(cmap.clearance(pts) > th + look.lip):
            assert free
    assert said_free > 100  # the case occurred


def _random_tree(seed: int, n: int) -> Tree:
    rng = np.random.default_rng(seed)
    tree = Tree([3.0, 3.0], 0.3, 1.0, MAX_EDGE)
    for _ in range(n):
        k = int(rng.integers(tree.n))
        ang = rng.uniform(-np.pi, np.pi)
        step = rng.uniform(0.05, MAX_EDGE)
        x, y = tree.xs[k] + step * np.cos(ang), tree.ys[k] + step * np.sin(ang)
        tree.add(x, y, k, tree.cst[k] + step, ang, 1.0)
    return tree


@pytest.mark.parametrize("seed", range(4))
def test_neighbours_are_the_brute_force_ones(seed):
    """nearest, nearest_reachable and near against every node, for sparse and dense trees
    (the buckets' blocks and the numpy fallback)."""
    rng = np.random.default_rng(seed)
    for size in (5, 60, 800):
        tree = _random_tree(seed, size)
        xy = tree.nodes
        heading = tree.heading
        for x, y in rng.uniform(-2.0, 8.0, (150, 2)):
            d = np.hypot(xy[:, 0] - x, xy[:, 1] - y)
            k, dk = tree.nearest(x, y)
            assert dk == pytest.approx(d.min()) and d[k] == pytest.approx(d.min())
            turn = np.abs(wrap_angle(np.arctan2(y - xy[:, 1], x - xy[:, 0]) - heading))
            for free_root in (False, True):
                ok = turn < STEER_TURN * ANGLE_TH
                ok[0] |= free_root
                k, dk, reach = tree.nearest_reachable(x, y, STEER_TURN * ANGLE_TH, free_root)
                if ok.any():
                    assert reach and ok[k] and dk == pytest.approx(d[ok].min())
                else:
                    assert not reach and dk == pytest.approx(d.min())
            got = sorted(k for k, _ in tree.near(x, y, MAX_EDGE))
            assert got == sorted(np.flatnonzero(d <= MAX_EDGE).tolist())


def test_steering_keeps_the_edge_and_the_turn():
    tree = Tree([0.0, 0.0], 0.0, 1.0, MAX_EDGE)
    goal = (5.0, 5.0)
    rng = np.random.default_rng(0)
    limit = STEER_TURN * ANGLE_TH
    for sx, sy in rng.uniform(-3, 3, (500, 2)):
        dn = math.hypot(sx, sy)
        x, y = steer(tree, 0, dn, sx, sy, goal, MAX_EDGE, limit)
        assert math.hypot(x, y) == pytest.approx(min(dn, MAX_EDGE))
        assert abs(math.atan2(y, x)) <= limit + 1e-12
        x, y = steer(tree, 0, dn, sx, sy, goal, MAX_EDGE)  # distance only: on the line
        assert math.hypot(x, y) == pytest.approx(min(dn, MAX_EDGE))
        assert abs(wrap_angle(math.atan2(y, x) - math.atan2(sy, sx))) < 1e-9
    # A goal sample within reach stays the goal, whatever the turn.
    assert steer(tree, 0, 0.5, 0.0, -0.5, (0.0, -0.5), MAX_EDGE, limit) == (0.0, -0.5)


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("options", [(True, True), (False, False), (True, False)])
def test_a_grown_tree_keeps_every_check(seed, options):
    """After growth and rewiring: each node's cost is the length of its path from the root;
    every edge is at most max_edge, keeps its true clearance above dis_th less a quarter cell
    (as test_a_free_segment_clears_its_threshold) and turns less than angle_th from its
    parent's edge; the cached clearances are the map's; the kids lists are the parents'
    inverse."""
    steer_turn, reachable = options
    truth, cmap = blocks(seed), blocks_map(seed)
    look = ScalarClearance(cmap)
    dis_th = 0.28
    rng = np.random.default_rng(seed)
    start = np.array([0.3, 0.3])
    if look.at(*start) <= dis_th:
        start = np.array([5.7, 0.3])
    tree = Tree(start, 0.7, look.at(*start), MAX_EDGE)
    goal = np.array([5.6, 5.6])

    def sampler(n):
        pts = rng.uniform(0, 6, (n, 2))
        pts[rng.uniform(size=n) < 0.1] = goal
        return pts

    grow(
        tree, look, sampler, 600, goal, max_edge=MAX_EDGE, dis_th=dis_th, angle_th=ANGLE_TH,
        end_threshold=(dis_th, dis_th), steer_turn=steer_turn, reachable_nearest=reachable,
    )  # fmt: skip
    connect_goal(tree, look, goal, max_edge=MAX_EDGE, th_goal=dis_th, angle_th=ANGLE_TH)
    assert tree.n > 300
    xy, parent = tree.nodes, tree.parent
    for k in range(1, tree.n):
        p = parent[k]
        edge = xy[k] - xy[p]
        length = float(np.hypot(*edge))
        assert length <= MAX_EDGE + 1e-9
        assert tree.cst[k] == pytest.approx(tree.cst[p] + length, abs=1e-9)
        assert tree.hdg[k] == pytest.approx(math.atan2(edge[1], edge[0]))
        if p != 0:
            assert abs(wrap_angle(tree.hdg[k] - tree.hdg[p])) < ANGLE_TH
        assert np.all(truth(dense(xy[p], xy[k])) > dis_th - 0.25 * cmap.resolution)
        assert tree.clr[k] == look.at(*xy[k])
        assert k in tree.kids[p]
    assert sum(len(kids) for kids in tree.kids) == tree.n - 1
    if tree.goal >= 0:
        np.testing.assert_allclose(xy[tree.goal], goal)


def test_the_same_samples_grow_the_same_tree():
    cmap = blocks_map(1)
    trees = []
    for _ in range(2):
        rng = np.random.default_rng(7)
        tree = Tree([0.3, 5.7], -0.5, ScalarClearance(cmap).at(0.3, 5.7), MAX_EDGE)
        grow(
            tree, ScalarClearance(cmap), lambda n, rng=rng: rng.uniform(0, 6, (n, 2)), 300,
            (5.5, 0.5), max_edge=MAX_EDGE, dis_th=0.25, angle_th=ANGLE_TH,
            end_threshold=(0.25, 0.25),
        )  # fmt: skip
        trees.append(tree)
    np.testing.assert_array_equal(trees[0].nodes, trees[1].nodes)
    np.testing.assert_array_equal(trees[0].parent, trees[1].parent)
