"""A reference that moves along the planned polyline at a set speed and switches plans smoothly.

The planner replans at 50 Hz, so a new path arrives every few control cycles. Restarting at the
new path's first point would make the reference jump back to the robot (the path starts there)
and the arm stutter. Instead the current reference point is projected onto the new path and the
reference goes on from there; the short joining segment from the old reference point to its
projection keeps the position continuous, and the speed along the path is carried over.

The speed profile is trapezoidal with ``accel_m_s2``: it ramps up from rest, slows down before
sharp corners (to speed * cos(turn angle), so a right angle is taken from rest and a gently bent
smoothed path barely slows) and comes to rest exactly at the last point.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_EPS_M = 1e-6


@dataclass(frozen=True)
class Reference:
    """The reference for one control cycle in the shelf plane."""

    position: np.ndarray   # (2,) m
    velocity: np.ndarray   # (2,) m/s
    at_end: bool           # at rest at the last point of the plan
    has_plan: bool


def project_onto_polyline(points: np.ndarray, p: np.ndarray) -> tuple[int, np.ndarray, float]:
    """Nearest point of a polyline to p: (segment index, point, arc length from the start).

    Ties go to the earliest segment, so a path that passes the same place twice continues
    from its first passage.
    """
    if len(points) == 1:
        return 0, points[0].copy(), 0.0
    a, b = points[:-1], points[1:]
    ab = b - a
    length_sq = np.einsum('ij,ij->i', ab, ab)
    t = np.clip(np.einsum('ij,ij->i', p - a, ab) / np.maximum(length_sq, 1e-18), 0.0, 1.0)
    nearest = a + t[:, None] * ab
    dist = np.linalg.norm(nearest - p, axis=1)
    seg = int(np.argmin(dist))
    lengths = np.sqrt(length_sq)
    arc = float(np.sum(lengths[:seg]) + t[seg] * lengths[seg])
    return seg, nearest[seg], arc


def _dedupe(points: np.ndarray) -> np.ndarray:
    """Drop consecutive points closer than a micrometre (zero-length segments)."""
    keep = [0]
    for i in range(1, len(points)):
        if np.linalg.norm(points[i] - points[keep[-1]]) > _EPS_M:
            keep.append(i)
    return points[keep]


class PathFollower:
    """Arc-length state along the active polyline, advanced once per control cycle."""

    def __init__(self, speed_m_s: float, accel_m_s2: float) -> None:
        self.speed_m_s = speed_m_s
        self.accel_m_s2 = accel_m_s2
        self._plan: np.ndarray | None = None      # the latest plan as received
        self._path: np.ndarray | None = None      # the polyline being followed
        self._cum = np.zeros(1)
        self._corner_speed = np.zeros(1)
        self._s = 0.0
        self._v = 0.0
        self._position: np.ndarray | None = None

    @property
    def position(self) -> np.ndarray | None:
        """The current reference point, or None before the first anchor."""
        return None if self._position is None else self._position.copy()

    @property
    def plan(self) -> np.ndarray | None:
        """The latest plan as received (None: no plan or an empty one)."""
        return None if self._plan is None else self._plan.copy()

    @property
    def has_plan(self) -> bool:
        """Whether a non-empty plan is active."""
        return self._path is not None

    def anchor(self, position: np.ndarray) -> None:
        """Start (or restart) the reference at a point, at rest, with no plan (hold there)."""
        self._position = np.asarray(position, dtype=float).copy()
        self._plan = None
        self._path = None
        self._v = 0.0

    def set_plan(self, points: np.ndarray) -> None:
        """Switch to a new plan without a jump: continue from the reference's projection.

        An empty plan means "stop": the reference halts where it is.
        """
        if self._position is None:
            raise RuntimeError('anchor() the reference before giving it a plan')
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        if len(points) == 0:
            self._plan = None
            self._path = None
            self._v = 0.0
            return
        self._plan = _dedupe(points)
        self._rejoin()

    def displace(self, delta: np.ndarray) -> None:
        """Move the reference off the path (backing off a contact); the path is rejoined."""
        if self._position is None:
            return
        self._position = self._position + np.asarray(delta, dtype=float)
        self._v = 0.0
        if self._plan is not None:
            self._rejoin()

    def stop(self) -> None:
        """Stop advancing at once (a safety stop, not a smooth one)."""
        self._v = 0.0

    def retreat(self, distance_m: float) -> None:
        """Move the reference backwards along the plan by up to distance_m, then rejoin it."""
        if self._plan is None or self._position is None:
            return
        self._v = 0.0
        seg, nearest, arc = project_onto_polyline(self._plan, self._position)
        back = max(0.0, arc - distance_m)
        lengths = np.linalg.norm(np.diff(self._plan, axis=0), axis=1)
        cum = np.concatenate([[0.0], np.cumsum(lengths)])
        i = int(np.clip(np.searchsorted(cum, back, side='right') - 1, 0, max(len(cum) - 2, 0)))
        if len(self._plan) > 1 and lengths[i] > 0.0:
            t = (back - cum[i]) / lengths[i]
            target = self._plan[i] + t * (self._plan[i + 1] - self._plan[i])
        else:
            target = self._plan[0]
        step = target - self._position
        norm = float(np.linalg.norm(step))
        if norm > distance_m:
            step *= distance_m / norm
        self._position = self._position + step
        self._rejoin()

    def _rejoin(self) -> None:
        seg, nearest, _ = project_onto_polyline(self._plan, self._position)
        tail = self._plan[seg + 1:]
        path = np.vstack([self._position[None], nearest[None], tail])
        self._set_path(_dedupe(path))

    def _set_path(self, path: np.ndarray) -> None:
        self._path = path
        self._s = 0.0
        seg_len = np.linalg.norm(np.diff(path, axis=0), axis=1)
        self._cum = np.concatenate([[0.0], np.cumsum(seg_len)])
        # Speed allowed at each vertex: cos of the turn there, 0 at the end.
        corner = np.zeros(len(path))
        if len(path) > 2:
            d = np.diff(path, axis=0) / seg_len[:, None]
            cos_turn = np.einsum('ij,ij->i', d[:-1], d[1:])
            corner[1:-1] = self.speed_m_s * np.clip(cos_turn, 0.0, 1.0)
        if len(path) > 1:
            corner[0] = self.speed_m_s
        self._corner_speed = corner

    def _point_at(self, s: float) -> np.ndarray:
        if len(self._path) == 1:
            return self._path[0].copy()
        i = int(np.clip(np.searchsorted(self._cum, s, side='right') - 1, 0, len(self._path) - 2))
        seg = self._cum[i + 1] - self._cum[i]
        t = 0.0 if seg <= 0.0 else (s - self._cum[i]) / seg
        return self._path[i] + t * (self._path[i + 1] - self._path[i])

    def _direction_at(self, s: float) -> np.ndarray:
        if len(self._path) == 1:
            return np.zeros(2)
        i = int(np.clip(np.searchsorted(self._cum, s, side='right') - 1, 0, len(self._path) - 2))
        d = self._path[i + 1] - self._path[i]
        n = np.linalg.norm(d)
        return d / n if n > 0.0 else np.zeros(2)

    def _speed_limit(self) -> float:
        """The highest speed from which every vertex ahead can still be met at its speed."""
        ahead = self._cum > self._s + 1e-12
        if not np.any(ahead):
            return 0.0
        dist = self._cum[ahead] - self._s
        v2 = self._corner_speed[ahead] ** 2 + 2.0 * self.accel_m_s2 * dist
        return float(min(self.speed_m_s, np.sqrt(np.min(v2))))

    def step(self, dt_s: float, advance: bool = True, speed_scale: float = 1.0) -> Reference:
        """Advance by one cycle and return the reference.

        advance=False brings the reference smoothly to rest (stale plan); speed_scale in [0, 1]
        lowers the cruise speed (contact force rising).
        """
        if self._position is None:
            raise RuntimeError('anchor() the reference before stepping it')
        if self._path is None:
            return Reference(self._position.copy(), np.zeros(2), False, False)
        limit = self._speed_limit() * float(np.clip(speed_scale, 0.0, 1.0))
        if not advance:
            limit = 0.0
        dv = self.accel_m_s2 * dt_s
        self._v = float(np.clip(limit, self._v - dv, self._v + dv))
        if speed_scale <= 0.0:
            self._v = 0.0   # contact force at its limit: stop now, not smoothly
        self._s = min(self._s + self._v * dt_s, float(self._cum[-1]))
        at_end = self._s >= self._cum[-1] - 1e-9
        if at_end:
            self._s = float(self._cum[-1])
            self._v = 0.0
        self._position = self._point_at(self._s)
        velocity = self._v * self._direction_at(self._s)
        return Reference(self._position.copy(), velocity, bool(at_end), True)
