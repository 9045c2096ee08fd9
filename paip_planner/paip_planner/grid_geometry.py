"""Exact geometry on the cost grid: which cells a polyline crosses, and what crossing them costs.

Conventions (docs/architecture.md): continuous cell coordinates, x = column, y = row, cell (c, r)
covers [c, c+1) x [r, r+1). A segment is cut at every grid line it crosses (the parameters t of
the crossings, as in Amanatides-Woo, but computed for all lines at once with numpy); the piece
between two consecutive cuts lies in exactly one cell, found from its midpoint. The cut points
themselves are also assigned their cell (half-open rule), so a segment that only touches a
blocked cell at one point is still reported. A cut within CORNER_EPS of a grid corner reports
all four cells round the corner: there the crossings of the two lines are a rounding error
apart, and which of the cells a sliver of the segment lies in is rounding too (a property test
found a diagonal through (7, 3) whose sliver in cell (6, 2) no cut piece held). This is the
check every returned path must pass: sampled motion checks clip corners, this does not.
"""
from __future__ import annotations

import numpy as np

INOPERABLE = 1.0
CORNER_EPS = 1e-9   # cells: a cut this near a grid corner touches all four cells round it


def segment_cells(p0: np.ndarray, p1: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cells crossed by the segment p0 -> p1.

    Returns (piece_cells (K, 2) int [col, row], piece_lengths (K,), point_cells (M, 2) int): the
    cell of each piece between consecutive grid-line crossings with its length, and the cells of
    the crossing points and end points (for the half-open boundary rule).
    """
    p0 = np.asarray(p0, dtype=float)
    p1 = np.asarray(p1, dtype=float)
    d = p1 - p0
    ts = [np.array([0.0, 1.0])]
    for axis in (0, 1):
        if d[axis] != 0.0:
            lo, hi = sorted((p0[axis], p1[axis]))
            lines = np.arange(np.ceil(lo), np.floor(hi) + 1.0)
            ts.append((lines - p0[axis]) / d[axis])
    t = np.unique(np.clip(np.concatenate(ts), 0.0, 1.0))
    points = p0 + t[:, None] * d
    mids = p0 + (0.5 * (t[:-1] + t[1:]))[:, None] * d
    lengths = np.diff(t) * float(np.hypot(d[0], d[1]))
    keep = lengths > 0.0
    piece_cells = np.floor(mids[keep]).astype(np.int64)
    point_cells = np.floor(points).astype(np.int64)
    corner = np.abs(points - np.round(points)).max(axis=1) < CORNER_EPS
    if corner.any():
        c = np.round(points[corner]).astype(np.int64)
        around = np.array([[-1, -1], [-1, 0], [0, -1], [0, 0]], dtype=np.int64)
        point_cells = np.vstack([point_cells, (c[:, None, :] + around).reshape(-1, 2)])
    return piece_cells, lengths[keep], point_cells


def _lookup(cost: np.ndarray, cells: np.ndarray) -> np.ndarray:
    """Cost of each [col, row] cell; cells outside the grid count as inoperable."""
    h, w = cost.shape
    inside = (cells[:, 0] >= 0) & (cells[:, 0] < w) & (cells[:, 1] >= 0) & (cells[:, 1] < h)
    out = np.full(len(cells), INOPERABLE)
    out[inside] = cost[cells[inside, 1], cells[inside, 0]]
    return out


def segment_is_clear(cost: np.ndarray, p0: np.ndarray, p1: np.ndarray,
                     limit: float = INOPERABLE) -> bool:
    """True when no cell the segment touches has a cost at or above ``limit``."""
    pieces, _, points = segment_cells(p0, p1)
    return bool(np.all(_lookup(cost, pieces) < limit) and np.all(_lookup(cost, points) < limit))


def segment_cost(cost: np.ndarray, p0: np.ndarray, p1: np.ndarray) -> tuple[float, float]:
    """(length, integral of operational cost along the segment), both in cells."""
    pieces, lengths, _ = segment_cells(p0, p1)
    return float(lengths.sum()), float(np.dot(_lookup(cost, pieces), lengths))


def path_is_clear(cost: np.ndarray, path: np.ndarray, limit: float = INOPERABLE) -> bool:
    """True when no segment of the polyline touches a cell at or above ``limit``."""
    path = np.asarray(path, dtype=float)
    if len(path) == 1:
        return bool(_lookup(cost, np.floor(path).astype(np.int64))[0] < limit)
    return all(segment_is_clear(cost, path[i], path[i + 1], limit) for i in range(len(path) - 1))


def path_first_blocked_segment(cost: np.ndarray, path: np.ndarray) -> int:
    """Index of the first segment that touches an inoperable cell, or -1."""
    for i in range(len(path) - 1):
        if not segment_is_clear(cost, path[i], path[i + 1]):
            return i
    return -1


def path_length_and_cost(cost: np.ndarray, path: np.ndarray) -> tuple[float, float]:
    """(length, integral of operational cost) of the polyline, in cells."""
    total_length = 0.0
    total_cost = 0.0
    for i in range(len(path) - 1):
        length, op_cost = segment_cost(cost, path[i], path[i + 1])
        total_length += length
        total_cost += op_cost
    return total_length, total_cost


def component_labels(traversable: np.ndarray) -> np.ndarray:
    """4-connected component label of each traversable cell (-1 elsewhere).

    Runs of traversable cells per row are united with the overlapping runs of the next row
    (union-find over runs), so the Python work scales with the number of runs, not cells:
    about a millisecond on a 100 x 100 map.
    """
    h, w = traversable.shape
    padded = np.zeros((h, w + 2), dtype=np.int8)
    padded[:, 1:-1] = traversable
    edges = np.diff(padded, axis=1)
    rows_s, cols_s = np.nonzero(edges == 1)
    _, cols_e = np.nonzero(edges == -1)  # same row order, run [start, end)
    n = len(rows_s)
    parent = list(range(n))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    row_first = np.searchsorted(rows_s, np.arange(h + 1)).tolist()
    starts, ends = cols_s.tolist(), cols_e.tolist()
    for r in range(h - 1):
        i, i_end = row_first[r], row_first[r + 1]
        j, j_end = row_first[r + 1], row_first[r + 2]
        while i < i_end and j < j_end:
            if starts[i] < ends[j] and starts[j] < ends[i]:
                a, b = find(i), find(j)
                if a != b:
                    parent[b] = a
            if ends[i] < ends[j]:
                i += 1
            else:
                j += 1
    labels = np.full((h, w), -1, dtype=np.int32)
    roots = [find(i) for i in range(n)]
    for k in range(n):
        labels[rows_s[k], starts[k]:ends[k]] = roots[k]
    return labels


def inflate_inoperable(cost: np.ndarray, radius_cells: float, inflated_cost: float) -> np.ndarray:
    """``cost`` with the cells near inoperable ones raised to ``inflated_cost`` (a copy).

    Cells within radius_cells of an inoperable cell cost at least inflated_cost (below 1: still
    traversable), as Nav2's inflation layer grows obstacles. Why: the planner moves the end
    effector as a point, but the wrist around it is about 5 cm in radius and met inoperable
    objects beside a free path (the Fig. 8 water bottle pinned the wrist for 100 s while the
    point path passed 2 cm from it). Inflated cells are left to the
    operable tier and cost what a heavy push costs, so a clear path is preferred where one
    exists, and the cell stays reachable where none does (a target close to a fixed object).
    """
    inoperable = cost >= INOPERABLE
    r = int(np.floor(radius_cells))
    if r <= 0 or not inoperable.any():
        return cost
    near = np.zeros_like(inoperable)
    h, w = cost.shape
    for dr in range(-r, r + 1):
        for dc in range(-r, r + 1):
            if dr * dr + dc * dc > radius_cells * radius_cells:
                continue
            near[max(dr, 0):h + min(dr, 0), max(dc, 0):w + min(dc, 0)] |= \
                inoperable[max(-dr, 0):h + min(-dr, 0), max(-dc, 0):w + min(-dc, 0)]
    out = cost.copy()
    grow = near & ~inoperable
    out[grow] = np.maximum(out[grow], inflated_cost)
    return out


def arm_reach_floor(clearance_m: np.ndarray, least_clearance_m: float) -> np.ndarray:
    """Cost floor from the arm's clearance map: INOPERABLE below the least clearance, else 0.

    Why: the planner moves the end effector as a point, and near the side walls the elbow
    (lbr_iiwa_link_3, about 0.5 m up) met them at 90 to 245 N while the point path was clear
    (paip_control.reachability measures where). An 8 cm priced band along the walls did not
    stop it: the elbow reaches the left wall with the end effector 10 cm from it. Forbidden
    cells are walls to every planner; inflation then keeps PaiP's paths off their border.
    """
    return np.where(clearance_m < least_clearance_m, INOPERABLE, 0.0)
