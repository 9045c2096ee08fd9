"""Model-based baseline (paper ref. [37]): artificial potential field on the cost map, no pushing.

The planner knows nothing about interaction: every object cell of the cost map (cost > 0, and
unknown cells when configured) is an obstacle. The field is the classical one (Khatib):

- attractive: quadratic within ``quadratic_radius`` of the goal, conic beyond (bounded gradient),
  U_att = k_att d^2 / 2, or k_att (r d - r^2 / 2) for d > r;
- repulsive: U_rep = k_rep (1/rho - 1/rho0)^2 / 2 for rho < rho0, rho = distance from the cell
  centre to the nearest obstacle cell's boundary (exact Euclidean distance transform);
- inside an obstacle: above every free value, decreasing towards free space, so a start that is
  already in contact escapes by the shortest way and a free descent never enters an object.

The path is discrete steepest descent on the 8-neighbourhood (no diagonal squeeze between two
obstacle cells): each step goes to the neighbour of lowest potential. Descent ends at the goal
(within ``goal_tolerance`` cells), or in a cell with no lower neighbour: a local minimum, which
is the method's known failure and is reported as such, with the partial path to it. A goal cell
inside an object fails at once: the baseline cannot reach what it may not touch (the paper: both
baselines fail when the target is occupied by a movable object).

Coordinates are continuous cell coordinates (x = column, y = row), as in paip_planner.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from paip_planner import grid_geometry as gg

# 8-neighbourhood steps (dc, dr); diagonals are checked against their two orthogonal cells.
_STEPS = ((1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1))
_CHUNK_ELEMENTS = 4_000_000


@dataclass(frozen=True)
class ApfConfig:
    """Gains and limits of the field; distances in cells (the node converts from metres)."""

    attractive_gain: float = 1.0          # k_att, per cell^2
    quadratic_radius: float = 10.0        # r: quadratic attraction within, conic beyond, cells
    repulsive_gain: float = 200.0         # k_rep
    influence_distance: float = 6.0       # rho0, cells
    goal_tolerance: float = 1.5           # descent success radius around the goal, cells
    unknown_is_obstacle: bool = False     # treat -1 cells as objects
    border_is_obstacle: bool = True       # the map edge repels (cabinet walls)
    shortcut: bool = True                 # string-pull the descent path where it stays clear
    shortcut_clearance: float = 1.0       # shortcuts keep this far from obstacle cells, cells
    max_steps: int = 0                    # 0: 4 (H + W)


@dataclass
class ApfResult:
    """One query. ``success``: the path reaches the goal; else ``path`` ends where it stuck."""

    success: bool
    path: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    reason: str = ''
    stuck_at: tuple[float, float] | None = None
    steps: int = 0
    solve_time_s: float = 0.0


def squared_distance_transform(mask: np.ndarray) -> np.ndarray:
    """Exact squared Euclidean distance (cells) from every cell centre to the nearest True cell.

    Separable and exact: the squared distance splits into a column pass and a row pass, each a
    brute-force minimum over one axis done with numpy broadcasting (in chunks to bound memory).
    All inf when the mask is empty. Why not scipy: it is not installed in this workspace.
    """
    f = np.where(mask, 0.0, np.inf)
    f = _min_plus_square(f, axis=0)
    return _min_plus_square(f, axis=1)


def _min_plus_square(f: np.ndarray, axis: int) -> np.ndarray:
    """out[i] = min_j ((i - j)^2 + f[j]) along ``axis``."""
    g = np.moveaxis(f, axis, 0)
    n = g.shape[0]
    idx = np.arange(n, dtype=float)
    sq = (idx[:, None] - idx[None, :]) ** 2            # (i, j)
    out = np.empty_like(g)
    chunk = max(1, _CHUNK_ELEMENTS // (n * n))
    for start in range(0, g.shape[1], chunk):
        block = g[:, start:start + chunk]               # (j, k)
        out[:, start:start + chunk] = np.min(sq[:, :, None] + block[None, :, :], axis=1)
    return np.moveaxis(out, 0, axis)


def obstacle_mask(grid: np.ndarray, unknown_is_obstacle: bool) -> np.ndarray:
    """Object cells of an OccupancyGrid array: cost > 0 (operable or not), unknown if asked."""
    grid = np.asarray(grid)
    mask = grid > 0
    if unknown_is_obstacle:
        mask |= grid < 0
    return mask


def repulsive_field(obstacles: np.ndarray, cfg: ApfConfig
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(repulsive potential, distance to the nearest obstacle boundary, depth inside objects).

    Depends on the map only, so the planner computes it once per map, not once per query.
    """
    mask = np.pad(obstacles, 1, constant_values=cfg.border_is_obstacle)
    dist = np.sqrt(squared_distance_transform(mask))[1:-1, 1:-1]
    rho = np.maximum(dist - 0.5, 0.05)                  # from the cell centre to the boundary
    inv = np.where(rho < cfg.influence_distance, 1.0 / rho - 1.0 / cfg.influence_distance, 0.0)
    depth = (np.sqrt(squared_distance_transform(~obstacles)) if obstacles.any()
             else np.zeros(obstacles.shape))
    return 0.5 * cfg.repulsive_gain * inv * inv, dist, depth


def potential_field(obstacles: np.ndarray, goal: np.ndarray, cfg: ApfConfig,
                    repulsive: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
                    ) -> tuple[np.ndarray, np.ndarray]:
    """(potential H x W, distance to the nearest obstacle boundary H x W), in cells."""
    h, w = obstacles.shape
    u_rep, dist, depth = repulsive if repulsive is not None else repulsive_field(obstacles, cfg)
    rows, cols = np.mgrid[0:h, 0:w] + 0.5
    d = np.hypot(cols - goal[0], rows - goal[1])
    r = cfg.quadratic_radius
    u_att = np.where(d <= r, 0.5 * d * d, r * d - 0.5 * r * r) * cfg.attractive_gain
    u = u_att + u_rep
    if obstacles.any():
        free_max = float(u[~obstacles].max()) if (~obstacles).any() else 0.0
        u = np.where(obstacles, free_max + 1.0 + depth * (1.0 + u_att.max()) + u_att, u)
    return u, dist


def descend(u: np.ndarray, obstacles: np.ndarray, start_cell: tuple[int, int],
            goal: np.ndarray, tolerance: float, max_steps: int
            ) -> tuple[list[tuple[int, int]], str]:
    """Steepest descent from a cell; (cells visited, '' | 'local minimum' | 'step limit')."""
    h, w = u.shape
    c, r = start_cell
    cells = [(c, r)]
    u_list = u.tolist()
    obs = obstacles.tolist()
    for _ in range(max_steps):
        if math.hypot(c + 0.5 - goal[0], r + 0.5 - goal[1]) <= tolerance:
            return cells, ''
        best, best_u = None, u_list[r][c]
        inside = obs[r][c]
        for dc, dr in _STEPS:
            nc, nr = c + dc, r + dr
            if not (0 <= nc < w and 0 <= nr < h):
                continue
            if dc and dr and not inside and (obs[r][nc] or obs[nr][c]):
                continue
            if u_list[nr][nc] < best_u:
                best, best_u = (nc, nr), u_list[nr][nc]
        if best is None:
            return cells, 'local minimum'
        c, r = best
        cells.append(best)
    return cells, 'step limit'


def simplify(path: np.ndarray, blocked: np.ndarray) -> np.ndarray:
    """Drop collinear points, then pull the string forward where segments stay clear."""
    if len(path) <= 2:
        return path
    d = np.diff(path, axis=0)
    turn = np.abs(d[1:, 0] * d[:-1, 1] - d[1:, 1] * d[:-1, 0]) > 1e-9
    path = np.vstack([path[:1], path[1:-1][turn], path[-1:]])
    cost = blocked.astype(float)
    out = [path[0]]
    i = 0
    while i < len(path) - 1:
        j = i + 1
        while j + 1 < len(path) and gg.segment_is_clear(cost, path[i], path[j + 1]):
            j += 1
        out.append(path[j])
        i = j
    return np.array(out)


class ApfPlanner:
    """Potential-field planner over an OccupancyGrid-valued array (0 free .. 100, -1 unknown)."""

    def __init__(self, cfg: ApfConfig | None = None):
        self.cfg = cfg or ApfConfig()
        self.grid: np.ndarray | None = None
        self.obstacles: np.ndarray | None = None
        self._repulsive: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    def set_map(self, grid: np.ndarray) -> None:
        """Load a cost grid (values as in nav_msgs/OccupancyGrid); ValueError when malformed."""
        grid = np.asarray(grid)
        if grid.ndim != 2 or min(grid.shape) < 2:
            raise ValueError(f'cost grid must be 2-D with at least 2 x 2 cells, got {grid.shape}')
        if grid.min() < -1 or grid.max() > 100:
            raise ValueError('cost grid values must lie in -1..100')
        self.grid = grid.astype(np.int16)
        self.obstacles = obstacle_mask(self.grid, self.cfg.unknown_is_obstacle)
        self._repulsive = repulsive_field(self.obstacles, self.cfg)

    def plan(self, start, goal) -> ApfResult:
        """Plan start -> goal (continuous cell coordinates)."""
        t0 = time.perf_counter()
        result = self._plan(np.asarray(start, float).reshape(2),
                            np.asarray(goal, float).reshape(2))
        result.solve_time_s = time.perf_counter() - t0
        return result

    def _plan(self, start: np.ndarray, goal: np.ndarray) -> ApfResult:
        if self.grid is None:
            return ApfResult(False, reason='no cost map loaded')
        h, w = self.grid.shape
        if not np.all(np.isfinite(start)):
            return ApfResult(False, reason='start outside the map (not finite)')
        if not (np.all(np.isfinite(goal)) and 0.0 <= goal[0] < w and 0.0 <= goal[1] < h):
            return ApfResult(False, reason='goal outside the map')
        gc, gr = int(goal[0]), int(goal[1])
        if self.obstacles[gr, gc]:
            value = int(self.grid[gr, gc])
            return ApfResult(False, reason=f'goal inside an object (cost {value}): the '
                             'model-based planner does not push')
        cfg = self.cfg
        u, dist = potential_field(self.obstacles, goal, cfg, self._repulsive)
        max_steps = cfg.max_steps or 4 * (h + w)
        # An end effector just outside the map (the open front) descends from its nearest cell.
        start_cell = (int(np.clip(start[0], 0, w - 1)), int(np.clip(start[1], 0, h - 1)))
        cells, failure = descend(u, self.obstacles, start_cell, goal, cfg.goal_tolerance,
                                 max_steps)
        centres = np.array(cells, dtype=float) + 0.5
        path = np.vstack([start, centres[1:]]) if len(centres) > 1 else start[None, :]
        if failure:
            end = tuple(float(v) for v in path[-1])
            return ApfResult(False, path=path, reason=f'{failure} at cell {cells[-1]}',
                             stuck_at=end, steps=len(cells) - 1)
        path = np.vstack([path, goal])
        if cfg.shortcut:
            blocked = self.obstacles | (dist < cfg.shortcut_clearance + 0.5)
            path = np.vstack([path[:1], simplify(path[1:], blocked)])
        return ApfResult(True, path=_dedupe(path), steps=len(cells) - 1)


def _dedupe(path: np.ndarray) -> np.ndarray:
    """Drop consecutive duplicate points."""
    keep = np.ones(len(path), dtype=bool)
    keep[1:] = np.any(np.abs(np.diff(path, axis=0)) > 1e-9, axis=1)
    return path[keep]
