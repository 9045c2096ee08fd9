"""The cost map's values: one table, in one place (as nav2_costmap_2d's cost_values.hpp).

/paip/cost_map is a nav_msgs/OccupancyGrid whose int8 cells mean:
    FREE (0)                 nothing there, or nothing known and configured as free
    OPERABLE_MIN..MAX (1-99) an object the arm may push: 1 + round(98 D), D = mean(theta/theta_max)
    INOPERABLE (100)         an object with a component of theta at its limit (D = 1), or fixed
    UNKNOWN (-1)             unseen and unpredicted, when configured as unknown
Every module and node converts D to a cell value through cost_from_d, and back through d_from_cost.
"""
from __future__ import annotations

import numpy as np

from paip_perception import operability

FREE = 0
OPERABLE_MIN = 1
OPERABLE_MAX = 99
INOPERABLE = 100
UNKNOWN = -1
OPERABLE_SPAN = OPERABLE_MAX - OPERABLE_MIN  # 98

THETA_MAX = (400.0, 400.0, 20.0)  # [k N/m, c N s/m, f N]: the arm's interaction limit


def operational_cost(theta: np.ndarray, theta_max: np.ndarray | None = None) -> float:
    """D of eq. 5 from theta alone: 1 when any component is at or beyond its limit.

    The rule is paip_perception.operability's, the one every package shares; the cost map
    itself goes by the pool's verdict (cost_model.object_cell_cost), which this reading of
    theta alone can contradict while an estimate is young.
    """
    theta = np.asarray(theta, dtype=float)
    theta_max = np.asarray(THETA_MAX if theta_max is None else theta_max, dtype=float)
    return operability.operational_cost(theta, theta_max,
                                        not operability.reaches_limit(theta, theta_max))


def cost_from_d(d: float) -> int:
    """Cell value of an object of operational cost D: 1 + round(98 D) below 1, 100 at D >= 1."""
    if not np.isfinite(d):
        raise ValueError(f'operational cost D must be finite, got {d}')
    if d >= 1.0:
        return INOPERABLE
    return OPERABLE_MIN + int(round(OPERABLE_SPAN * max(d, 0.0)))


def d_from_cost(value: int) -> float:
    """Inverse of cost_from_d for the planner: D of a cell value (free 0 -> 0, unknown -> nan)."""
    if value == UNKNOWN:
        return float('nan')
    if value == FREE:
        return 0.0
    if value >= INOPERABLE:
        return 1.0
    # 99 stands for D in [0.985, 1): keep it below 1 so that it stays operable
    return min((value - OPERABLE_MIN) / OPERABLE_SPAN, 1.0 - 0.25 / OPERABLE_SPAN)
