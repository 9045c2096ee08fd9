"""Contact-force supervision: slow down, stop and back off before the skin is overloaded.

The e-skin exists so that contact never becomes catastrophic. The force the arm exerts grows
with how far the reference has run ahead of a blocked end effector (K times that distance), so
the supervisor acts on the reference: between ``slowdown_fraction`` and ``backoff_fraction`` of
``force_limit_n`` the reference's speed falls linearly to zero, and at ``backoff_fraction`` the
reference stops and moves away from the contact (along the contact normal, which points from
the object into the skin, or backwards along the path when the normal is nearly vertical) until
the force has dropped below ``resume_fraction`` of the limit and it has backed off at least
``backoff_distance_m``. Acting below the limit leaves margin for the force the arm's momentum
adds in the cycles the stop takes.
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import Sequence

import numpy as np


class ControlState(StrEnum):
    """What the controller is doing, as reported on diagnostics."""

    HOLD = 'HOLD'          # no plan, plan empty or stale, or at the end of the plan
    TRACK = 'TRACK'        # following the plan
    BACKOFF = 'BACKOFF'    # contact force too high: moving away from the contact
    STOPPED = 'STOPPED'    # no valid joint state: no command is published


@dataclass(frozen=True)
class Contact:
    """The strongest contact on the skin at one instant."""

    force_n: float
    normal: np.ndarray      # (3,) unit normal, from the object into the skin (zeros: none)


NO_CONTACT = Contact(0.0, np.zeros(3))


def strongest_contact(forces_n: Sequence[float], normals: Sequence[Sequence[float]]) -> Contact:
    """The contact with the largest normal force; readings that are not finite are ignored."""
    best = NO_CONTACT
    for force, normal in zip(forces_n, normals):
        n = np.asarray(normal, dtype=float)
        if not np.isfinite(force) or not np.all(np.isfinite(n)) or force < 0.0:
            continue
        if force > best.force_n:
            best = Contact(float(force), n)
    return best


@dataclass(frozen=True)
class SafetyConfig:
    """Thresholds of the supervisor (fractions of force_limit_n)."""

    force_limit_n: float = 15.0
    slowdown_fraction: float = 0.4
    backoff_fraction: float = 0.8
    resume_fraction: float = 0.4
    backoff_speed_m_s: float = 0.05
    backoff_distance_m: float = 0.01


@dataclass(frozen=True)
class SafetyAction:
    """What the reference must do this cycle."""

    backing_off: bool
    speed_scale: float              # scale of the cruise speed in [0, 1] while not backing off
    displacement: np.ndarray        # (2,) move of the reference this cycle (along the normal)
    retreat_m: float                # distance to move backwards along the path this cycle


class ContactSupervisor:
    """Hysteresis between tracking and backing off, driven by the strongest contact force."""

    def __init__(self, config: SafetyConfig) -> None:
        self.config = config
        self.backing_off = False
        self._backed_off_m = 0.0
        self.peak_force_n = 0.0

    def step(self, contact: Contact, dt_s: float) -> SafetyAction:
        """Update with this cycle's strongest contact and say what the reference must do."""
        cfg = self.config
        force = contact.force_n
        self.peak_force_n = max(self.peak_force_n, force)
        if not self.backing_off and force >= cfg.backoff_fraction * cfg.force_limit_n:
            self.backing_off = True
            self._backed_off_m = 0.0
        if self.backing_off and (force < cfg.resume_fraction * cfg.force_limit_n
                                 and self._backed_off_m >= cfg.backoff_distance_m):
            self.backing_off = False
        if not self.backing_off:
            return SafetyAction(False, self._speed_scale(force), np.zeros(2), 0.0)
        step_m = cfg.backoff_speed_m_s * dt_s
        self._backed_off_m += step_m
        normal_xy = contact.normal[:2]
        norm = float(np.linalg.norm(normal_xy))
        if force > 0.0 and norm > 0.3:
            return SafetyAction(True, 0.0, step_m * normal_xy / norm, 0.0)
        return SafetyAction(True, 0.0, np.zeros(2), step_m)

    def _speed_scale(self, force_n: float) -> float:
        cfg = self.config
        low = cfg.slowdown_fraction * cfg.force_limit_n
        high = cfg.backoff_fraction * cfg.force_limit_n
        if force_n <= low:
            return 1.0
        if high <= low:
            return 0.0
        return float(np.clip((high - force_n) / (high - low), 0.0, 1.0))
