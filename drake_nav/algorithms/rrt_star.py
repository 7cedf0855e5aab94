"""The paper's path generator (Algorithm 1): informed RRT* with clearance and turn checks,
then a parametric spline. Pure numpy/scipy. This module runs the plan; its steps live in
:mod:`clearance` (the map and the flood fill), :mod:`rrt_tree` (the tree: steer, choose parent,
rewire), :mod:`rrt_problem` (the checks and the answer), :mod:`informed` (the ellipse),
:mod:`geodesic` (the geodesic bound, grid routes) and :mod:`smoothing` (shortcut, spline,
fillets).

Steps (one function each; docs/planner.md maps them to Algorithm 1's lines):

1. :class:`ClearanceMap` — distance (m) from any point to the nearest occupied cell, from an
   occupancy grid (``scipy.ndimage.distance_transform_edt``) or known geometry; a lower bound
   on the true clearance.
2. :func:`reachable` — a flood fill of the cells with enough clearance: a goal walled off is
   ``no_path`` at once, never a long search.
3. :func:`_first_pass` — RRT* (:func:`rrt_tree.grow`) at the low density over a box around
   start and goal, widened and densified, the same tree growing on, until it joins the goal:
   its path, shortcut under the same checks, gives ``c_best``.
4. :func:`sample_ellipse`, :class:`_InformedSet` — uniform samples *inside* the informed
   ellipse with foci start and goal (the paper writes ``x0^2 + y0^2 = 1``, the boundary; the
   disc is sampled with ``r = sqrt(U)``), transformed by Algorithm 1's matrix.
5. :func:`_informed_pass` — a tree of ``pi a b * density`` nodes sampled in that set; the goal
   joined with the same checks, the path tracked back from it.
6. :func:`_smooth_routes` — the paths shortcut, then :func:`smooth_path` (a
   ``scipy.interpolate.splprep`` spline that keeps the clearance and a curvature <=
   kappa_max) or :func:`fillet_path`; resampled at fixed spacing with heading, curvature and
   arc length. :func:`plan_path` runs them; every path it returns comes from a tree
   (``PlanResult.source``).

Beyond the paper (each a PlannerParams switch; ``PlannerParams.as_paper()`` is Algorithm 1 as
written): ``informed_rounds`` — several informed passes, each its own tree in the informed set
of the best path so far; ``geodesic_informed`` — :class:`GeodesicBound`: the informed set cut
from the ellipse ``|x - s| + |x - g| <= c_best`` to ``g(x) + h(x) <= c_best`` with g, h lower
bounds of the geodesic distances around obstacles; ``geodesic_levels`` — that set grown over
each pass from the bound's shortest corridor; ``shrink_informed`` — c_best following the
tree's path; ``sample_budget`` — samples per plan; ``grid_route`` (for comparison only) —
:func:`grid_routes`: shortest 16-neighbour grid paths (Dijkstra, ``scipy.sparse.csgraph``) as
candidates; :func:`grid_plan` returns them alone (the benchmark's reference).
"""

import itertools
import time

import numpy as np

from drake_nav.algorithms.clearance import ClearanceMap, rasterize, reachable, sample_distance
from drake_nav.algorithms.geodesic import GeodesicBound, grid_routes
from drake_nav.algorithms.informed import LEVEL_START, SHRINK_STEP, _InformedSet, sample_ellipse
from drake_nav.algorithms.rrt_problem import (
    SOURCES,
    PlanResult,
    _no_path,
    _Problem,
    _problem,
    _Route,
    length_bound,
)
from drake_nav.algorithms.rrt_tree import (
    STALL_ATTEMPTS,
    STEER_TURN,
    ScalarClearance,
    Tree,
    connect_goal,
    grow,
)
from drake_nav.algorithms.smoothing import (
    FILLET_MERGE,
    SMOOTHING_ROOM,
    _length,
    _min_clearance,
    _path_ok,
    fillet_path,
    shortcut_path,
    smooth_path,
)

__all__ = [
    "SOURCES",
    "STALL_ATTEMPTS",
    "STEER_TURN",
    "ClearanceMap",
    "GeodesicBound",
    "PlanResult",
    "Tree",
    "fillet_path",
    "grid_plan",
    "grid_routes",
    "length_bound",
    "plan_path",
    "rasterize",
    "reachable",
    "rrt_star",
    "sample_distance",
    "sample_ellipse",
    "shortcut_path",
    "smooth_path",
]


def rrt_star(
    start_pose: np.ndarray,
    goal: np.ndarray,
    cmap: ClearanceMap,
    sampler,
    budget: int,
    *,
    max_edge: float,
    dis_th: float,
    angle_th: float,
    end_threshold: tuple[float, float] | None = None,
    max_attempts: int | None = None,
    free_root: bool = False,
) -> tuple[Tree, int]:
    """Grow an RRT* tree of ``budget`` nodes from the start pose, then connect the goal.

    Args:
        start_pose: [x, y, yaw] of the robot.
        goal: (2,) m.
        cmap: the clearance map.
        sampler: callable(n) -> (n, 2) samples (drawn in batches).
        budget: number of nodes to add (the paper's area x density).
        max_edge: m, the largest edge.
        dis_th: m, clearance every edge keeps (robot radius + margin).
        angle_th: rad, the largest turn between consecutive edges.
        end_threshold: (start, goal) clearance thresholds for the edges that touch them (a
            robot parked near a wall may leave it), default dis_th.
        max_attempts: cap on samples drawn (default 20 x budget); see :func:`grow`.
        free_root: edges out of the root may leave in any direction.

    Returns:
        the tree and the index of the goal node (-1 if the goal could not be connected).
    """
    ends = end_threshold or (dis_th, dis_th)
    look = ScalarClearance(cmap)
    start = np.asarray(start_pose[:2], float)
    tree = Tree(start, float(start_pose[2]), look.at(*start), max_edge, budget + 2)
    checks = dict(max_edge=max_edge, angle_th=angle_th, free_root=free_root)
    grow(
        tree,
        look,
        sampler,
        budget,
        goal,
        dis_th=dis_th,
        end_threshold=ends,
        max_attempts=max_attempts,
        **checks,
    )
    return tree, connect_goal(tree, look, goal, th_goal=ends[1], **checks)


def plan_path(
    start_pose: np.ndarray,
    goal: np.ndarray,
    cmap: ClearanceMap,
    params,
    *,
    robot_radius: float,
    kappa_max: float,
    rng: np.random.Generator,
    bounds: np.ndarray | None = None,
    turn_in_place: bool = False,
) -> PlanResult:
    """Algorithm 1: a low-density RRT* gives c_best, the informed pass grows the same tree
    inside the ellipse, the path is tracked back from the goal and smoothed.

    Args:
        start_pose: [x, y, yaw].
        goal: (2,).
        cmap: clearance map of the static obstacles.
        params: PlannerParams (densities nodes/m^2, max_edge m, margin m, angle deg, caps).
        robot_radius: m; dis_th = robot_radius + params.clearance_margin.
        kappa_max: 1/m, curvature bound of the smoothed path (w_max / v_cruise).
        rng: the planner's random stream.
        bounds: [x_min, y_min, x_max, y_max] sampling is kept within (default: the map's).
        turn_in_place: the path may leave the start in any direction (a recovery for a robot
            at rest facing an obstacle: a differential drive turns in place first); the turn
            limit holds everywhere else.
    """
    problem = _problem(
        start_pose, goal, cmap, params, robot_radius, kappa_max, rng, bounds, turn_in_place
    )
    if isinstance(problem, PlanResult):
        return problem
    clock = time.perf_counter()
    tree = problem.tree()
    grid = _grid_candidates(problem) if params.grid_route else []
    samples = _first_pass(problem, tree, stop_early=bool(grid))
    if tree.goal < 0 and not grid:
        return _no_path(
            tree,
            samples,
            "the low-density pass found no path after widening"
            if samples < params.sample_budget
            else f"the low-density pass found no path within sample_budget ({samples} samples)",
        )
    first_time = time.perf_counter() - clock  # reporting only; the budget is node counts
    # c_best: the shortest path obtained so far (the first pass's, shortcut under the same
    # checks, or a grid route's): a valid bound; the tighter it is, the smaller the ellipse.
    routes = list(grid)
    if tree.goal >= 0:
        routes.insert(0, problem.route(tree.path_to(tree.goal), "rrt_first"))
    c_best = min(r.length for r in routes)
    trees, ellipse = [tree], None
    for _ in range(params.informed_rounds):
        # Each round a tree of its own from the root, in the informed set of the best path so
        # far (a tree grown on from another pass keeps that pass's branches, which its
        # rewiring under the turn limit cannot straighten); the rounds stop where the plan's
        # samples reach sample_budget.
        left = params.sample_budget - samples
        if left <= 0:
            break
        tree = problem.tree()
        e, drawn = _informed_pass(problem, tree, min(r.length for r in routes), left)
        ellipse = ellipse or e
        samples += drawn
        trees.append(tree)
        if problem.connect(tree) >= 0:
            routes.append(problem.route(tree.path_to(tree.goal), "rrt_informed"))
    routes.sort(key=lambda r: r.length)  # stable: on a tie, the earlier pass's
    smooth, route = _smooth_routes(problem, routes)
    stats = dict(
        trees=trees,
        c_best=c_best,
        ellipse=ellipse,
        nodes_used=sum(t.n for t in trees),
        first_path_time=first_time,
        samples=samples,
    )
    if smooth is None:
        return PlanResult(
            "no_path",
            "no spline kept the clearance and curvature bounds",
            route.raw,
            None,
            **stats,
        )
    return PlanResult("ok", "", route.raw, smooth, source=route.source, **stats)


def grid_plan(
    start_pose: np.ndarray,
    goal: np.ndarray,
    cmap: ClearanceMap,
    params,
    *,
    robot_radius: float,
    kappa_max: float,
    bounds: np.ndarray | None = None,
) -> PlanResult:
    """The shortest grid routes alone (no tree): Dijkstra's routes for each of ROUTES,
    shortcut and smoothed exactly as the tree's paths are (source ``grid``). A reference for
    the planner's lengths (the benchmark's lower-bound reference), not a planner of the
    paper's."""
    problem = _problem(
        start_pose, goal, cmap, params, robot_radius, kappa_max, None, bounds, False
    )
    if isinstance(problem, PlanResult):
        return problem
    routes = sorted(_grid_candidates(problem), key=lambda r: r.length)
    if not routes:
        return PlanResult(
            "no_path",
            "no grid route keeps the checks",
            np.zeros((0, 2)),
            None,
            [],
            np.inf,
            None,
            0,
        )
    smooth, route = _smooth_routes(problem, routes)
    if smooth is None:
        return PlanResult(
            "no_path",
            "no spline kept the clearance and curvature bounds",
            route.raw,
            None,
            [],
            routes[0].length,
            None,
            0,
        )
    return PlanResult("ok", "", route.raw, smooth, [], routes[0].length, None, 0, source="grid")


def _grid_candidates(problem: _Problem) -> list:
    """Beyond the paper (``planner.grid_route``, off by default): the shortest grid routes
    (Dijkstra) for each of ROUTES, from one that keeps dis_th to ones that keep more and avoid
    grazing obstacles, each straightened under the tree's checks (strict: dropped where a
    step fails them). One that passes is a path obtained like the first pass's: a bound
    c_best, a candidate route, and the first pass need not widen to find one."""
    dis_th = problem.dis_th
    variants = [(dis_th + keep, inflation) for keep, inflation in ROUTES]
    cells_of = grid_routes(problem.cmap, problem.start, problem.goal, variants)
    out = []
    for (keep, _), cells in zip(ROUTES, cells_of, strict=True):
        if cells is None:
            continue
        th = dis_th + keep
        path = problem.shortcut(cells, th, strict=True)
        if path is not None and not any(np.array_equal(path, r.short) for r in out):
            # Its reported raw path is the checked shortcut: the cell chain need not keep
            # the turn limit.
            out.append(_Route(cells, path, th, path, "grid"))
    return out


def _first_pass(problem: _Problem, tree: Tree, stop_early: bool) -> int:
    """Algorithm 1, line 2: RRT* at the low density (``first_density``) over a box around
    start and goal, 10% of the samples at the goal (``goal_bias``). Where it finds no path
    the box is widened and the density doubled (up to FIRST_PASS_TRIES), the same tree
    growing on to the new budget (area x density, counted over the whole tree), until the
    plan's ``sample_budget`` is spent, or at once where a try left the root alone (every box
    holds the root's reach: no wider one lets it out). Returns the samples drawn; the goal
    node is ``tree.goal``."""
    p, rng = problem.params, problem.rng
    start, goal = problem.start, problem.goal
    margin, density = max(1.5, 2 * p.max_edge), p.first_density
    samples = 0
    for _ in range(FIRST_PASS_TRIES):
        box_lo = np.maximum(np.minimum(start, goal) - margin, problem.lo)
        box_hi = np.minimum(np.maximum(start, goal) + margin, problem.hi)
        area = float(np.prod(box_hi - box_lo))
        budget = int(min(p.max_nodes, max(20, np.ceil(area * density))))

        def box_sampler(n, a=box_lo, b=box_hi):
            pts = rng.uniform(a, b, (n, 2))
            pts[rng.uniform(size=n) < p.goal_bias] = goal
            return pts

        left = p.sample_budget - samples
        add = max(budget - (tree.n - 1), 0)
        samples += problem.grow(tree, box_sampler, add, min(20 * max(add, 1), left))
        if problem.connect(tree) >= 0 or stop_early or samples >= p.sample_budget:
            break  # a path (or a grid route: no need to widen), or the budget spent
        if tree.n == 1:
            break  # not one node from the root: boxed in within the turn limit, in any box
        margin, density = 2 * margin, 2 * density
    return samples


def _informed_pass(problem: _Problem, tree: Tree, c_best: float, max_samples: int):
    """Algorithm 1, lines 4-9: the tree grows by area x ``density`` nodes (the area of the
    informed set of c_best), sampled inside that set, drawing at most ``max_samples``.
    Returns the ellipse (centre, a, b, angle) and the samples drawn.

    Beyond the paper, the set follows the search (each a PlannerParams switch):
    ``shrink_informed`` — c_best is the tree's own path to the goal once it is shorter (the
    goal is joined after every batch of samples); ``geodesic_levels`` — the set grows over
    the pass from the geodesic bound's shortest corridor (LEVEL_START x its length) to
    c_best, so the tree is dense in the corridors of the shortest paths before it spreads to
    the longer ones.
    """
    p = problem.params
    start, goal = problem.start, problem.goal
    geo = problem.bound if p.geodesic_informed else None
    informed = _InformedSet(problem, c_best, geo)
    budget = int(min(p.max_nodes, max(20, np.ceil(informed.area() * p.density))))
    angle = float(np.arctan2(goal[1] - start[1], goal[0] - start[0]))
    ellipse = ((start + goal) / 2.0, informed.a, informed.b, angle)
    root_n = tree.n
    levels = p.geodesic_levels and geo is not None
    lowest = min(LEVEL_START * geo.shortest, c_best) if levels else c_best
    best = c_best

    def sampler(n: int) -> np.ndarray:
        nonlocal best
        if p.shrink_informed and problem.connect(tree) >= 0:
            best = min(best, tree.cst[tree.goal])
        level = best
        if levels:
            grown = min((tree.n - root_n) / budget, 1.0)
            level = min(best, lowest + (best - lowest) * grown)
        if abs(level - informed.c_best) > SHRINK_STEP * informed.c_best:
            informed.set(level)
        return informed(n)

    return ellipse, problem.grow(tree, sampler, budget, min(20 * budget, max_samples))


def _smooth_routes(problem: _Problem, routes: list) -> tuple[dict | None, _Route]:
    """The paper's spline interpolation (beyond it: of the shortcut route, with fillets as a
    fallback), over the routes from the shortest: (smoothed path or None, its route)."""
    cmap, yaw, angle_th, dis_th = problem.cmap, problem.yaw, problem.angle_th, problem.dis_th
    ends, kappa_max, spacing = problem.ends, problem.kappa_max, problem.params.path_spacing

    # Shortcuts keep a little more than dis_th (SMOOTHING_ROOM): a greedy shortcut grazes the
    # obstacles at its threshold, and the spline or fillet needs room to round its corners.
    # Each route is compared after shortcutting (a tree path's zigzag says little about the
    # route): the shorter route first, the others where its corners leave a spline no room.
    def group(r: _Route):
        """(roomy length, candidates (route, path to smooth)): the route shortcut with room,
        without, not at all."""
        roomy = shortcut_path(
            r.chain,
            yaw,
            cmap,
            r.threshold + SMOOTHING_ROOM,
            angle_th,
            problem.ends_for(r.threshold),
        )
        return _length(roomy), [(r, roomy), (r, r.short), (r, r.chain)]

    # The routes near the shortest are grouped now; a longer one only if every nearer one
    # fails to smooth (its shortcuts are most of the cost on a long grid chain).
    near = routes[0].length * (1.0 + ROOM_TOLERANCE) ** 2
    groups = [group(r) for r in routes if r.length <= near]
    later = (group(r) for r in routes if r.length > near)
    groups.sort(key=lambda g: g[0])  # stable
    # Among the routes within ROOM_TOLERANCE of the shortest, the roomiest first (1 cm
    # steps; a path that grazes obstacles at dis_th leaves the robot no slack in closed
    # loop, where the GVO may push it off the path toward them).
    shortest = groups[0][0]
    roomiest = max(
        (g for g in groups if g[0] <= shortest * (1.0 + ROOM_TOLERANCE)),
        key=lambda g: np.floor(_min_clearance(g[1][0][1], cmap, ends) * 100.0),
    )
    groups.remove(roomiest)
    groups.insert(0, roomiest)
    for _, candidates in itertools.chain(groups, later):
        # A route's splines, then its fillets (straight lines and arcs: the curvature bound by
        # construction), before a longer route's.
        unique = []
        for route, candidate in candidates:
            if not any(np.array_equal(candidate, c) for _, c in unique):
                unique.append((route, candidate))
        for route, candidate in unique:
            smooth = smooth_path(candidate, cmap, dis_th, kappa_max, spacing, ends)
            if smooth is not None:
                return smooth, route
        for route, candidate in unique:
            # Nodes merged where the fillets do not fit otherwise (merging moves the path).
            for merge in (FILLET_MERGE, None):
                out = fillet_path(candidate, 1.05 / kappa_max, spacing, merge)
                if out is not None and _path_ok(out, cmap, dis_th, kappa_max, ends):
                    return out, route
    return None, groups[0][1][0][0]


#: Tries of the first pass, each with a box twice as wide and twice the density (the tree
#: grows on: a try costs the nodes it adds).
FIRST_PASS_TRIES = 6

#: The grid routes tried, (keep, inflation) m: the straightened route keeps dis_th + keep,
#: and so do its cells and the steps between them; edges with less than that + inflation cost
#: more (see :func:`grid_routes`). From the shortest, which may hug corners too closely for a
#: spline, to ones that keep away from obstacles.
ROUTES = ((0.0, 0.0), (0.0, 0.1), (0.05, 0.1), (0.1, 0.2))

#: Routes at most this fraction longer than the shortest candidate may be taken for more
#: clearance.
ROOM_TOLERANCE = 0.02
