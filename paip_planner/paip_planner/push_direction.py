"""Which way to push an object: the direction with room beyond it (no ROS in here).

Why: left to the planner, the arm pushes an object the way its path meets it, which in a
cabinet reached from the front is towards the back. In the dense E3 cabinets that jammed the
object against the back wall or its neighbours; perception then rightly found it blocked
(force without motion), it became inoperable on the map, and a target within the wrist's radius
(about 5.3 cm at the end effector's height) of it could no longer be reached: the arm stopped
7 to 33 mm short at 17 N (E3 objects_11 seed 2, objects_12 seeds 1 and 2, with the body guard).
A person pushes such an object sideways, along the wall, into the gap beside it. Here the
direction is chosen once per object, from the memory pool's footprints and the cabinet's walls:
the arm first goes round the object to a staging point on the side opposite the chosen
direction, then pushes through it.

Only when the way the arm would push anyway has too little room is another way chosen, so the
cabinets that already worked keep their pushes.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from paip_perception.geometry import convex_hull
from paip_planner.polygons import cells_inside, points_in_polygon, polyline_polygon_distance


# A room read as covering a need within this: room_along returns the last free shift as
# ``shift - step``, a rounding below a need of the same number of steps (15 s21 of E3: a room of
# 0.99999 cm for a need of 1.0 cm refused a push that clears).
ROOM_TOLERANCE_M = 1e-9


@dataclass(frozen=True)
class PushGeometry:
    """The cabinet seen by the push chooser (world, m)."""

    workspace_lo: np.ndarray
    workspace_hi: np.ndarray
    directions: int = 16        # candidate push directions, evenly spaced
    step_m: float = 0.005       # resolution of the room measure
    clearance_m: float = 0.06   # staging point this far behind the object's rear face


@dataclass(frozen=True)
class PushPlan:
    """A chosen push: move the wrist to ``staging`` then push along ``direction``."""

    object_id: int
    footprint: np.ndarray       # the object's footprint when the push was chosen (world)
    direction: np.ndarray       # unit vector, world
    staging: np.ndarray         # world xy
    room_m: float               # free translation along direction before a wall or an object
    natural_room_m: float       # the same for the direction the arm would have pushed in
    push_end: np.ndarray | None = None   # where the wrist stops pushing (None: the intent's)
    natural: np.ndarray | None = None    # unit: the way the arm would have pushed
    avoid: np.ndarray | None = None      # what the way to staging goes round (world)


@dataclass(frozen=True)
class OccupancyView:
    """The operational cost map as the push chooser reads it: which cells hold anything.

    Why the map as well as the pool: the pool's footprint of an object is the hull of what the
    skin has sensed, often only its front face (E4 objects_3 seed 5: a sliver 2.2 cm deep of a
    box 8.9 cm deep, when its push was chosen), while the cost map, completed by GridTopoNet,
    already showed the box reaching the back wall.
    """

    occupied: np.ndarray       # bool (rows = y): cost above 0
    origin: np.ndarray         # world xy of the grid's corner, m
    resolution_m: float

    def object_cells(self, footprint: np.ndarray, max_steps: int = 200) -> np.ndarray:
        """The footprint's cells and the occupied cells connected to them (4-neighbours).

        A neighbour touching the object on the map joins it: the two are then pushed as one,
        which is what a push against touching objects does.
        """
        cells = cells_inside((footprint - self.origin) / self.resolution_m, self.occupied.shape)
        grown = cells | (_dilated(cells) & self.occupied)
        for _ in range(max_steps):
            nxt = grown | (_dilated(grown) & self.occupied)
            if np.array_equal(nxt, grown):
                break
            grown = nxt
        return grown


def _dilated(mask: np.ndarray) -> np.ndarray:
    """Mask grown by one cell in the four grid directions."""
    out = mask.copy()
    out[1:, :] |= mask[:-1, :]
    out[:-1, :] |= mask[1:, :]
    out[:, 1:] |= mask[:, :-1]
    out[:, :-1] |= mask[:, 1:]
    return out


def room_on_map(view: OccupancyView, own: np.ndarray, direction: np.ndarray, step_m: float,
                cap_m: float) -> float:
    """How far the cells ``own`` translate along direction, sampled every step_m.

    The translation stops at the map's edge (the cabinet's walls) or at an occupied cell that
    is not theirs.
    """
    rows, cols = np.nonzero(own)
    if len(rows) == 0:
        return float(cap_m)
    centres = view.origin + (np.stack([cols, rows], axis=1) + 0.5) * view.resolution_m
    others = view.occupied & ~own
    h, w = own.shape
    for shift in np.arange(step_m, cap_m + 1e-9, step_m):
        moved = np.floor((centres + shift * direction - view.origin)
                         / view.resolution_m).astype(int)
        if (moved.min() < 0 or moved[:, 0].max() >= w or moved[:, 1].max() >= h
                or others[moved[:, 1], moved[:, 0]].any()):
            return float(shift - step_m)
    return float(cap_m)


def boundary_points(polygon: np.ndarray, step_m: float) -> np.ndarray:
    """The polygon's vertices and points along its edges at most step_m apart."""
    points = [polygon]
    for a, b in zip(polygon, np.roll(polygon, -1, axis=0)):
        n = int(np.ceil(np.linalg.norm(b - a) / step_m))
        if n > 1:
            t = np.linspace(0.0, 1.0, n, endpoint=False)[1:, None]
            points.append(a + t * (b - a))
    return np.vstack(points)


def room_along(footprint: np.ndarray, direction: np.ndarray, obstacles: list[np.ndarray],
               geometry: PushGeometry, cap_m: float) -> float:
    """How far the footprint can translate along direction before it meets a wall or obstacle.

    Sampled every geometry.step_m up to cap_m: the footprint's boundary must stay inside the
    workspace and outside every obstacle polygon, and no obstacle vertex may fall inside it.
    """
    edge = boundary_points(footprint, geometry.step_m)
    shifts = np.arange(geometry.step_m, cap_m + 1e-9, geometry.step_m)
    for shift in shifts:
        moved = edge + shift * direction
        if (np.any(moved < geometry.workspace_lo - 1e-9)
                or np.any(moved > geometry.workspace_hi + 1e-9)):
            return float(shift - geometry.step_m)
        for obstacle in obstacles:
            if (points_in_polygon(moved, obstacle).any()
                    or points_in_polygon(obstacle - shift * direction, footprint).any()):
                return float(shift - geometry.step_m)
    return float(cap_m)


def clear_shift(footprint: np.ndarray, direction: np.ndarray, point: np.ndarray,
                radius_m: float, geometry: PushGeometry, cap_m: float) -> float:
    """Smallest translation along direction leaving the footprint radius_m clear of point.

    inf when cap_m is not enough. What clearing a task target takes: the wrist (radius_m
    around the end effector) must fit at the target beside the moved object.
    """
    for shift in np.arange(0.0, cap_m + 1e-9, geometry.step_m):
        if polyline_polygon_distance(point[None, :], footprint + shift * direction) >= radius_m:
            return float(shift)
    return float('inf')


def rear_extent(footprint: np.ndarray, through: np.ndarray, direction: np.ndarray) -> float:
    """Distance from ``through`` back to the footprint's rear face along direction (>= 0)."""
    return max(0.0, float(np.max((through - footprint) @ direction)))


def staging_point(footprint: np.ndarray, through: np.ndarray, direction: np.ndarray,
                  clearance_m: float) -> np.ndarray:
    """Where a push along direction through ``through`` starts: clearance_m behind the object."""
    return through - direction * (rear_extent(footprint, through, direction) + clearance_m)


def likely_extent(footprint: np.ndarray, away: np.ndarray | None,
                  min_depth_m: float) -> np.ndarray:
    """The footprint carried on along ``away`` until it is min_depth_m deep that way.

    Why: the pool's footprint is the hull of what the skin has sensed, often the front face
    only, and the rest of the object lies beyond it, away from the arm. Going round a host to
    push it sideways along that sliver, the wrist brushed the unsensed rest of the box and
    carried it onto the back wall before it reached its staging point (E3 objects_6 seed 16,
    2026-12-24, c8280a9). No object of the generator is thinner than about 5 cm, so a
    footprint shallower than that along the arm's way is not all of the object.
    """
    direction = unit(away) if away is not None else None
    if direction is None or len(footprint) < 3 or min_depth_m <= 0.0:
        return footprint
    depth = float(np.ptp(footprint @ direction))
    if depth >= min_depth_m:
        return footprint
    return convex_hull(np.vstack([footprint, footprint + (min_depth_m - depth) * direction]))


def where_body_meets(polygon: np.ndarray, body_shadow: np.ndarray) -> np.ndarray:
    """The control points at which the arm's body overlaps a convex polygon (world, m).

    ``body_shadow``: the body below the objects' height as offsets from the control point (a
    convex polygon, the arm's ``body_shadow``). The answer is their Minkowski difference, the
    hull of every vertex of one minus every vertex of the other: a planner that keeps the
    control point out of it keeps the whole body off the polygon, not only the wrist.
    """
    return convex_hull((polygon[:, None, :] - body_shadow[None, :, :]).reshape(-1, 2))


def backed_off(point: np.ndarray, direction: np.ndarray, region: np.ndarray, step_m: float,
               max_m: float) -> np.ndarray | None:
    """The point moved back against direction until out of region (None: not within max_m).

    Where a push may start once the body, not only the wrist, has to be clear of the object
    before it: the same push line, started further back.
    """
    candidates = point - np.arange(0.0, max_m + 1e-9, step_m)[:, None] * direction
    outside = ~points_in_polygon(candidates, region)
    return candidates[int(np.argmax(outside))] if outside.any() else None


def unit(vector: np.ndarray) -> np.ndarray | None:
    """The unit vector, None for a (near) zero one."""
    norm = float(np.linalg.norm(vector))
    return None if norm < 1e-9 else np.asarray(vector, dtype=float) / norm


@dataclass(frozen=True)
class Candidate:
    """One direction choose_push weighed, and what it found (world, m)."""

    direction: np.ndarray
    verdict: str                       # one of PushRefusals.VERDICTS
    need_m: float = float('nan')       # the push that clears the target along it
    staging: np.ndarray | None = None  # where the wrist would start it
    room_m: float = float('nan')       # free translation before a wall or an object


@dataclass
class PushRefusals:
    """Why choose_push's candidate directions were turned down (for the planner's log).

    Why: "no push" alone does not say which of the chooser's tests bound, the cone, the need,
    the staging point's reach or the room, and each asks for a different change (E3 objects_9
    seed 5 and objects_15 seed 5, 2026-12-22: jam recovery found no push, nothing said why).
    ``candidates`` keeps every direction for offline study (scripts/push_choice_of_bag.py).
    """

    VERDICTS = ('in_cone', 'never_clears', 'staging_unreachable', 'too_little_room',
                'partial', 'enough')
    candidates: list[Candidate] = field(default_factory=list)

    def count(self, verdict: str) -> int:
        """How many directions got this verdict."""
        return sum(c.verdict == verdict for c in self.candidates)

    @property
    def best_share(self) -> float:
        """The largest room / need among the directions whose staging point is reachable."""
        shares = [min(c.room_m / max(c.need_m, 1e-9), 1.0) for c in self.candidates
                  if np.isfinite(c.room_m)]
        return max(shares, default=0.0)

    def describe(self) -> str:
        """One clause for a log line; the counts cover every candidate direction."""
        return (f'{self.count("in_cone")} in the jammed cone, {self.count("never_clears")} '
                f'never clear the target, {self.count("staging_unreachable")} with the staging '
                f'point out of reach, {self.count("too_little_room")} with too little room '
                f'(best {self.best_share:.0%} of the push needed)')


def choose_push(object_id: int, footprint: np.ndarray, through: np.ndarray,
                natural: np.ndarray, needed, obstacles: list[np.ndarray],
                geometry: PushGeometry, staging_ok, cap_m: float = 0.15,
                view: OccupancyView | None = None,
                blocked_cone_rad: float | None = None,
                partial_share: float = 0.6,
                refusals: PushRefusals | None = None,
                sideways: bool = False) -> PushPlan | None:
    """A push with more room than the natural one, or None to push the natural way.

    ``through``: the point the push line runs through (the object's centroid; for a clearing
    push the task target). ``natural``: the direction
    the arm would push in. ``needed(direction) -> float``: the translation the push needs (m,
    inf: none is enough). ``staging_ok(xy) -> bool``: whether the planner can reach a staging
    point. ``view``: the cost map; room is then the smaller of the pool's and the map's
    (OccupancyView says why). Only a direction whose room covers its need is taken (the one
    turning least away from the natural one): going round an object for a push that still jams
    buys nothing and costs the detour (measured: E3 objects_6 seed 0 went round for 1.0 cm of
    room instead of 0.5 cm, and took 30.5 s instead of 23.2 s). And only when the natural way
    is walled in (a wall or a neighbour within the push it needs): a natural way with cap_m of
    room is kept even when no push within cap_m clears the target along it (a target behind the
    object): the arm, pushing on, slides the object aside along its round or slanted face. In 6
    of the 8 E3 episodes where re-aiming acted the natural way had all of its 15.5 cm of room:
    two took 14 and 30 s longer, one success became a time-out, three failed either way
    (docs/results/e3_push_staging_seeds0-5 against e3_guard_seeds0-5).

    ``blocked_cone_rad``: the natural push was tried and jammed (jam recovery in
    motion_intent), so the pool's and the map's room along it is known to be wrong: no direction
    within this angle of it is taken, and the natural way is not kept whatever its room. And
    when no direction's room covers its need, the one whose room covers the largest share of
    it (at least ``partial_share``) is taken: after a jam any push that moves the object most of
    the way beats pressing on the jammed one (E3 objects_15 seed 5: 5.0 cm of room on the map
    for a need of 5.5 cm, the other directions walled in or out of reach), and the map's
    completed cells are conservative. ``refusals``, when given, counts why directions failed.

    ``sideways``: of the directions with room, the one most nearly square to the natural way
    is taken instead (a clearing push of the task target's host): the part of an object the
    skin has not sensed lies beyond its sensed face, along the natural way, so room measured
    along a direction that keeps going that way is the least sure, and a push along it carries
    the object into what it fills (E3 objects_6 seed 16, 2026-12-24: a host pushed along
    (-0.71, 0.71), the direction with room turning least, was carried onto the back wall,
    where the push along the wall no longer met it).
    """
    tally = refusals if refusals is not None else PushRefusals()
    natural = unit(natural)
    if natural is None or len(footprint) < 3:
        return None
    own = view.object_cells(footprint) if view is not None else None

    def room(direction: np.ndarray, cap: float) -> float:
        """The pool's room, and with a map the map's too: the smaller."""
        pooled = room_along(footprint, direction, obstacles, geometry, cap)
        if view is None:
            return pooled
        return min(pooled, room_on_map(view, own, direction, geometry.step_m, cap))
    natural_need = needed(natural)
    natural_room = room(natural, min(natural_need, cap_m) + geometry.step_m)
    if (blocked_cone_rad is None
            and natural_room >= min(natural_need, cap_m) - ROOM_TOLERANCE_M):
        return None
    max_turn = np.inf if blocked_cone_rad is None else float(np.cos(blocked_cone_rad))
    best: tuple[float, PushPlan] | None = None
    partial: tuple[float, PushPlan] | None = None
    for angle in np.arange(geometry.directions) * (2.0 * np.pi / geometry.directions):
        direction = np.array([np.cos(angle), np.sin(angle)])
        turn = float(direction @ natural)
        if turn > max_turn + 1e-9:
            tally.candidates.append(Candidate(direction, 'in_cone'))
            continue
        need = needed(direction)
        if not np.isfinite(need):
            tally.candidates.append(Candidate(direction, 'never_clears', need))
            continue
        staging = staging_point(footprint, through, direction, geometry.clearance_m)
        if not staging_ok(staging):
            tally.candidates.append(Candidate(direction, 'staging_unreachable', need, staging))
            continue
        free = room(direction, need + geometry.step_m)
        plan = PushPlan(object_id, footprint, direction, staging, free, natural_room,
                        natural=natural)
        rank = -abs(turn) if sideways else turn
        enough = free >= need - ROOM_TOLERANCE_M
        if enough and (best is None or rank > best[0]):
            best = (rank, plan)
        share = free / max(need, 1e-9)
        verdict = ('enough' if enough else
                   'partial' if share >= partial_share else 'too_little_room')
        tally.candidates.append(Candidate(direction, verdict, need, staging, free))
        if (blocked_cone_rad is not None and share >= partial_share
                and (partial is None or share > partial[0])):
            partial = (share, plan)
    if best is None and partial is not None:
        return partial[1]
    return None if best is None else best[1]
