"""The observed grid: what the skin has seen, rasterised into the shared workspace grid.

Values as nav_msgs/OccupancyGrid: -1 unseen, 0 seen free, 100 seen surface. It is the
partial observation GridTopoNet completes. Two layers:
- free: every cell a low proximity ray (origin at most sweep_max_z_m, below the shortest
  object) swept before its hit, or along its whole range when it hit nothing, and the cells
  the end effector itself has occupied (the arm being there proves no object is). Free
  evidence accumulates.
- surface: rasterised from the memory pool's object points, not from raw hits, so a pushed
  object's surface moves with it instead of leaving a stale trail. Surface wins over free.
Walls and the shelf are structure, not objects, and are not drawn (see memory_pool).
Everything is vectorised over rays and samples; nothing is written outside the grid.
"""
from __future__ import annotations

import numpy as np

from paip_perception.frames import ProximityScan
from paip_perception.workspace import Workspace

UNSEEN = -1
FREE = 0
SURFACE = 100


class ObservedGrid:
    """Free-space evidence plus surface points, as an int8 (height, width) grid."""

    def __init__(self, workspace: Workspace, sample_step_fraction: float = 0.5,
                 sweep_max_z_m: float = 0.14) -> None:
        self.workspace = workspace
        self.step_m = workspace.resolution_m * sample_step_fraction
        self.sweep_max_z_m = sweep_max_z_m
        self.free = np.zeros((workspace.height, workspace.width), dtype=bool)

    def reset(self) -> None:
        """Forget all free-space evidence."""
        self.free[:] = False

    def add_scan(self, scan: ProximityScan) -> int:
        """Mark the cells swept by the scan's low rays free; return how many samples landed.

        Only rays starting at most sweep_max_z_m above the shelf sweep: a higher ray can pass
        over a short object, and its cells are not free at the working height.
        """
        low = scan.origins[:, 2] <= self.sweep_max_z_m
        if not low.any():
            return 0
        ranges, hit = scan.ranges[low], scan.hit[low]
        # free up to half a cell short of a hit, so the hit cell itself is never cleared
        length = np.where(hit, np.maximum(ranges - self.step_m, 0.0), ranges)
        n_samples = int(np.ceil(scan.max_range_m / self.step_m)) + 1
        t = np.linspace(0.0, 1.0, n_samples)[None, :] * length[:, None]
        xy = scan.origins[low, None, :2] + scan.directions[low, None, :2] * t[..., None]
        return self.mark_free(xy.reshape(-1, 2))

    def mark_free(self, xy: np.ndarray) -> int:
        """Mark the cells of points (N, 2) free (those outside the grid are ignored)."""
        col, row, inside = self.workspace.cells(np.asarray(xy, float).reshape(-1, 2))
        self.free[row[inside], col[inside]] = True
        return int(inside.sum())

    def render(self, surface_xy: np.ndarray) -> np.ndarray:
        """The grid (height, width) int8: surface points as 100, free as 0, the rest -1."""
        grid = np.full(self.free.shape, UNSEEN, dtype=np.int8)
        grid[self.free] = FREE
        col, row, inside = self.workspace.cells(np.asarray(surface_xy, float).reshape(-1, 2))
        grid[row[inside], col[inside]] = SURFACE
        return grid
