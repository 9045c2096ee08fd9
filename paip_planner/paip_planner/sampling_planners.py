"""Planners of the E1 benchmark that OMPL 2.0.1's Python bindings cannot give us as such.

The bindings bind no BiEST, and RRT-Connect / BIT* sample only through OMPL's own uniform state
sampler (StateSpace.setStateSamplerAllocator is unbound). So:
- ``PyRRTConnect``: RRT-Connect (Kuffner and LaValle) in Python, drawing from any sampler;
- ``PyBiEST``: bidirectional EST in Python: a node is picked with probability ~ 1/density of its
  neighbourhood (rejection on a bucket grid), expanded towards a sampler point, and joined to the
  other tree when within range;
- ``PyLazyBatchPlanner``: the core of BIT*'s first batches in Python: a batch of sampler points
  forms an implicit random geometric graph searched by A* (f = g + Euclidean h) with lazy edge
  checks, the batch doubled until solved or out of time.
All use the tier's conservative validity table (the same one OMPL's checker reads), with motions
checked every CHECK_SPACING_CELLS, so their paths are as exact as OMPL's. OMPL's own planners
(RRT-Connect, BIT*, PRM) are wrapped by ``omplsolver_factory``; PRM gets non-uniform samplers
through a ValidStateSampler allocator.
"""
from __future__ import annotations

import heapq
import math
import random
import time

import numpy as np

from paip_planner.planning_core import (CHECK_SPACING_CELLS, SUBDIV, GridSpace, OmplSolver,
                                        ompl_modules)
from paip_planner.samplers import Sampler, make_valid_state_sampler_class

CAPACITY = 50000


class PySolverBase:
    """Shared: the validity lookup, the motion check and the per-query sampler preparation."""

    needs_shortcut = True

    def __init__(self, space: GridSpace, sampler: Sampler, range_cells: float, seed: int = 0):
        self.space = space
        self.sampler = sampler
        self.range = range_cells
        self.random = random.Random(seed)
        self.valid = space.valid
        self.stride = SUBDIV * space.shape[1] + 1
        self._prepared = None

    def prepare(self, cost: np.ndarray, s: np.ndarray, g: np.ndarray) -> None:
        """Prepare the sampler once per query (both tiers share it)."""
        key = (id(cost), int(s[0]), int(s[1]), int(g[0]), int(g[1]))
        if key != self._prepared:
            self.sampler.prepare(cost, s, g)
            self._prepared = key

    def point_ok(self, x: float, y: float) -> bool:
        """The validity table's answer for one point."""
        return self.valid[int(y * SUBDIV) * self.stride + int(x * SUBDIV)]

    def motion_ok(self, ax: float, ay: float, bx: float, by: float) -> bool:
        """Checks states at most CHECK_SPACING_CELLS apart (b included, a assumed valid)."""
        dx, dy = bx - ax, by - ay
        n = int(math.hypot(dx, dy) / CHECK_SPACING_CELLS) + 1
        valid, stride = self.valid, self.stride
        for i in range(n, 0, -1):
            t = i / n
            if not valid[int((ay + t * dy) * SUBDIV) * stride + int((ax + t * dx) * SUBDIV)]:
                return False
        return True

    def steer(self, ax: float, ay: float, bx: float, by: float) -> tuple[float, float]:
        """b, or the point at distance ``range`` from a towards b."""
        d = math.hypot(bx - ax, by - ay)
        if d <= self.range:
            return bx, by
        f = self.range / d
        return ax + f * (bx - ax), ay + f * (by - ay)


class _Tree:
    """Nodes in preallocated numpy arrays (nearest neighbour is one vectorised argmin)."""

    def __init__(self, x: float, y: float):
        self.xy = np.empty((CAPACITY, 2))
        self.xy[0] = (x, y)
        self.parent = [-1]
        self.n = 1

    def add(self, x: float, y: float, parent: int) -> int:
        self.xy[self.n] = (x, y)
        self.parent.append(parent)
        self.n += 1
        return self.n - 1

    def nearest(self, x: float, y: float) -> int:
        d = self.xy[:self.n] - (x, y)
        return int(np.argmin(np.einsum('ij,ij->i', d, d)))

    def branch(self, i: int) -> list[tuple[float, float]]:
        out = []
        while i >= 0:
            out.append((float(self.xy[i, 0]), float(self.xy[i, 1])))
            i = self.parent[i]
        return out


def _join(tree_a: _Tree, ia: int, tree_b: _Tree, ib: int, a_is_start: bool) -> np.ndarray:
    path = tree_a.branch(ia)[::-1] + tree_b.branch(ib)
    return np.array(path if a_is_start else path[::-1])


class PyRRTConnect(PySolverBase):
    """RRT-Connect in Python with a pluggable sampler."""

    def solve(self, s, g, budget_s, deadline, cost):
        """(path, '') or (None, why not), as OmplSolver.solve."""
        self.prepare(cost, s, g)
        end = min(deadline, time.perf_counter() + budget_s)
        if self.motion_ok(s[0], s[1], g[0], g[1]):
            return np.array([s, g]), ''
        a, b = _Tree(*s), _Tree(*g)
        a_is_start = True
        while time.perf_counter() < end:
            qx, qy = self.sampler.sample()
            i = a.nearest(qx, qy)
            nx, ny = self.steer(a.xy[i, 0], a.xy[i, 1], qx, qy)
            if self.motion_ok(a.xy[i, 0], a.xy[i, 1], nx, ny):
                new = a.add(nx, ny, i)
                j = b.nearest(nx, ny)
                while True:  # connect: extend b towards the new node until reached or blocked
                    bx, by = b.xy[j, 0], b.xy[j, 1]
                    cx, cy = self.steer(bx, by, nx, ny)
                    if not self.motion_ok(bx, by, cx, cy):
                        break
                    j = b.add(cx, cy, j)
                    if cx == nx and cy == ny:
                        return _join(a, new, b, j, a_is_start)[:, :2], ''
            a, b, a_is_start = b, a, not a_is_start
        return None, 'no exact solution in time (Python RRT-Connect)'


class PyBiEST(PySolverBase):
    """Bidirectional EST in Python with a pluggable sampler (OMPL's BiEST is not bound)."""

    def solve(self, s, g, budget_s, deadline, cost):
        """(path, '') or (None, why not), as OmplSolver.solve."""
        self.prepare(cost, s, g)
        end = min(deadline, time.perf_counter() + budget_s)
        if self.motion_ok(s[0], s[1], g[0], g[1]):
            return np.array([s, g]), ''
        trees = [_Tree(*s), _Tree(*g)]
        cell = max(self.range / 2.0, 1.0)
        density = [{}, {}]
        for k in (0, 1):
            density[k][(int(trees[k].xy[0, 0] / cell), int(trees[k].xy[0, 1] / cell))] = 1
        k = 0
        rnd = self.random.random
        while time.perf_counter() < end:
            tree, other, dens = trees[k], trees[1 - k], density[k]
            while True:  # pick a node with probability proportional to 1 / local density
                i = int(rnd() * tree.n)
                key = (int(tree.xy[i, 0] / cell), int(tree.xy[i, 1] / cell))
                if rnd() * dens[key] < 1.0:
                    break
            qx, qy = self.sampler.sample()
            px, py = tree.xy[i, 0], tree.xy[i, 1]
            nx, ny = self.steer(px, py, qx, qy)
            if self.motion_ok(px, py, nx, ny):
                new = tree.add(nx, ny, i)
                key = (int(nx / cell), int(ny / cell))
                dens[key] = dens.get(key, 0) + 1
                j = other.nearest(nx, ny)
                ox, oy = other.xy[j, 0], other.xy[j, 1]
                if math.hypot(ox - nx, oy - ny) <= self.range and self.motion_ok(nx, ny, ox, oy):
                    return _join(tree, new, other, j, k == 0), ''
            k = 1 - k
        return None, 'no exact solution in time (Python BiEST)'


class PyLazyBatchPlanner(PySolverBase):
    """BIT*'s batch search in Python: lazy A* over a random geometric graph of sampler points."""

    first_batch = 150

    def solve(self, s, g, budget_s, deadline, cost):
        """(path, '') or (None, why not), as OmplSolver.solve."""
        self.prepare(cost, s, g)
        end = min(deadline, time.perf_counter() + budget_s)
        if self.motion_ok(s[0], s[1], g[0], g[1]):
            return np.array([s, g]), ''
        h, w = cost.shape
        points = [tuple(s), tuple(g)]
        batch = self.first_batch
        while time.perf_counter() < end:
            added = 0
            while added < batch and time.perf_counter() < end:
                x, y = self.sampler.sample()
                if self.point_ok(x, y):
                    points.append((x, y))
                    added += 1
            xy = np.array(points)
            radius = max(1.5, math.sqrt(12.0 * w * h / (math.pi * len(points))))
            path = self._lazy_astar(xy, radius, end)
            if path is not None:
                return path, ''
            batch *= 2
        return None, 'no exact solution in time (Python lazy batch search)'

    def _lazy_astar(self, xy: np.ndarray, radius: float, end: float) -> np.ndarray | None:
        goal = xy[1]
        h = np.hypot(xy[:, 0] - goal[0], xy[:, 1] - goal[1])
        best = {0: 0.0}
        parent = {0: -1}
        closed = set()
        queue = [(h[0], 0.0, 0, -1)]
        r2 = radius * radius
        while queue and time.perf_counter() < end:
            _, gv, v, p = heapq.heappop(queue)
            if v in closed:
                continue
            if p >= 0 and not self.motion_ok(xy[p, 0], xy[p, 1], xy[v, 0], xy[v, 1]):
                continue  # lazy edge check failed: v may still be reached another way
            closed.add(v)
            parent[v] = p
            if v == 1:
                out, i = [], 1
                while i >= 0:
                    out.append(xy[i])
                    i = parent[i]
                return np.array(out[::-1])
            d = xy - xy[v]
            d2 = np.einsum('ij,ij->i', d, d)
            for u in np.nonzero(d2 <= r2)[0].tolist():
                if u in closed:
                    continue
                gu = gv + math.sqrt(d2[u])
                if gu < best.get(u, math.inf):
                    best[u] = gu
                    heapq.heappush(queue, (gu + h[u], gu, u, v))
        return None


PY_PLANNERS = {'rrtconnect': PyRRTConnect, 'biest': PyBiEST, 'bitstar': PyLazyBatchPlanner}


def omplsolver_factory(planner: str, range_cells: float, sampler: Sampler | None = None):
    """Solver factory for OMPL's RRT-Connect, BIT* (first solution) or PRM (sampler hooked)."""
    keep = []

    def make(space: GridSpace) -> OmplSolver:
        _, og, _ = ompl_modules()
        if planner == 'rrtconnect':
            p = og.RRTConnect(space.si)
            p.setRange(range_cells)
        elif planner == 'bitstar':
            p = og.BITstar(space.si)
            p.setStopOnSolnImprovement(True)
        elif planner == 'prm':
            if sampler is not None:
                cls = make_valid_state_sampler_class()

                def allocate(si):
                    vss = cls(si, sampler)
                    keep.append(vss)
                    return vss
                keep.append(allocate)
                space.si.setValidStateSamplerAllocator(allocate)
            p = og.PRM(space.si)
        else:
            raise ValueError(f'no OMPL planner {planner!r}')
        solver = OmplSolver(space, p)
        solver.keep = keep
        return solver
    return make


class SampledOmplSolver(OmplSolver):
    """OmplSolver that prepares a sampler per query first (PRM with a non-uniform sampler)."""

    def __init__(self, inner: OmplSolver, sampler: Sampler):
        self.__dict__.update(inner.__dict__)
        self.sampler = sampler
        self._prepared = None

    def solve(self, s, g, budget_s, deadline, cost):
        """(path, '') or (None, why not), as OmplSolver.solve."""
        key = (id(cost), int(s[0]), int(s[1]), int(g[0]), int(g[1]))
        if key != self._prepared:
            self.sampler.prepare(cost, s, g)
            self._prepared = key
        return super().solve(s, g, budget_s, deadline, cost)
