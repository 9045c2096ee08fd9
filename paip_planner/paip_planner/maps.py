"""Random operational-cost maps and start/goal queries for the planner benchmark (E1).

A map is a float32 grid in [0, 1]: random rectangles and ellipses covering about 45 % of the
cells, each with one operational cost, about 40 % of them inoperable (1), so about 19 % of the
cells are blocked (the "default" set of shared/notes). Queries join two free cells at least
``min_distance_cells`` apart that are connected through traversable cells (cost < 1, 4-connected),
so every query is solvable.
"""
from __future__ import annotations

import numpy as np

from paip_planner.grid_geometry import component_labels


def random_cost_map(rng: np.random.Generator, size: int = 100, coverage: float = 0.45,
                    inoperable_fraction: float = 0.4) -> np.ndarray:
    """One map: shapes are added until ``coverage`` of the cells is covered (overlaps take max)."""
    grid = np.zeros((size, size), dtype=np.float32)
    covered = np.zeros((size, size), dtype=bool)
    rows, cols = np.mgrid[0:size, 0:size] + 0.5
    while covered.mean() < coverage:
        cr, cc = rng.uniform(0, size, size=2)
        half_h, half_w = rng.uniform(2.0, 0.12 * size, size=2)
        if rng.random() < 0.5:
            mask = (np.abs(rows - cr) <= half_h) & (np.abs(cols - cc) <= half_w)
        else:
            mask = ((rows - cr) / half_h) ** 2 + ((cols - cc) / half_w) ** 2 <= 1.0
        value = 1.0 if rng.random() < inoperable_fraction else rng.uniform(0.05, 0.95)
        grid[mask] = np.maximum(grid[mask], value)
        covered |= mask
    return grid


def random_queries(rng: np.random.Generator, grid: np.ndarray, count: int = 4,
                   min_distance_cells: float = 50.0, max_tries: int = 2000) -> np.ndarray:
    """``count`` solvable (start col, start row, goal col, goal row) pairs on free cells."""
    labels = component_labels(grid < 1.0)
    free = np.argwhere(grid <= 0.0)  # (row, col)
    queries: list[list[int]] = []
    for _ in range(max_tries):
        if len(queries) == count:
            break
        a, b = free[rng.integers(len(free), size=2)]
        if np.hypot(*(a - b)) < min_distance_cells or labels[a[0], a[1]] != labels[b[0], b[1]]:
            continue
        queries.append([int(a[1]), int(a[0]), int(b[1]), int(b[0])])
    if len(queries) < count:
        raise RuntimeError('map has too few far-apart connected free cells')
    return np.array(queries, dtype=np.int32)


def generate_map_set(seed: int, count: int = 100, size: int = 100, queries_per_map: int = 4,
                     min_distance_cells: float = 50.0) -> tuple[np.ndarray, np.ndarray]:
    """(cost_maps float32 N x H x W, queries int32 N x Q x 4), reproducible from the seed."""
    rng = np.random.default_rng(seed)
    maps, queries = [], []
    while len(maps) < count:
        grid = random_cost_map(rng, size)
        try:
            q = random_queries(rng, grid, queries_per_map, min_distance_cells)
        except RuntimeError:
            continue
        maps.append(grid)
        queries.append(q)
    return np.stack(maps), np.stack(queries)
