"""Sanity checks on sensor input: drop what cannot be trusted and say why.

Real e-skins and simulators both produce NaN readings, truncated arrays and stamps from before
a restart. None of that may crash the estimator or poison theta, so every frame passes through
these checks first; each returns the usable part and a Counter of drop reasons that the node
turns into throttled warnings.
"""
from __future__ import annotations

from collections import Counter
from typing import Sequence

import numpy as np

from paip_bringup.stamp_guard import StampGuard  # noqa: F401 - part of this module's API
from paip_perception.frames import ContactReading, EeState, ProximityScan, TactileFrame
from paip_perception.workspace import Workspace

# Drop reasons the message contract itself foresees: ProximityArray says readings below
# min_range_m are not trusted, and a skin pressed against an object gives them by the
# thousand an episode (14 s4 of E3: about 1,000, 0.1 % of the rays). They are dropped and
# counted like the rest, but they are no fault of the sender, so the node does not warn.
EXPECTED_DROPS = frozenset({'below_min_range'})


def _finite(*arrays: np.ndarray) -> np.ndarray:
    """Row mask: all values finite in every array (rows along axis 0)."""
    mask = np.ones(len(arrays[0]), dtype=bool)
    for a in arrays:
        a = np.asarray(a, dtype=float)
        mask &= np.isfinite(a.reshape(len(a), -1)).all(axis=1)
    return mask


def check_proximity(stamp_s: float, unit_ids: Sequence[int], origins: Sequence[float],
                    directions: Sequence[float], ranges: Sequence[float], min_range_m: float,
                    max_range_m: float, workspace: Workspace, reach_margin_m: float = 0.5,
                    ) -> tuple[ProximityScan | None, Counter]:
    """Validate a flat ProximityArray; return the scan of valid rays (or None) and drop reasons.

    Rays whose origin lies farther than reach_margin_m from the workspace cannot describe it
    and are dropped as out of workspace; their hits are not trusted either. Hits outside the
    workspace (walls, back panel) stay in the scan (they still sweep free space inside) but
    are not marked as hits. Readings in [0, min_range_m) count as ``below_min_range`` (see
    EXPECTED_DROPS); negative ones and those beyond max_range_m as ``range_out_of_limits``.
    """
    reasons: Counter = Counter()
    origins = np.asarray(origins, dtype=float)
    directions = np.asarray(directions, dtype=float)
    ranges = np.asarray(ranges, dtype=float)
    n = len(ranges)
    if (origins.size != 3 * n or directions.size != 3 * n or len(unit_ids) not in (0, n)):
        reasons['mismatched_lengths'] += 1
        return None, reasons
    if not (np.isfinite(max_range_m) and max_range_m > 0 and np.isfinite(min_range_m)):
        reasons['bad_range_limits'] += 1
        return None, reasons
    origins = origins.reshape(n, 3)
    directions = directions.reshape(n, 3)
    keep = _finite(origins, directions, ranges)
    reasons['nan_or_inf'] += int(n - keep.sum())
    norm = np.linalg.norm(directions, axis=1)
    unit = np.abs(norm - 1.0) < 0.05
    reasons['bad_direction'] += int((keep & ~unit).sum())
    keep &= unit
    too_close = (ranges >= 0.0) & (ranges < min_range_m)
    reasons['below_min_range'] += int((keep & too_close).sum())
    in_range = (ranges >= min_range_m) & (ranges <= max_range_m * 1.001)
    reasons['range_out_of_limits'] += int((keep & ~in_range & ~too_close).sum())
    keep &= in_range
    near = workspace.contains(origins[:, :2], margin_m=-reach_margin_m)
    reasons['out_of_workspace'] += int((keep & ~near).sum())
    keep &= near
    origins, directions, ranges = origins[keep], directions[keep] / norm[keep, None], ranges[keep]
    hit = ranges < max_range_m * 0.999
    ends = origins + directions * ranges[:, None]
    outside = hit & ~workspace.contains(ends[:, :2])
    reasons['hit_out_of_workspace'] += int(outside.sum())
    hit &= ~outside
    reasons = Counter({k: v for k, v in reasons.items() if v})
    return ProximityScan(stamp_s, origins, directions, ranges, hit, float(max_range_m)), reasons


def check_tactile(stamp_s: float, elements: Sequence[tuple], workspace: Workspace,
                  max_force_n: float = 1e4, margin_m: float = 0.05,
                  ) -> tuple[TactileFrame, Counter]:
    """Validate contacts given as (unit_id, in_contact, point3, normal3, force_n[, link]).

    The optional sixth field is the skin unit's link name (for the contact's velocity).
    """
    reasons: Counter = Counter()
    contacts: list[ContactReading] = []
    for element in elements:
        unit_id, in_contact, point, normal, force = element[:5]
        link = str(element[5]) if len(element) > 5 else ''
        if not in_contact:
            continue
        p = np.asarray(point, dtype=float)
        nrm = np.asarray(normal, dtype=float)
        if p.shape != (3,) or nrm.shape != (3,):
            reasons['mismatched_lengths'] += 1
        elif not (np.isfinite(p).all() and np.isfinite(nrm).all() and np.isfinite(force)):
            reasons['nan_or_inf'] += 1
        elif force < 0.0 or force > max_force_n:
            reasons['force_out_of_range'] += 1
        elif abs(np.linalg.norm(nrm) - 1.0) > 0.05:
            reasons['bad_normal'] += 1
        elif not workspace.contains(p[:2], margin_m=-margin_m):
            reasons['out_of_workspace'] += 1
        else:
            contacts.append(ContactReading(int(unit_id), p, nrm / np.linalg.norm(nrm),
                                           float(force), link))
    return TactileFrame(stamp_s, contacts), reasons


def check_ee(stamp_s: float, position: Sequence[float], velocity: Sequence[float],
             angular_velocity: Sequence[float] = (0.0, 0.0, 0.0), max_speed_m_s: float = 5.0,
             ) -> tuple[EeState | None, Counter]:
    """Validate an end-effector pose and twist."""
    p = np.asarray(position, dtype=float)
    v = np.asarray(velocity, dtype=float)
    w = np.asarray(angular_velocity, dtype=float)
    if p.shape != (3,) or v.shape != (3,) or w.shape != (3,):
        return None, Counter(mismatched_lengths=1)
    if not (np.isfinite(p).all() and np.isfinite(v).all() and np.isfinite(w).all()):
        return None, Counter(nan_or_inf=1)
    if np.linalg.norm(v) > max_speed_m_s:
        return None, Counter(speed_out_of_range=1)
    return EeState(stamp_s, p, v, w), Counter()
