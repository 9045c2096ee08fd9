"""Planning on the operational cost map with OMPL's RRT-Connect (paper IV-D), no ROS in here.

How the cost enters (free space first, operable cells when needed):
1. Tier ``free``: plan where the cost is exactly 0. A path found here crosses no object at all.
   It gets ``free_fraction`` of the budget (skipped when start or goal already sits in an
   operable cell, e.g. while the arm pushes an object).
2. Tier ``operable``: plan where the cost is below 1, then trade length against cost with a
   small optimiser (random shortcuts and vertex moves that lower length + w * integral of cost).
In both tiers the final path is checked exactly, cell by cell (grid_geometry), and refused if it
touches an inoperable cell.

The budget of a search is a number of RRT-Connect iterations (``search_iterations``, shared
between the tiers as the time is), with the wall-clock limit only as a cap. What follows the
search is bounded by counts too and always runs in full: OMPL's ``reduceVertices`` (one step per
path state) and the optimiser (``max_iterations``, ``patience``). A time budget alone
made the plan depend on how busy the machine was: the same map and seed gave another path, or
none, when other processes shared the cores (E3 runs at 0.33 and 0.09 of real time planned
differently). With iterations the answer depends on the map, the query and the seed only, as long
as the cap is not reached; the node scales the cap by the measured sim-to-wall rate (sim_rate.py)
so that it is rarely reached on a loaded machine either.

Why the sampled motion check cannot clip a corner here: a state is valid only when the square of
half-width 0.25 cell around it touches no blocked cell (precomputed on a 4x finer grid, so the
Python validity callback is one bytearray lookup and compare giving a Python bool; a bytearray
because numpy fills it in 0.1 ms where a list of bools takes 3 ms per map), and OMPL's discrete
motion validator checks states at most 0.49 cell apart, so every point of a checked motion lies
within 0.25 cell of a checked state. Narrow passages lose 0.25 cell on each side (a one-cell
corridor keeps a 0.5-cell band), which is the price of exactness without a C++ checker.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from paip_planner import grid_geometry as gg

SUBDIV = 4                 # validity grid cells per map cell and axis
CHECK_SPACING_CELLS = 0.49  # longest gap between two checked states of a motion (< 2 * 0.25)

_OMPL = None


def ompl_modules():
    """Import OMPL once, quietly (its import is slow and its INFO log noisy)."""
    global _OMPL
    if _OMPL is None:
        import ompl.base as ob
        import ompl.geometric as og
        import ompl.util as ou
        ou.setLogLevel(ou.LogLevel.LOG_ERROR)
        _OMPL = (ob, og, ou)
    return _OMPL


def seed_ompl(seed: int) -> None:
    """Seed OMPL's random numbers for every OMPL planner and sampler created after this call.

    OMPL seeds each process from the clock, so without this the same map and query gave
    another path in every run even where the solve ended well inside its time limit. OMPL logs
    an error when a process seeds it a second time, but the later planners are still seeded,
    so the message is muted.
    """
    _, _, ou = ompl_modules()
    level = ou.getLogLevel()
    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    ou.RNG.setSeed(int(seed) + 1)   # OMPL refuses 0
    ou.setLogLevel(level)


@dataclass
class PlanResult:
    """Outcome of one query. ``success`` means exact: reaches the goal, touches no blocked cell."""

    success: bool
    path: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    reason: str = ''
    tier: str = ''
    length_cells: float = 0.0
    operational_cost: float = 0.0   # integral of cost along the path, cells (cost x length)
    solve_time_s: float = 0.0


def validate_grid(cost: np.ndarray, expected_shape: tuple[int, int] | None = None) -> np.ndarray:
    """Return the grid as float64 or raise ValueError saying what is wrong with it."""
    grid = np.asarray(cost, dtype=float)
    if grid.ndim != 2 or grid.shape[0] < 2 or grid.shape[1] < 2:
        raise ValueError(f'cost grid must be 2-D with at least 2 x 2 cells, got {grid.shape}')
    if expected_shape is not None and tuple(grid.shape) != tuple(expected_shape):
        raise ValueError(f'cost grid has shape {grid.shape}, expected {tuple(expected_shape)}')
    if not np.all(np.isfinite(grid)):
        raise ValueError('cost grid contains NaN or infinite values')
    if grid.min() < 0.0 or grid.max() > 1.0:
        raise ValueError(f'cost grid values must lie in [0, 1], got [{grid.min()}, {grid.max()}]')
    return grid


def conservative_validity(traversable: np.ndarray) -> np.ndarray:
    """Validity on the 4x grid: sub-cell valid when the 0.25-cell square of each of its points is.

    Sub-cell i (along one axis) covers [i/4, (i+1)/4); the squares of its points cover
    [(i-1)/4, (i+2)/4), i.e. cells {c-1, c} for i = 4c, {c} for 4c+1 and 4c+2, {c, c+1} for 4c+3.
    Returns a (4H+1) x (4W+1) bool array (the last row and column, on the map's far edge, invalid).
    """
    h, w = traversable.shape
    padded = np.pad(traversable, 1, constant_values=False)  # padded index c+1 = cell c

    def needed(n: int) -> tuple[np.ndarray, np.ndarray]:
        i = np.arange(SUBDIV * n + 1)
        c, k = i // SUBDIV, i % SUBDIV
        return np.where(k == 0, c, c + 1), np.where(k == SUBDIV - 1, c + 2, c + 1)

    ax, bx = needed(w)
    ay, by = needed(h)
    along_x = padded[:, ax] & padded[:, bx]
    return along_x[ay, :] & along_x[by, :]


class GridSpace:
    """One OMPL SpaceInformation over the map with a list-lookup validity checker."""

    def __init__(self, shape: tuple[int, int]):
        ob, _, _ = ompl_modules()
        self.shape = shape
        h, w = shape
        self.space = ob.RealVectorStateSpace(2)
        bounds = ob.RealVectorBounds(2)
        bounds.setLow(0, 0.0)
        bounds.setHigh(0, float(w))
        bounds.setLow(1, 0.0)
        bounds.setHigh(1, float(h))
        self.space.setBounds(bounds)
        self.si = ob.SpaceInformation(self.space)
        self.valid = bytearray((SUBDIV * h + 1) * (SUBDIV * w + 1))  # 1 = valid
        self.valid_grid = np.zeros((SUBDIV * h + 1, SUBDIV * w + 1), dtype=bool)
        self.checker = self._make_checker()
        self.si.setStateValidityChecker(self.checker)
        self.si.setStateValidityCheckingResolution(
            CHECK_SPACING_CELLS / self.space.getMaximumExtent())
        self.si.setup()
        self._a, self._b = self.space.allocState(), self.space.allocState()

    def _make_checker(self):
        valid, stride, scale = self.valid, SUBDIV * self.shape[1] + 1, float(SUBDIV)

        def is_valid(state, valid=valid, stride=stride, scale=scale) -> bool:
            return valid[int(state[1] * scale) * stride + int(state[0] * scale)] == 1
        return is_valid

    def set_traversable(self, traversable: np.ndarray) -> None:
        """Replace the validity table in place (the checker closure keeps the same buffer)."""
        self.valid_grid = conservative_validity(traversable)
        self.valid[:] = self.valid_grid.astype(np.uint8).tobytes()

    def point_valid(self, p: np.ndarray) -> bool:
        """The checker's answer for a point given as numpy."""
        i, j = int(p[1] * SUBDIV), int(p[0] * SUBDIV)
        return bool(0 <= i < self.valid_grid.shape[0] and 0 <= j < self.valid_grid.shape[1]
                    and self.valid_grid[i, j])

    def states(self, a: np.ndarray, b: np.ndarray):
        """Two OMPL states at a and b (reused buffers: the problem definition copies them)."""
        for state, p in ((self._a, a), (self._b, b)):
            state[0], state[1] = float(p[0]), float(p[1])
        return self._a, self._b


class CostAwareOptimiser:
    """Shortcuts and vertex moves that lower J = length + w * integral of cost (both in cells).

    A candidate segment is sampled every CHECK_SPACING_CELLS: valid when every sample is valid
    on the tier's conservative grid (so the segment is exactly clear, as for OMPL's motions), its
    cost integral estimated from the samples' cells. One numpy pass per segment (~15 us).
    """

    def __init__(self, cost: np.ndarray, valid_grid: np.ndarray, weight: float,
                 rng: np.random.Generator):
        self.cost = cost
        self.valid_grid = valid_grid
        self.weight = weight
        self.rng = rng
        self.patience = 25  # iterations without improvement before giving up

    def segment_j(self, a: np.ndarray, b: np.ndarray) -> float:
        """J of one segment, inf when it leaves the tier's valid region."""
        length = float(math.hypot(b[0] - a[0], b[1] - a[1]))
        n = max(1, math.ceil(length / CHECK_SPACING_CELLS))
        t = np.linspace(0.0, 1.0, n + 1)
        pts = a + t[:, None] * (b - a)
        sub = np.floor(pts * SUBDIV).astype(np.int64)
        gh, gw = self.valid_grid.shape
        if sub.min() < 0 or sub[:, 0].max() >= gw or sub[:, 1].max() >= gh:
            return math.inf
        if not self.valid_grid[sub[:, 1], sub[:, 0]].all():
            return math.inf
        cells = sub // SUBDIV
        h, w = self.cost.shape
        costs = self.cost[np.minimum(cells[:, 1], h - 1), np.minimum(cells[:, 0], w - 1)]
        return length * (1.0 + self.weight * float(costs.mean()))

    def optimise(self, path: np.ndarray, deadline: float,
                 max_iterations: int = 100) -> np.ndarray:
        """Improve the path until the deadline; the end points never move."""
        pts = [np.asarray(p, dtype=float) for p in path]
        seg = [self.segment_j(pts[i], pts[i + 1]) for i in range(len(pts) - 1)]
        stalled = 0
        for _ in range(max_iterations):
            if time.perf_counter() >= deadline or len(pts) < 3 or stalled >= self.patience:
                break
            stalled += 1
            if self.rng.random() < 0.5:
                i, j = sorted(self.rng.choice(len(pts), size=2, replace=False))
                if j - i < 2:
                    continue
                candidate = self.segment_j(pts[i], pts[j])
                if candidate < sum(seg[i:j]) - 1e-9:
                    pts[i + 1:j] = []
                    seg[i:j] = [candidate]
                    stalled = 0
            else:
                k = int(self.rng.integers(1, len(pts) - 1))
                moved = pts[k] + self.rng.normal(0.0, 1.5, size=2)
                a, b = self.segment_j(pts[k - 1], moved), self.segment_j(moved, pts[k + 1])
                if a + b < seg[k - 1] + seg[k] - 1e-9:
                    pts[k], seg[k - 1], seg[k] = moved, a, b
                    stalled = 0
        return np.array(pts)


class OmplSolver:
    """An OMPL geometric planner on one tier (reused: clear() + a new problem definition)."""

    needs_shortcut = False  # OMPL's PathSimplifier already reduced the path

    def __init__(self, space: GridSpace, planner, simplify: bool = True):
        _, og, _ = ompl_modules()
        self.space = space
        self.planner = planner
        self.simplify = simplify
        self.simplifier = og.PathSimplifier(space.si)

    def solve(self, s: np.ndarray, g: np.ndarray, budget_s: float, deadline: float,
              cost: np.ndarray, iterations: int | None = None) -> tuple[np.ndarray | None, str]:
        """(path in cell coordinates, '') or (None, why not).

        With ``iterations`` the search stops after that many planner iterations or budget_s,
        whichever comes first; without, after budget_s.
        """
        ob, _, _ = ompl_modules()
        self.planner.clear()
        pdef = ob.ProblemDefinition(self.space.si)
        pdef.setStartAndGoalStates(*self.space.states(s, g))
        self.planner.setProblemDefinition(pdef)
        if iterations is None:
            self.planner.solve(budget_s)
            limit = f'{budget_s:.4f} s'
        else:
            ptc, count = iteration_condition(iterations, time.perf_counter() + budget_s)
            self.planner.solve(ptc)
            limit = (f'{iterations} iterations' if count[0] > iterations
                     else f'{budget_s:.4f} s (wall-clock cap, after {count[0]} iterations)')
        if not pdef.hasExactSolution():
            return None, f'no exact solution within {limit}'
        og_path = pdef.getSolutionPath()
        # counted budgets simplify in full (at most one step per state): a search that used up
        # the wall-clock cap must not leave the raw zig-zag on a loaded machine
        if self.simplify and (iterations is not None or time.perf_counter() < deadline):
            self.simplifier.reduceVertices(og_path)
        return np.array([[st[0], st[1]] for st in og_path.getStates()], dtype=float), ''


def iteration_condition(iterations: int, end: float):
    """An OMPL termination condition: true after ``iterations`` checks or at perf_counter end.

    RRT-Connect checks its condition once per iteration, so the count is its iterations (plus
    one, the check that stops it). OMPL 2.0.1 binds no IterationTerminationCondition; a Python
    callable costs about 1 us per iteration against 10 to 15 us for the iteration itself.
    Returns the condition and the one-element list that counts the checks.
    """
    ob, _, _ = ompl_modules()
    count = [0]

    def done(count=count, clock=time.perf_counter) -> bool:
        count[0] += 1
        return count[0] > iterations or clock() >= end
    return ob.PlannerTerminationCondition(done), count


def rrtconnect_solver(range_cells: float):
    """Factory of the default solver: OMPL RRT-Connect with the given range."""
    def make(space: GridSpace) -> OmplSolver:
        _, og, _ = ompl_modules()
        planner = og.RRTConnect(space.si)
        planner.setRange(range_cells)
        return OmplSolver(space, planner)
    return make


class GridPlanner:
    """RRT-Connect on the cost grid, free space first, operable cells when needed."""

    def __init__(self, range_cells: float = 10.0, cost_weight: float = 10.0,
                 free_first: bool = True, free_fraction: float = 0.4,
                 cost_aware: bool = True,
                 expected_shape: tuple[int, int] | None = None, seed: int = 0,
                 solver_factory=None, inflation_radius_cells: float = 0.0,
                 inflation_cost: float = 0.9, search_iterations: int | None = None):
        if search_iterations is not None and search_iterations < 1:
            raise ValueError(f'search_iterations must be at least 1, got {search_iterations}')
        self.search_iterations = search_iterations
        self.range_cells = range_cells
        self.inflation_radius_cells = inflation_radius_cells
        self.inflation_cost = inflation_cost
        self.cost_weight = cost_weight
        self.free_first = free_first
        self.free_fraction = free_fraction
        self.cost_aware = cost_aware
        self.reserve_fraction = 0.25  # of the budget: the optimiser stops this early
        self.post_fraction = 0.1      # of the budget: the search stops this early
        self.expected_shape = expected_shape
        self.rng = np.random.default_rng(seed)
        self.solver_factory = solver_factory or rrtconnect_solver(range_cells)
        self.cost: np.ndarray | None = None
        self._tiers: dict[str, tuple[GridSpace, object]] = {}
        self._shape: tuple[int, int] | None = None

    @classmethod
    def from_params(cls, p, resolution_m: float) -> GridPlanner:
        """The interactive planner's planner from its parameters (attributes of ``p``).

        One place for the node and the offline scripts that judge a bag as the node would.
        """
        n = p.grid_size
        return cls(range_cells=p.range_cells, cost_weight=p.cost_weight,
                   free_first=p.free_first, expected_shape=(n, n), seed=p.seed,
                   inflation_radius_cells=p.inflation_radius_m / resolution_m,
                   inflation_cost=p.inflation_cost,
                   search_iterations=p.search_iterations or None)

    def set_map(self, cost: np.ndarray) -> None:
        """Validate and load a cost grid in [0, 1] (1 inoperable); ValueError on a bad grid."""
        grid = gg.inflate_inoperable(validate_grid(cost, self.expected_shape),
                                     self.inflation_radius_cells, self.inflation_cost)
        if grid.shape != self._shape:
            self._tiers = {}
            for name in ('free', 'operable'):
                space = GridSpace(grid.shape)
                self._tiers[name] = (space, self.solver_factory(space))
            self._shape = grid.shape
        self._labels = {}
        for name, traversable in (('free', grid <= 0.0), ('operable', grid < gg.INOPERABLE)):
            self._tiers[name][0].set_traversable(traversable)
            self._labels[name] = gg.component_labels(traversable)
        self.cost = grid

    def _endpoint_problem(self, p: np.ndarray) -> str:
        h, w = self.cost.shape
        if not (np.all(np.isfinite(p)) and 0.0 <= p[0] < w and 0.0 <= p[1] < h):
            return 'outside the map'
        if self.cost[int(p[1]), int(p[0])] >= gg.INOPERABLE:
            return 'in an inoperable cell'
        return ''

    def _refused_endpoints(self, start: np.ndarray, goal: np.ndarray,
                           t0: float) -> PlanResult | None:
        """The failure for a start or goal outside the map or in an inoperable cell, or None."""
        for name, p in (('start', start), ('goal', goal)):
            problem = self._endpoint_problem(p)
            if problem:
                return PlanResult(False, reason=f'{name} {problem}',
                                  solve_time_s=time.perf_counter() - t0)
        return None

    def plan(self, start, goal, time_limit_s: float) -> PlanResult:
        """Plan start -> goal (continuous cell coordinates) within time_limit_s seconds.

        With ``search_iterations`` set, time_limit_s is a wall-clock cap on top of it.
        """
        t0 = time.perf_counter()
        deadline = t0 + time_limit_s
        self._limit_s = time_limit_s
        if self.cost is None:
            return PlanResult(False, reason='no cost map loaded')
        start = np.asarray(start, dtype=float).reshape(2)
        goal = np.asarray(goal, dtype=float).reshape(2)
        refused = self._refused_endpoints(start, goal, t0)
        if refused is not None:
            return refused
        if not self._connected('operable', start, goal):
            return PlanResult(False, reason='no path: start and goal are not connected through '
                              'traversable cells', solve_time_s=time.perf_counter() - t0)
        tiers = ['operable']
        if self.free_first and self._connected('free', start, goal):
            tiers = ['free', 'operable']
        reasons = []
        for index, tier in enumerate(tiers):
            # keep post_fraction of the budget for shortening and the exact check
            remaining = deadline - self.post_fraction * time_limit_s - time.perf_counter()
            share = self.free_fraction if index < len(tiers) - 1 else 1.0
            iterations = self._tier_iterations(index, len(tiers))
            result = self._plan_tier(tier, start, goal, remaining * share, deadline, iterations)
            if result.success:
                result.solve_time_s = time.perf_counter() - t0
                return result
            reasons.append(f'{tier}: {result.reason}')
        return PlanResult(False, reason='; '.join(reasons), solve_time_s=time.perf_counter() - t0)

    def plan_straight(self, start, goal, via=None) -> PlanResult:
        """The straight segment start -> goal (through ``via``) when it crosses no inoperable cell.

        For a push leg, whose direction was chosen: a search may curve round the object and
        push it another way. A failure (reason says why) leaves the choice to ``plan``.
        """
        t0 = time.perf_counter()
        if self.cost is None:
            return PlanResult(False, reason='no cost map loaded')
        points = [start] + ([] if via is None else [via]) + [goal]
        path = np.array([np.asarray(p, dtype=float).reshape(2) for p in points])
        refused = self._refused_endpoints(path[0], path[-1], t0)
        if refused is not None:
            return refused
        result = self._finish('operable', path[0], path[-1], path)
        result.solve_time_s = time.perf_counter() - t0
        return result

    def _tier_iterations(self, index: int, tiers: int) -> int | None:
        """The iteration share of tier ``index`` of ``tiers`` (None: time budget only).

        free_fraction for the free tier, the rest for the operable one: a failed free search has
        spent all of its share.
        """
        if self.search_iterations is None:
            return None
        free = max(1, round(self.free_fraction * self.search_iterations))
        if tiers == 1:
            return self.search_iterations
        return free if index == 0 else max(1, self.search_iterations - free)

    def nearest_reachable(self, start: np.ndarray, goal: np.ndarray) -> np.ndarray | None:
        """Centre of the traversable cell nearest goal in start's component (None: start blocked).

        Where to head while the goal itself is not (yet) reachable on the map.
        """
        labels = self._labels['operable']
        h, w = labels.shape
        c, r = int(np.clip(start[0], 0, w - 1)), int(np.clip(start[1], 0, h - 1))
        if labels[r, c] < 0:
            return None
        rows, cols = np.nonzero(labels == labels[r, c])
        k = int(np.argmin((cols + 0.5 - goal[0]) ** 2 + (rows + 0.5 - goal[1]) ** 2))
        return np.array([cols[k] + 0.5, rows[k] + 0.5])

    def nearest_traversable(self, goal: np.ndarray) -> np.ndarray:
        """The point if it lies in a map cell below cost 1, else the nearest such cell's centre.

        For a perception target: an object's edge to touch it; for the end effector: the way
        into the map (arriving from outside it, or standing in a cell marked inoperable).
        """
        cost = self.cost
        h, w = cost.shape
        inside = 0.0 <= goal[0] < w and 0.0 <= goal[1] < h
        c, r = int(np.clip(goal[0], 0, w - 1)), int(np.clip(goal[1], 0, h - 1))
        if inside and cost[r, c] < 1.0:
            return goal
        if cost[r, c] < 1.0:
            return np.array([c + 0.5, r + 0.5])
        rows, cols = np.nonzero(cost < 1.0)
        if len(rows) == 0:
            return goal
        k = int(np.argmin((rows - r) ** 2 + (cols - c) ** 2))
        return np.array([cols[k] + 0.5, rows[k] + 0.5])

    def reachable(self, start: np.ndarray, goal: np.ndarray) -> bool:
        """Whether goal lies in a traversable cell of start's component (a plan can exist)."""
        if self.cost is None or self._endpoint_problem(goal):
            return False
        return not self._endpoint_problem(start) and self._connected('operable', start, goal)

    def _connected(self, tier: str, a: np.ndarray, b: np.ndarray) -> bool:
        """Whether the cells of a and b lie in one 4-connected component of the tier."""
        labels = self._labels[tier]
        la, lb = labels[int(a[1]), int(a[0])], labels[int(b[1]), int(b[0])]
        return bool(la >= 0 and la == lb)

    def _snap(self, space: GridSpace, p: np.ndarray) -> np.ndarray:
        """A valid planning end point for p: p itself, or its cell centre.

        The joining segment then stays inside p's own traversable cell.
        """
        if space.point_valid(p):
            return p
        return np.floor(p) + 0.5

    def _plan_tier(self, tier: str, start: np.ndarray, goal: np.ndarray, budget_s: float,
                   deadline: float, iterations: int | None = None) -> PlanResult:
        space, solver = self._tiers[tier]
        s, g = self._snap(space, start), self._snap(space, goal)
        if not (space.point_valid(s) and space.point_valid(g)):
            return PlanResult(False, reason='start or goal cell too narrow for this tier')
        if budget_s <= 0.0:
            # a loaded machine can spend the whole cap on the endpoint checks and the free tier
            return PlanResult(False, reason='wall-clock cap spent before the search began')
        if iterations is None:
            path, why = solver.solve(s, g, budget_s, deadline, self.cost)
        else:   # only OMPL's planners count iterations (OmplSolver)
            path, why = solver.solve(s, g, budget_s, deadline, self.cost, iterations=iterations)
        if path is None:
            return PlanResult(False, reason=why)
        # with counted iterations the optimiser's own bounds (max_iterations, patience) end it,
        # so the path does not depend on how much of the cap the search left
        opt_deadline = (math.inf if iterations is not None
                        else deadline - self.reserve_fraction * self._limit_s)
        shortcut = tier == 'operable' or solver.needs_shortcut
        if self.cost_aware and shortcut and time.perf_counter() < opt_deadline:
            weight = self.cost_weight if tier == 'operable' else 0.0
            optimiser = CostAwareOptimiser(self.cost, space.valid_grid, weight, self.rng)
            path = optimiser.optimise(path, opt_deadline)
        return self._finish(tier, start, goal, path)

    def _finish(self, tier: str, start: np.ndarray, goal: np.ndarray,
                path: np.ndarray) -> PlanResult:
        if not np.array_equal(path[0], start):
            path = np.vstack([start, path])
        if not np.array_equal(path[-1], goal):
            path = np.vstack([path, goal])
        bad = gg.path_first_blocked_segment(self.cost, path)
        if bad >= 0:
            return PlanResult(False, reason=f'exact check: segment {bad} touches a blocked cell')
        length, op_cost = gg.path_length_and_cost(self.cost, path)
        return PlanResult(True, path=path, tier=tier, length_cells=length,
                          operational_cost=op_cost)


@dataclass(frozen=True)
class Commitment:
    """When a fresh plan may replace the one being followed (hysteresis against thrashing).

    RRT-Connect answers every 20 ms with a different random path; followed as they come, paths
    through the clutter that alternate between sides of an object left the arm dithering on
    the spot for 30 s (E3 objects_10 seed 1: new plans via x = 0.43 and x = 0.66 in turn).
    The remainder of the last path is kept while it is still exactly clear, still ends at the
    same goal, starts within ``max_offset_cells`` of the arm, and the fresh path is not better
    by ``improvement`` (a fraction of J = length + cost_weight * operational cost).
    """

    cost_weight: float = 10.0
    improvement: float = 0.1
    max_offset_cells: float = 3.0


def path_objective(cost: np.ndarray, path: np.ndarray, cost_weight: float) -> float:
    """J = length + w * integral of operational cost along the path (cells)."""
    length, op_cost = gg.path_length_and_cost(cost, path)
    return length + cost_weight * op_cost


def path_remainder(path: np.ndarray, point: np.ndarray) -> tuple[np.ndarray, float]:
    """The polyline ahead of point's projection onto it (starting there), and point's offset."""
    a, b = path[:-1], path[1:]
    ab = b - a
    denom = np.maximum(np.sum(ab * ab, axis=1), 1e-18)
    t = np.clip(np.sum((point - a) * ab, axis=1) / denom, 0.0, 1.0)
    projections = a + t[:, None] * ab
    offsets = np.linalg.norm(point - projections, axis=1)
    k = int(np.argmin(offsets))
    return np.vstack([projections[k], path[k + 1:]]), float(offsets[k])


def committed_remainder(fresh: np.ndarray, last_path: np.ndarray | None, cost: np.ndarray,
                        commitment: Commitment) -> np.ndarray | None:
    """The rest of the last path, from fresh's start, when it is kept (Commitment), else None."""
    if last_path is None or len(last_path) < 2 or len(fresh) < 2:
        return None
    if np.linalg.norm(last_path[-1] - fresh[-1]) > 0.5:
        return None   # another goal
    rest, offset = path_remainder(last_path, fresh[0])
    if offset > commitment.max_offset_cells:
        return None
    # from the arm straight to the next vertex: a path that kept the projection as well would
    # gain a vertex every cycle (measured: 1,000-vertex paths and 0.5 s replans after 20 s)
    rest = np.vstack([fresh[0], rest[1:]])
    if not gg.path_is_clear(cost, rest):
        return None
    j_fresh = path_objective(cost, fresh, commitment.cost_weight)
    j_rest = path_objective(cost, rest, commitment.cost_weight)
    return rest if j_fresh > (1.0 - commitment.improvement) * j_rest else None


def choose_path(result: PlanResult | None, last_path: np.ndarray | None, cost: np.ndarray,
                allow_reuse: bool = True, commitment: Commitment | None = None
                ) -> tuple[np.ndarray | None, bool]:
    """(path to publish, last path kept?) after a replan: the fresh path, else the last one.

    With a commitment, the remainder of the last path stays while the fresh one is not clearly
    better (Commitment). When the replan fails, the last path is reused only while it is still
    exactly clear on the current map (a map that now puts an inoperable object across it must
    not be followed); None means hold.
    """
    if result is not None and result.success:
        kept = (committed_remainder(result.path, last_path, cost, commitment)
                if commitment is not None and allow_reuse else None)
        return (kept, True) if kept is not None else (result.path, False)
    if allow_reuse and last_path is not None and gg.path_is_clear(cost, last_path):
        return last_path, True
    return None, False
