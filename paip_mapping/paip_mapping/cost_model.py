"""The operational cost map (paper IV-C, eq. 5): geometry from GridTopoNet, cost from the pool.

Inputs are the observed grid (-1 unseen, 0 seen free, 100 seen surface), GridTopoNet's occupancy
probability for every cell, and the memory pool's objects (footprint polygons in world metres,
theta, state, operable). Rules, in order of trust:
  1. a seen free cell is free (the sensor saw through it);
  2. a seen surface cell is occupied, whatever the network says;
  3. a cell inside a pool object's footprint is occupied (the pool knows the object is there);
  4. an unseen cell is occupied when the predicted probability reaches `occupancy_threshold`.
Each occupied cell then takes the cost of the object it belongs to: the objects' footprints are
grown through connected occupied cells (4-neighbour steps, up to `association_radius_m`), so a
predicted blob that continues a known object's footprint is that object; where two objects reach
the same cell at the same step the higher cost wins (the conservative choice). Occupied cells
that no object reaches are an unmodelled object and get `unmodelled_prior_d`; so do the cells of
a pool object still UNMODELLED (no interaction yet). Unoccupied unseen cells are FREE or UNKNOWN
as configured. Values are those of cost_values.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from paip_bringup.stamp_guard import StampGuard  # noqa: F401 - part of this module's API
from paip_mapping import cost_values as cv
from paip_mapping.map_generator import polygon_mask
from paip_perception import operability

UNMODELLED_STATE = 0  # paip_msgs/InteractionObject.UNMODELLED

OBSERVED_UNSEEN = -1
OBSERVED_FREE = 0
OBSERVED_SURFACE = 100


@dataclass(frozen=True)
class GridGeometry:
    """Where the grid lies in `world`: cell (c, r) covers origin + [c, c+1) * resolution."""

    origin_x: float
    origin_y: float
    resolution: float
    width: int
    height: int

    def to_cells(self, xy: np.ndarray) -> np.ndarray:
        """World (N, 2) x, y in m -> (N, 2) continuous (row, col) in cells."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        return np.stack([(xy[:, 1] - self.origin_y) / self.resolution,
                         (xy[:, 0] - self.origin_x) / self.resolution], axis=1)

    def agrees_with(self, other: GridGeometry, tolerance: float = 1e-6) -> bool:
        """Same size, and origin and resolution within tolerance (m)."""
        return (self.width == other.width and self.height == other.height
                and abs(self.resolution - other.resolution) <= tolerance
                and abs(self.origin_x - other.origin_x) <= tolerance
                and abs(self.origin_y - other.origin_y) <= tolerance)




@dataclass(frozen=True)
class PoolObject:
    """The fields of one memory-pool object that the cost map needs."""

    id: int
    footprint_xy: np.ndarray  # (K, 2) world x, y in m
    theta: np.ndarray         # (3,) [k, c, f]
    state: int
    operable: bool


@dataclass(frozen=True)
class CostModelSettings:
    """The cost model's parameters (declared by the node with their ranges)."""

    occupancy_threshold: float = 0.5
    association_radius_m: float = 0.05
    unmodelled_prior_d: float = 0.5
    unseen_free_as_unknown: bool = False
    theta_max: tuple[float, float, float] = cv.THETA_MAX


@dataclass
class CostMapResult:
    """The cost grid (int8, row-major like OccupancyGrid) and what it was made of."""

    cost: np.ndarray
    occupied: np.ndarray
    assigned: np.ndarray
    object_costs: dict[int, int] = field(default_factory=dict)


def object_cell_cost(obj: PoolObject, settings: CostModelSettings) -> int:
    """The cell value of one pool object: 100 inoperable, prior if unmodelled, else 1 + 98 D.

    The pool's verdict rules, not theta read alone: an operable object whose young estimate
    has passed a limit keeps a D below 1, each component's share capped at 1
    (paip_perception.operability). Why: perception calls an estimate at its limit inoperable
    only once min_samples pairs or its confidence bound back it, and the map had turned such
    an object into 100 on its own (E3 objects_13 seed 7: a box touched at 2.3 N, below its
    4.8 N of friction, gave k 643 N/m from 7 pairs; the pool kept it operable, the map made
    the target's cell inoperable, and the planner gave the task up as UNREACHABLE at 12 s).
    """
    if not obj.operable:
        return cv.INOPERABLE
    theta = np.asarray(obj.theta, dtype=float)
    if obj.state == UNMODELLED_STATE or theta.shape != (3,) or not np.all(np.isfinite(theta)):
        return cv.cost_from_d(settings.unmodelled_prior_d)
    return cv.cost_from_d(
        operability.operational_cost(theta, np.asarray(settings.theta_max), operable=True))


def footprint_mask(obj: PoolObject, geometry: GridGeometry) -> np.ndarray:
    """Cells whose centres lie inside the footprint.

    A footprint too small or degenerate to hold a cell centre marks the cells under its
    vertices instead, so the object is still where it was touched.
    """
    mask = np.zeros((geometry.height, geometry.width), dtype=bool)
    cells = geometry.to_cells(obj.footprint_xy)
    cells = cells[np.all(np.isfinite(cells), axis=1)]
    if len(cells) == 0:
        return mask
    if len(cells) >= 3:
        r0, c0 = np.maximum(np.floor(cells.min(axis=0)).astype(int), 0)
        r1 = min(int(np.ceil(cells[:, 0].max())) + 1, geometry.height)
        c1 = min(int(np.ceil(cells[:, 1].max())) + 1, geometry.width)
        if r1 > r0 and c1 > c0:
            rows, cols = np.mgrid[r0:r1, c0:c1]
            mask[r0:r1, c0:c1] = polygon_mask(cells, rows + 0.5, cols + 0.5)
    if mask.any():
        return mask
    idx = np.floor(cells).astype(int)
    inside = ((idx[:, 0] >= 0) & (idx[:, 0] < geometry.height)
              & (idx[:, 1] >= 0) & (idx[:, 1] < geometry.width))
    mask[idx[inside, 0], idx[inside, 1]] = True
    return mask


def _grow_costs(field_: np.ndarray, occupied: np.ndarray, steps: int) -> np.ndarray:
    """Spread assigned costs (>= 0; -1 unassigned) through occupied cells.

    4-neighbour steps, taking the highest neighbouring cost, for `steps` steps or until nothing
    changes.
    """
    for _ in range(steps):
        best = np.full_like(field_, -1)
        best[1:] = np.maximum(best[1:], field_[:-1])
        best[:-1] = np.maximum(best[:-1], field_[1:])
        best[:, 1:] = np.maximum(best[:, 1:], field_[:, :-1])
        best[:, :-1] = np.maximum(best[:, :-1], field_[:, 1:])
        grow = (field_ < 0) & occupied & (best >= 0)
        if not grow.any():
            break
        field_ = np.where(grow, best, field_)
    return field_


def build_cost_map(observed: np.ndarray, predicted: np.ndarray, objects: list[PoolObject],
                   geometry: GridGeometry, settings: CostModelSettings = CostModelSettings()
                   ) -> CostMapResult:
    """The cost grid (height, width) int8 from observation, prediction and pool (see module)."""
    observed = np.asarray(observed).reshape(geometry.height, geometry.width)
    predicted = np.asarray(predicted, dtype=np.float32).reshape(observed.shape)
    field_ = np.full(observed.shape, -1, dtype=np.int16)
    footprints = np.zeros(observed.shape, dtype=bool)
    object_costs: dict[int, int] = {}
    for obj in objects:
        mask = footprint_mask(obj, geometry)
        value = object_cell_cost(obj, settings)
        object_costs[obj.id] = value
        field_[mask] = np.maximum(field_[mask], value)
        footprints |= mask
    seen_free = observed == OBSERVED_FREE
    occupied = ((observed == OBSERVED_SURFACE) | footprints
                | ((observed == OBSERVED_UNSEEN) & (predicted >= settings.occupancy_threshold)))
    occupied &= ~seen_free
    field_[~occupied] = -1
    steps = int(np.ceil(settings.association_radius_m / geometry.resolution))
    field_ = _grow_costs(field_, occupied, steps)
    assigned = field_ >= 0
    cost = np.full(observed.shape, cv.FREE, dtype=np.int8)
    if settings.unseen_free_as_unknown:
        cost[(observed == OBSERVED_UNSEEN) & ~occupied] = cv.UNKNOWN
    cost[assigned] = field_[assigned]
    cost[occupied & ~assigned] = cv.cost_from_d(settings.unmodelled_prior_d)
    return CostMapResult(cost=cost, occupied=occupied, assigned=assigned,
                         object_costs=object_costs)
