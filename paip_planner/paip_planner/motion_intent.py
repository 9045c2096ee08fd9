"""Motion intention (paper IV-D): head for the task, or for an unmodelled object to perceive it.

The memory pool is a plain list of ``PoolObject`` (the node converts paip_msgs/ObjectArray).
Rules, in order:
1. The task target inside a modelled inoperable object: UNREACHABLE (with the reason), so the
   node stops instead of spinning. Inside an operable object it stays a MOTION target: the arm
   reaches it by pushing, the planner crossing the object's operable cells.
2. An object being perceived stays the target until it is settled: modelled (state MODELLED,
   or ESTIMATING with Tr(P) <= T_conf), found inoperable, or perceived for longer than
   perception_timeout_s: no flapping between objects while estimating.
3. Otherwise the first unsettled object (nearest the end effector) whose footprint, grown by a
   margin, touches the current path becomes the target (PERCEPTION).

Why an inoperable estimate settles an object: perceiving means pushing it, and pushing an
inoperable object more than 1 cm is the catastrophe the loop exists to avoid; its cost (1, the
cost map's 100) already makes the planner go around it. Why a time limit: an object jammed
against another (or the arm pressing it into a wall) gives force without motion, which carries
no information, so Tr(P) stays high and the arm would press on for the rest of the episode
(measured in the Fig. 8 cabinet: 40 s of sim time perceiving the plastic bottle jammed against
the can). After the limit the current estimate is used as it is.
4. Otherwise MOTION to the task target; a planner that proves the task target unreachable turns
   that into UNREACHABLE: at once when the target lies outside the map, and after the proof
   has held for unreachable_confirm_s when it rests on the map (not connected, goal in an
   inoperable cell). Why wait: the map is a belief that the skin keeps correcting (a
   proximity-only blob, GridTopoNet's completion, an object grown across the target), and a
   single cycle of it ended whole episodes (E3 objects_6 seed 0: 8.8 s in, while the arm was
   still touching the objects around the target). Until then the intent is MOTION with
   ``approach`` set: the planner heads for the reachable cell nearest the target, which
   brings the skin to where the map is in doubt.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

MOTION, PERCEPTION, UNREACHABLE = 0, 1, 2
UNMODELLED, ESTIMATING, MODELLED = 0, 1, 2
MODE_NAMES = {MOTION: 'MOTION', PERCEPTION: 'PERCEPTION', UNREACHABLE: 'UNREACHABLE'}


@dataclass
class PoolObject:
    """One memory-pool object in the shelf plane (world, m)."""

    id: int
    state: int
    centroid: np.ndarray
    footprint: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    trace: float = float('inf')
    operable: bool = True


@dataclass
class Intent:
    """Where the planner heads now and why."""

    mode: int
    target: np.ndarray
    object_id: int = 0
    reason: str = ''
    approach: bool = False  # plan to the reachable cell nearest target (unconfirmed proof)


def point_in_polygon(point: np.ndarray, polygon: np.ndarray) -> bool:
    """Even-odd rule; False for polygons of fewer than three vertices."""
    if len(polygon) < 3:
        return False
    x, y = point
    xs, ys = polygon[:, 0], polygon[:, 1]
    xn, yn = np.roll(xs, -1), np.roll(ys, -1)
    crosses = (ys > y) != (yn > y)
    with np.errstate(divide='ignore', invalid='ignore'):
        x_at = xs + (y - ys) * (xn - xs) / (yn - ys)
    return bool(np.count_nonzero(crosses & (x < x_at)) % 2)


def _point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances from points p (..., 2) to segments a-b (..., 2), broadcast."""
    ab = b - a
    denom = np.maximum(np.sum(ab * ab, axis=-1), 1e-18)
    t = np.clip(np.sum((p - a) * ab, axis=-1) / denom, 0.0, 1.0)
    return np.linalg.norm(p - (a + t[..., None] * ab), axis=-1)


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


class MotionIntention:
    """Chooses the planning target from the task target, the current path and the memory pool."""

    def __init__(self, t_conf: float, margin_m: float = 0.005,
                 perception_timeout_s: float = float('inf'), unreachable_confirm_s: float = 0.0):
        self.t_conf = t_conf
        self.margin_m = margin_m
        self.perception_timeout_s = perception_timeout_s
        self.unreachable_confirm_s = unreachable_confirm_s
        self._proof_since_s: float | None = None
        self._proof_target = np.full(2, np.nan)
        self.focus_id: int | None = None
        self._focus_since_s: float | None = None
        self._timed_out: set[int] = set()

    def is_modelled(self, obj: PoolObject) -> bool:
        """Theta is trusted: the pool says MODELLED, or an estimate has Tr(P) <= T_conf."""
        return obj.state == MODELLED or (obj.state == ESTIMATING and obj.trace <= self.t_conf)

    def settled(self, obj: PoolObject) -> bool:
        """No more perception: modelled, found inoperable, or its perception timed out."""
        return self.is_modelled(obj) or not obj.operable or obj.id in self._timed_out

    def on_path(self, obj: PoolObject, path: np.ndarray) -> bool:
        """Whether the object's footprint (or its centroid, without one) touches the path."""
        if len(obj.footprint) >= 3:
            return polyline_polygon_distance(path, obj.footprint) <= self.margin_m
        return polyline_polygon_distance(path, obj.centroid[None, :]) <= 2.0 * self.margin_m

    def update(self, task_target: np.ndarray, path: np.ndarray,
               objects: list[PoolObject], ee_xy: np.ndarray | None = None,
               now_s: float | None = None) -> Intent:
        """The intent for this cycle; ``path`` is the current plan in world xy (may be empty).

        ``now_s`` (the node clock, sim time) drives perception_timeout_s; without it no
        perception times out.
        """
        task_target = np.asarray(task_target, dtype=float)
        for obj in objects:
            if (not obj.operable and self.is_modelled(obj)
                    and point_in_polygon(task_target, obj.footprint)):
                self.focus_id = None
                return Intent(UNREACHABLE, task_target, obj.id,
                              f'task target lies inside inoperable object {obj.id}')
        by_id = {obj.id: obj for obj in objects}
        focus = by_id.get(self.focus_id) if self.focus_id is not None else None
        if focus is not None and now_s is not None and self._focus_since_s is not None \
                and now_s - self._focus_since_s > self.perception_timeout_s:
            self._timed_out.add(focus.id)
        if focus is not None and not self.settled(focus):
            return Intent(PERCEPTION, focus.centroid.copy(), focus.id,
                          f'perceiving object {focus.id} (Tr(P) = {focus.trace:.3g})')
        self.focus_id = None
        candidates = [obj for obj in objects
                      if not self.settled(obj) and len(path) > 0 and self.on_path(obj, path)]
        if candidates:
            origin = ee_xy if ee_xy is not None else path[0]
            chosen = min(candidates, key=lambda o: float(np.linalg.norm(o.centroid - origin)))
            self.focus_id = chosen.id
            self._focus_since_s = now_s
            return Intent(PERCEPTION, chosen.centroid.copy(), chosen.id,
                          f'unmodelled object {chosen.id} lies on the path')
        inside = [obj for obj in objects if point_in_polygon(task_target, obj.footprint)]
        if inside:
            return Intent(MOTION, task_target, 0,
                          f'task target inside operable object {inside[0].id}: push it')
        return Intent(MOTION, task_target, 0, 'heading for the task target')

    def planner_verdict(self, intent: Intent, failure_reason: str,
                        now_s: float | None = None) -> Intent:
        """The intent after the planner's answer for it ('' when it found a path).

        A proof of unreachability of the task target becomes UNREACHABLE: at once for a target
        outside the map, after unreachable_confirm_s of proofs in a row (node clock ``now_s``)
        for one that rests on the map; before that, MOTION with ``approach`` set.
        """
        if intent.mode != MOTION:
            self._proof_since_s = None   # perceiving changes the map: a fresh clock after it
            return intent
        if 'goal outside the map' in failure_reason:
            return Intent(UNREACHABLE, intent.target, 0,
                          f'task target unreachable: {failure_reason}')
        proven = any(text in failure_reason for text in (
            'not connected', 'goal in an inoperable cell'))
        if not proven:
            if not failure_reason:
                self._proof_since_s = None
            return intent
        if (self._proof_since_s is None or now_s is None
                or not np.array_equal(self._proof_target, intent.target)):
            self._proof_since_s, self._proof_target = now_s, intent.target.copy()
        held_s = 0.0 if now_s is None or self._proof_since_s is None \
            else now_s - self._proof_since_s
        if now_s is None or held_s >= self.unreachable_confirm_s:
            return Intent(UNREACHABLE, intent.target, 0,
                          f'task target unreachable: {failure_reason}'
                          + (f' (for {held_s:.1f} s)' if held_s > 0.0 else ''))
        return Intent(MOTION, intent.target, 0,
                      f'approaching the task target: {failure_reason} (unconfirmed)',
                      approach=True)
