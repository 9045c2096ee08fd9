"""The shared workspace grid of docs/architecture.md, as one small value type.

Every rasteriser and range check of the package goes through this class so that the cell
convention (cell (c, r) covers origin + [c, c+1) * res in x and origin + [r, r+1) * res in y,
row-major data index r * width + c) is written down once.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Workspace:
    """Axis-aligned workspace rectangle in the shelf plane and its square grid."""

    min_x_m: float = 0.30
    min_y_m: float = 0.05
    max_x_m: float = 0.85
    max_y_m: float = 0.60
    grid_size: int = 100

    def __post_init__(self) -> None:
        if not (self.max_x_m > self.min_x_m and self.max_y_m > self.min_y_m):
            raise ValueError('workspace max must exceed min on both axes')
        if self.grid_size < 1:
            raise ValueError('grid_size must be positive')

    @classmethod
    def from_lists(cls, min_xy: list[float], max_xy: list[float], grid_size: int) -> Workspace:
        """Build from the `workspace_min_xy` / `workspace_max_xy` / `grid_size` parameters."""
        if len(min_xy) != 2 or len(max_xy) != 2:
            raise ValueError('workspace_min_xy and workspace_max_xy need two values each')
        return cls(float(min_xy[0]), float(min_xy[1]), float(max_xy[0]), float(max_xy[1]),
                   int(grid_size))

    @property
    def resolution_m(self) -> float:
        """Cell edge (x extent / grid_size; the workspace is square in the shared convention)."""
        return (self.max_x_m - self.min_x_m) / self.grid_size

    @property
    def width(self) -> int:
        """Columns (x)."""
        return self.grid_size

    @property
    def height(self) -> int:
        """Rows (y): as many as fit the y extent at the x resolution."""
        return int(round((self.max_y_m - self.min_y_m) / self.resolution_m))

    def contains(self, xy: np.ndarray, margin_m: float = 0.0) -> np.ndarray:
        """Mask of points (..., 2) inside the rectangle shrunk by margin_m."""
        xy = np.asarray(xy, dtype=float)
        return ((xy[..., 0] >= self.min_x_m + margin_m) & (xy[..., 0] < self.max_x_m - margin_m)
                & (xy[..., 1] >= self.min_y_m + margin_m)
                & (xy[..., 1] < self.max_y_m - margin_m))

    def cells(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Column, row and in-bounds mask of points (..., 2); out-of-bounds cells are clipped."""
        xy = np.asarray(xy, dtype=float)
        res = self.resolution_m
        col = np.floor((xy[..., 0] - self.min_x_m) / res)
        row = np.floor((xy[..., 1] - self.min_y_m) / res)
        finite = np.isfinite(col) & np.isfinite(row)
        col = np.where(finite, col, -1).astype(np.int64)
        row = np.where(finite, row, -1).astype(np.int64)
        inside = finite & (col >= 0) & (col < self.width) & (row >= 0) & (row < self.height)
        return np.clip(col, 0, self.width - 1), np.clip(row, 0, self.height - 1), inside
