"""Plain data the perception core consumes: checked sensor frames, free of any ROS type.

The node converts messages into these (through input_checks) and the benchmark builds them
straight from the in-process simulator, so both run the very same algorithm.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class ContactReading:
    """One skin unit in contact: world contact point, unit normal (object -> skin), force.

    velocity is the contact point's world velocity when the arm's kinematics gave it.
    """

    unit_id: int
    point: np.ndarray
    normal: np.ndarray
    force_n: float
    link_name: str = ''
    velocity: np.ndarray | None = None


@dataclass(frozen=True)
class TactileFrame:
    """All contacts at one sim instant."""

    stamp_s: float
    contacts: list[ContactReading] = field(default_factory=list)


@dataclass(frozen=True)
class EeState:
    """End-effector position and twist in world (the arm's J(q) q_dot at the EE)."""

    stamp_s: float
    position: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def point_velocity(self, point: np.ndarray) -> np.ndarray:
        """Velocity of a point rigidly attached to the EE link: v + omega x (p - p_ee)."""
        return self.velocity + np.cross(self.angular_velocity, np.asarray(point) - self.position)


@dataclass(frozen=True)
class ProximityScan:
    """Valid proximity rays of one cast; hit[i] is False when ray i saw nothing in range."""

    stamp_s: float
    origins: np.ndarray
    directions: np.ndarray
    ranges: np.ndarray
    hit: np.ndarray
    max_range_m: float

    @property
    def hit_points(self) -> np.ndarray:
        """World points where the rays that hit something ended, (M, 3)."""
        sel = self.hit
        return self.origins[sel] + self.directions[sel] * self.ranges[sel, None]
