"""Plane polygons of the memory pool: inside tests and distances to paths (world, m)."""
from __future__ import annotations

import numpy as np


def points_in_polygon(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Even-odd rule for many points (N, 2); all False for polygons of fewer than 3 vertices."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    inside = np.zeros(len(points), dtype=bool)
    if len(polygon) < 3:
        return inside
    x, y = points[:, 0], points[:, 1]
    edge_to = np.asarray(polygon, dtype=float)
    edge_from = np.roll(edge_to, 1, axis=0)
    # every edge against every point at once (edges, points): the push chooser calls this
    # for every sampled shift of every candidate push
    x0, y0 = edge_from[:, 0, None], edge_from[:, 1, None]
    x1, y1 = edge_to[:, 0, None], edge_to[:, 1, None]
    crosses = (y0 > y) != (y1 > y)
    with np.errstate(divide='ignore', invalid='ignore'):
        x_at = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
    return np.logical_xor.reduce(crosses & (x < x_at), axis=0)


def point_in_polygon(point: np.ndarray, polygon: np.ndarray) -> bool:
    """Even-odd rule; False for polygons of fewer than three vertices."""
    return bool(points_in_polygon(point, polygon)[0])


def _point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances from points p (..., 2) to segments a-b (..., 2), broadcast."""
    ab = b - a
    denom = np.maximum(np.sum(ab * ab, axis=-1), 1e-18)
    t = np.clip(np.sum((p - a) * ab, axis=-1) / denom, 0.0, 1.0)
    return np.linalg.norm(p - (a + t[..., None] * ab), axis=-1)


def box_distance(point: np.ndarray, polygon: np.ndarray) -> float:
    """Distance from a point to the polygon's axis-aligned bounding box.

    A lower bound of the distance to the polygon itself: the exact test is skipped on
    polygons whose box is already too far.
    """
    if len(polygon) == 0:
        return float('inf')
    lo, hi = polygon.min(axis=0), polygon.max(axis=0)
    return float(np.linalg.norm(np.maximum(np.maximum(lo - point, point - hi), 0.0)))


def polyline_polygon_distance(path: np.ndarray, polygon: np.ndarray) -> float:
    """Smallest distance between a polyline and a closed polygon (0 when they meet or overlap)."""
    if len(path) == 0 or len(polygon) == 0:
        return float('inf')
    if any(point_in_polygon(p, polygon) for p in path):
        return 0.0
    if len(path) == 1:
        path = np.vstack([path, path])
    a, b = path[:-1][:, None, :], path[1:][:, None, :]
    c, d = polygon[None, :, :], np.roll(polygon, -1, axis=0)[None, :, :]

    def cross(u, v):
        return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]
    d1, d2 = cross(b - a, c - a), cross(b - a, d - a)
    d3, d4 = cross(d - c, a - c), cross(d - c, b - c)
    if np.any((d1 * d2 < 0) & (d3 * d4 < 0)):
        return 0.0
    distances = np.minimum.reduce([
        _point_segment_distance(c, a, b), _point_segment_distance(d, a, b),
        _point_segment_distance(a, c, d), _point_segment_distance(b, c, d)])
    return float(distances.min())


def cells_inside(polygon_cells: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Mask (rows = y) of the cells whose centres lie inside a polygon in cell coordinates."""
    h, w = shape
    cols, rows = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    centres = np.stack([cols.ravel(), rows.ravel()], axis=1)
    return points_in_polygon(centres, polygon_cells).reshape(h, w)
