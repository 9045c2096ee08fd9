"""Operability and operational cost of an object from its interaction features (paper eq. 5).

One place for the rule every package shares (docs/architecture.md): an object is inoperable
when any component of theta = [k, c, f] reaches theta_max; otherwise its cost is
D = mean(theta / theta_max) in [0, 1), and an inoperable object costs 1.
"""
from __future__ import annotations

import numpy as np

THETA_MAX_DEFAULT = (400.0, 400.0, 20.0)


def reaches_limit(theta: np.ndarray, theta_max: np.ndarray) -> bool:
    """True when any component is at or beyond its limit."""
    return bool(np.any(np.asarray(theta, float) >= np.asarray(theta_max, float)))


def operational_cost(theta: np.ndarray, theta_max: np.ndarray, operable: bool) -> float:
    """D = mean(clip(theta, 0) / theta_max), kept below 1 for operable objects; 1 otherwise."""
    if not operable:
        return 1.0
    ratio = np.clip(np.asarray(theta, float), 0.0, None) / np.asarray(theta_max, float)
    return float(min(np.mean(np.minimum(ratio, 1.0)), np.nextafter(1.0, 0.0)))
