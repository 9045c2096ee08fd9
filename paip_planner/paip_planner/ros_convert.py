"""Conversions between ROS messages and the planner's plain types (no node, no spinning here).

Kept apart from the node so the grid and pool conversions can be read and tested on their own.
"""
from __future__ import annotations

import math

import numpy as np

from paip_planner.motion_intent import PoolObject

OPERABLE_MIN, OPERABLE_MAX, INOPERABLE_VALUE, UNKNOWN_VALUE = 1, 99, 100, -1


def occupancy_to_cost(data, width: int, height: int, unknown_cost: float) -> np.ndarray:
    """OccupancyGrid data to a float grid in [0, 1], rows = y.

    Values: 0 free, 1 + round(98 D) operable, 100 inoperable, -1 unknown (``unknown_cost``).
    Raises ValueError on a wrong length or a value out of range.
    """
    values = np.asarray(data, dtype=np.int16)
    if values.size != width * height:
        raise ValueError(f'cost map has {values.size} cells, expected {width} x {height}')
    if values.size and (values.min() < UNKNOWN_VALUE or values.max() > INOPERABLE_VALUE):
        raise ValueError('cost map values must lie in [-1, 100]')
    grid = np.clip((values.astype(float) - 1.0) / 98.0, 0.0, 0.999)
    grid[values == 0] = 0.0
    grid[values == INOPERABLE_VALUE] = 1.0
    grid[values == UNKNOWN_VALUE] = unknown_cost
    return grid.reshape(height, width)


class GridFrame:
    """World (m) <-> continuous cell coordinates of the workspace grid."""

    def __init__(self, origin_xy: tuple[float, float], resolution_m: float):
        self.origin = np.asarray(origin_xy, dtype=float)
        self.resolution_m = float(resolution_m)

    def to_cells(self, xy: np.ndarray) -> np.ndarray:
        """World xy (..., 2) to cell coordinates (x = column, y = row)."""
        return (np.asarray(xy, dtype=float) - self.origin) / self.resolution_m

    def to_world(self, cells: np.ndarray) -> np.ndarray:
        """Cell coordinates (..., 2) to world xy."""
        return self.origin + np.asarray(cells, dtype=float) * self.resolution_m


def finite(*values: float) -> bool:
    """All values are finite numbers."""
    return all(math.isfinite(v) for v in values)


def pool_from_msg(msg) -> list[PoolObject]:
    """paip_msgs/ObjectArray to PoolObjects (objects with non-finite centroids are skipped)."""
    objects = []
    for o in msg.objects:
        if not finite(o.centroid.x, o.centroid.y):
            continue
        footprint = np.array([[p.x, p.y] for p in o.footprint.points], dtype=float).reshape(-1, 2)
        if len(footprint) and not np.all(np.isfinite(footprint)):
            footprint = np.zeros((0, 2))
        objects.append(PoolObject(int(o.id), int(o.state), np.array([o.centroid.x, o.centroid.y]),
                                  footprint, float(o.trace), bool(o.operable),
                                  np.array(o.theta, dtype=float),
                                  np.array([o.displacement.x, o.displacement.y])
                                  if finite(o.displacement.x, o.displacement.y) else np.zeros(2)))
    return objects
