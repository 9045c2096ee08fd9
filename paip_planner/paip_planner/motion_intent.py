"""Motion intention (paper IV-D): head for the task, or for an unmodelled object to perceive it.

The memory pool is a plain list of ``PoolObject`` (the node converts paip_msgs/ObjectArray).
Rules, in order:
1. The task target inside a modelled inoperable object: UNREACHABLE (with the reason), so the
   node stops instead of spinning; first (host recovery, on by default) one push of that
   object along another direction when the arm was the one pushing it and friction alone
   makes it inoperable (_recover_inoperable_host). Inside an
   operable object it stays a MOTION target: the arm reaches it by pushing, the planner
   crossing the object's operable cells.
2. An object being perceived stays the target until it is settled: modelled (state MODELLED,
   or ESTIMATING with Tr(P) <= T_conf), found inoperable, perceived for longer than
   perception_timeout_s, pushed perception_push_max_m since its perception began, stalled
   (below), or, re-aiming a host's clearing push once it is perceived, a host out of room
   (the last paragraph): no flapping between objects while estimating.
3. Otherwise the first unsettled object (nearest the end effector) whose footprint, grown by a
   margin, touches the current path becomes the target (PERCEPTION).

Why an inoperable estimate settles an object: perceiving means pushing it, and pushing an
inoperable object more than 1 cm is the catastrophe the loop exists to avoid; its cost (1, the
cost map's 100) already makes the planner go around it. Why a time limit: an object jammed
against another (or the arm pressing it into a wall) gives force without motion, which carries
no information, so Tr(P) stays high and the arm would press on for the rest of the episode
(measured in the Fig. 8 cabinet: 40 s of sim time perceiving the plastic bottle jammed against
the can). After the limit the current estimate is used as it is. Why a push length: the
perception push heads for the object's centroid, so it carries the object along wherever it
slides, and the estimate may take far longer than the motion it needs (the Fig. 8 cabinet,
2 of 9 runs on 2026-12-21: the plastic bottle slid left on first contact and was carried 10 cm
forward, over the task target and against the can, where it jammed and was proven
inoperable). After the push length, too, the estimate is used as it is. Why a stall: the
time limit is the worst case, and most of it is spent where perceiving has stopped paying.
With the wrist at the object (within ``perception_reach_m`` of its footprint), Tr(P) that
falls by less than ``perception_stall_gain`` over ``perception_stall_s`` is the same force
without motion, found sooner; and an object the pool places where the wrist already stands,
untouched, is not there (E3 objects_15 seed 5, 2026-12-22: 15 s of a 60 s episode at the
centroid of a proximity-only object, 0 samples; and two jammed objects perceived 15 s each,
Tr(P) still 507 and 935). The clock runs only with the wrist at the object, so the way there
does not count.
4. Otherwise MOTION to the task target; a planner that proves the task target unreachable turns
   that into UNREACHABLE: at once when the target lies outside the map, and after the proof
   has held for unreachable_confirm_s when it rests on the map (not connected, goal in an
   inoperable cell). Why wait: the map is a belief that the skin keeps correcting (a
   proximity-only blob, GridTopoNet's completion, an object grown across the target), and a
   single cycle of it ended whole episodes (E3 objects_6 seed 0: 8.8 s in, while the arm was
   still touching the objects around the target). Until then the intent is MOTION with
   ``approach`` set: the planner heads for the reachable cell nearest the target, which
   brings the skin to where the map is in doubt.

Pushes are re-aimed (with a StagingConfig): when an object is to be pushed (perceived under rule
2 or 3, or holding the task target) and the way the arm comes gives it too little room (a wall
or a neighbour right behind it), push_direction chooses once per object the direction with
room, and the intent first points at a staging point behind the object on that side (going
round the object, ``avoid``); from there the push is the plain intent above. Why:
push_direction's docstring (objects jammed against the back wall, targets lost behind them).
Chosen before any push (``proactive``, the planner's push_staging) this measured no gain, as the
pool shows room where the skin has not been; chosen after a push jammed (``recover_jam``, the
planner's jam_recovery), the jammed direction is known and excluded. ``proactive_host`` (the
planner's host_push_staging) re-aims only the pushes of the task target's hosts (the objects
within the wrist's radius of it): their clearing push, which their perception push becomes
(``_perceiving``), chosen again while they are perceived until one is taken, square to the way
the arm comes (``choose_push(sideways=True)``). ``host_after_perception`` (the planner's
host_push_after_perception) leaves a host's perception push the natural way but ends it, with
the wrist at the host, once the cost map shows less than ``room_margin_m`` of room ahead of it
along the push (_host_room_left), and re-aims its clearing push only once it is settled. Every
clearing push, re-aimed before or after a jam, runs along the line through the task target and
ends there.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field, replace

import numpy as np

from paip_planner.polygons import box_distance, point_in_polygon, polyline_polygon_distance
from paip_planner.push_direction import (ROOM_TOLERANCE_M, OccupancyView, PushGeometry,
                                         PushPlan, PushRefusals, backed_off, choose_push,
                                         clear_shift, likely_extent, room_on_map, unit,
                                         where_body_meets)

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
    theta: np.ndarray | None = None   # [k N/m, c N s/m, f N], None when not known
    displacement: np.ndarray = field(default_factory=lambda: np.zeros(2))   # pushed (world, m)


@dataclass(frozen=True)
class StagingConfig:
    """Where pushes may be re-aimed (push_direction): the geometry and the push lengths (m)."""

    geometry: PushGeometry
    perception_push_m: float = 0.04   # room a perception push needs
    wrist_radius_m: float = 0.055     # clearing a target: the object must move this past it
    staging_tolerance_m: float = 0.015
    staging_timeout_s: float = 8.0
    max_push_m: float = 0.15          # longest push considered
    proactive: bool = True            # re-aim before pushing (push_staging), not only jams
    proactive_host: bool = False      # ...only the pushes of the task target's host objects
    host_after_perception: bool = False   # ...only a host's clearing push, once it is perceived
    room_margin_m: float = 0.01       # ...its perception push ending this short of no room
    jam_recovery: bool = True         # re-aim the push of an object that jammed (recover_jam)
    host_recovery: bool = True        # ...and of the task target's host found inoperable under it
    blocked_cone_rad: float = np.pi / 3.0   # a re-aimed jam turns at least this far, rad
    theta_max: tuple[float, float, float] = (400.0, 400.0, 20.0)   # perception's, [k, c, f]
    holding_margin_m: float = 0.02    # what holds the arm: within wrist_radius_m + this of it
    reconsider_s: float = 0.5         # a perceived host's clearing push chosen again this often
    object_min_depth_m: float = 0.05  # going round, a footprint counts this deep (likely_extent)
    body_shadow: np.ndarray | None = None   # the arm's body, offsets from the control point

    @classmethod
    def from_params(cls, p, workspace_lo: np.ndarray, workspace_hi: np.ndarray,
                    body_shadow: np.ndarray | None = None) -> StagingConfig:
        """The interactive planner's config from its parameters (attributes of ``p``).

        One place for the node and the offline scripts (scripts/push_choice_of_bag.py), so a
        bag is judged with the pushes the node would have chosen. ValueError on a bad theta_max.
        ``body_shadow``: the arm's body around the control point (body_shadow_height_m), which
        the caller measures on the arm model; None: the wrist alone.
        """
        if len(p.theta_max) != 3 or min(p.theta_max) <= 0.0:
            raise ValueError("parameter 'theta_max' refused: three positive values expected")
        geometry = PushGeometry(np.asarray(workspace_lo, dtype=float),
                                np.asarray(workspace_hi, dtype=float),
                                clearance_m=p.push_clearance_m)
        return cls(geometry, p.perception_push_m, p.wrist_radius_m, p.staging_tolerance_m,
                   p.staging_timeout_s, proactive=p.push_staging,
                   # episodes recorded before host_push_staging existed ran without it
                   proactive_host=getattr(p, 'host_push_staging', False),
                   host_after_perception=getattr(p, 'host_push_after_perception', False),
                   room_margin_m=getattr(p, 'perception_room_margin_m', 0.01),
                   jam_recovery=p.jam_recovery,
                   # recorded before inoperable_host_recovery: it came with jam_recovery
                   host_recovery=(p.jam_recovery
                                  or getattr(p, 'inoperable_host_recovery', False)),
                   theta_max=tuple(float(v) for v in p.theta_max),
                   # recordings from before object_min_depth_m went round the sensed footprint
                   object_min_depth_m=getattr(p, 'object_min_depth_m', 0.0),
                   body_shadow=body_shadow)


def held_by_friction_only(obj: PoolObject, theta_max: tuple[float, float, float]) -> bool:
    """Inoperable by its friction alone (f at theta_max), as stall and blocked verdicts find.

    Why it matters: the only inoperable objects jam recovery pushes again. A push whose planar
    force stays below f_max (the loop's controller: max_planar_force_n 20 N, theta_max f 20 N)
    cannot move an object whose friction truly reaches f_max, so it moves only one that was
    jammed, and no inoperable object is displaced; an object inoperable by its spring or damper
    would give under the same force (20 N / k), so it is never pushed again.
    """
    if obj.operable:
        return False
    if obj.theta is None or len(obj.theta) != 3:
        return False
    k, c, f = (float(v) for v in obj.theta)
    return f >= theta_max[2] * (1.0 - 1e-9) and k < theta_max[0] and c < theta_max[1]


@dataclass
class StagingContext:
    """What one update() knows for re-aiming a push."""

    objects: list
    ee_xy: np.ndarray | None
    now_s: float | None
    staging_ok: object   # callable(xy) -> bool, or None
    view: OccupancyView | None = None   # the cost map, for the room beyond an object


@dataclass
class Intent:
    """Where the planner heads now and why."""

    mode: int
    target: np.ndarray
    object_id: int = 0
    reason: str = ''
    approach: bool = False  # plan to the reachable cell nearest target (unconfirmed proof)
    staging: bool = False   # target is a staging point before a push (push_direction)
    avoid: np.ndarray | None = None  # footprint (world) to go round on the way to it
    through: np.ndarray | None = None  # footprint (world) of an object found inoperable that
    #                                    this push may cross (jam recovery of its host)
    push_line_from: np.ndarray | None = None  # a push leg kept on the line from here (world)
    #                                           to target where the map allows it


class MotionIntention:
    """Chooses the planning target from the task target, the current path and the memory pool."""

    def __init__(self, t_conf: float, margin_m: float = 0.005,
                 perception_timeout_s: float = float('inf'), unreachable_confirm_s: float = 0.0,
                 staging: StagingConfig | None = None, perception_push_max_m: float = 0.0,
                 perception_stall_s: float = 0.0, perception_stall_gain: float = 0.2,
                 perception_reach_m: float = 0.07):
        self.staging = staging
        self.perception_push_max_m = perception_push_max_m   # 0: no push-length limit
        self.perception_stall_s = perception_stall_s         # 0: no stall rule
        self.perception_stall_gain = perception_stall_gain
        self.perception_reach_m = perception_reach_m
        self._traces: deque[tuple[float, float]] = deque()   # (now_s, Tr(P)) at the object
        self._push: PushPlan | None = None
        self._push_since_s: float | None = None
        self._push_purpose, self._push_phase = '', ''
        # (id, purpose, settled) -> (sim s, whether a push was chosen) of the last choice
        self._push_decided: dict[tuple[int, str, bool], tuple[float | None, bool]] = {}
        self._jam_recovered: set[int] = set()   # objects whose jammed push was re-aimed
        self.jam_note = ''   # why the last recover_jam found no push (for the node's log)
        self._host_notes: dict[int, str] = {}   # why an inoperable host was not pushed again
        self.push_refusals = PushRefusals()   # why the last push choice found none
        self._last_context: tuple[np.ndarray, StagingContext] | None = None
        self.staging_version = 0   # bumped by every new staging (the planner re-loads its map)
        self.t_conf = t_conf
        self.margin_m = margin_m
        self.perception_timeout_s = perception_timeout_s
        self.unreachable_confirm_s = unreachable_confirm_s
        self._proof_since_s: float | None = None
        self._proof_target = np.full(2, np.nan)
        self.focus_id: int | None = None
        self._focus_since_s: float | None = None
        self._focus_start = np.zeros(2)   # the focus object's displacement as perception began
        self._perception_ended: set[int] = set()   # by perception_timeout_s or the push length
        self.perception_note = ''   # why the last perception ended early (for the node's log)
        self.choice_note = ''   # why a perceived host's clearing push was not re-aimed (the log)

    def take_notes(self) -> list[str]:
        """The notes for the node's log since the last call (each said once), then cleared."""
        notes = [n for n in (self.perception_note, self.choice_note) if n]
        self.perception_note = self.choice_note = ''
        return notes

    def is_modelled(self, obj: PoolObject) -> bool:
        """Theta is trusted: the pool says MODELLED, or an estimate has Tr(P) <= T_conf."""
        return obj.state == MODELLED or (obj.state == ESTIMATING and obj.trace <= self.t_conf)

    def settled(self, obj: PoolObject) -> bool:
        """No more perception: modelled, found inoperable, or its perception timed out."""
        return self.is_modelled(obj) or not obj.operable or obj.id in self._perception_ended

    def on_path(self, obj: PoolObject, path: np.ndarray) -> bool:
        """Whether the object's footprint (or its centroid, without one) touches the path."""
        if len(obj.footprint) >= 3:
            return polyline_polygon_distance(path, obj.footprint) <= self.margin_m
        return polyline_polygon_distance(path, obj.centroid[None, :]) <= 2.0 * self.margin_m

    def update(self, task_target: np.ndarray, path: np.ndarray,
               objects: list[PoolObject], ee_xy: np.ndarray | None = None,
               now_s: float | None = None, staging_ok=None,
               view: OccupancyView | None = None) -> Intent:
        """The intent for this cycle; ``path`` is the current plan in world xy (may be empty).

        ``now_s`` (the node clock, sim time) drives perception_timeout_s; without it no
        perception times out. ``staging_ok(xy) -> bool`` says whether the planner can reach a
        staging point; without it (or without a StagingConfig) every push goes the natural way.
        ``view``: the cost map, so that the room beyond an object counts what the pool has not
        sensed (push_direction.OccupancyView).
        """
        task_target = np.asarray(task_target, dtype=float)
        staged = StagingContext(objects, ee_xy, now_s, staging_ok, view)
        self._last_context = (task_target.copy(), staged)
        for obj in objects:
            if (not obj.operable and self.is_modelled(obj)
                    and point_in_polygon(task_target, obj.footprint)):
                recovery = self._recover_inoperable_host(obj, task_target, staged)
                if recovery is not None:
                    return recovery
                self.focus_id = None
                note = self._host_notes.get(obj.id)
                return Intent(UNREACHABLE, task_target, obj.id,
                              f'task target lies inside inoperable object {obj.id}'
                              + (f' (host recovery: {note})' if note else ''))
        by_id = {obj.id: obj for obj in objects}
        focus = by_id.get(self.focus_id) if self.focus_id is not None else None
        if focus is not None and not self.settled(focus):
            self._end_perception_at_limits(focus, now_s, ee_xy, staged, task_target)
        if focus is not None and not self.settled(focus):
            return self._perceiving(
                Intent(PERCEPTION, focus.centroid.copy(), focus.id,
                       f'perceiving object {focus.id} (Tr(P) = {focus.trace:.3g})'),
                focus, staged, task_target)
        self.focus_id = None
        candidates = [obj for obj in objects
                      if not self.settled(obj) and len(path) > 0 and self.on_path(obj, path)]
        if candidates:
            origin = ee_xy if ee_xy is not None else path[0]
            chosen = min(candidates, key=lambda o: float(np.linalg.norm(o.centroid - origin)))
            self.focus_id = chosen.id
            self._focus_since_s, self._focus_start = now_s, chosen.displacement.copy()
            self._traces.clear()
            return self._perceiving(
                Intent(PERCEPTION, chosen.centroid.copy(), chosen.id,
                       f'unmodelled object {chosen.id} lies on the path'),
                chosen, staged, task_target)
        inside = [obj for obj in objects if point_in_polygon(task_target, obj.footprint)]
        plain = (Intent(MOTION, task_target, 0,
                        f'task target inside operable object {inside[0].id}: push it')
                 if inside else Intent(MOTION, task_target, 0, 'heading for the task target'))
        for obj in self._clearing_order(task_target, by_id):
            intent = self._through_staging(plain, obj, 'clear', staged, task_target)
            if intent.staging:
                return intent
        return plain

    def _perceiving(self, intent: Intent, obj: PoolObject, ctx: StagingContext,
                    task_target: np.ndarray) -> Intent:
        """The perception push of obj; of the task target's host, its clearing push if re-aimed.

        Why: an object within the wrist's radius of the task target has to be pushed clear of
        it anyway, and its perception push, heading for its centroid from the entrance side,
        carries it towards the back wall until it is modelled (E3 objects_6 seed 16,
        2026-12-24: a box holding the target perceived for 9 s and carried 8 cm back, onto the
        wall, before its clearing push was chosen; then the push along the wall no longer met
        it, and the arm stopped 2.7 cm short). The estimator learns theta from any push, so a
        clearing push re-aimed to the side perceives the object as well; once it ends the
        perception push goes on from where it left the arm (the re-aimed way, on the object's
        far side from the staging point).
        """
        pushing_it = self._push is not None and self._push.object_id == obj.id
        if ((self._reaims_clearing() or pushing_it)
                and any(o.id == obj.id for o in self.near_target(task_target, ctx.objects))):
            clearing = self._through_staging(intent, obj, 'clear', ctx, task_target)
            if clearing.staging:
                return clearing
        return self._through_staging(intent, obj, 'perceive', ctx)

    def _end_perception_at_limits(self, focus: PoolObject, now_s: float | None,
                                  ee_xy: np.ndarray | None = None,
                                  ctx: StagingContext | None = None,
                                  task_target: np.ndarray | None = None) -> None:
        """Settle the focus object: perceived too long, pushed far, stalled, or out of room."""
        pushed_m = float(np.linalg.norm(focus.displacement - self._focus_start))
        if (now_s is not None and self._focus_since_s is not None
                and now_s - self._focus_since_s > self.perception_timeout_s):
            why = f'perceived for {now_s - self._focus_since_s:.1f} s'
        elif 0.0 < self.perception_push_max_m <= pushed_m:
            why = f'pushed {pushed_m * 100:.1f} cm'
        elif self._perception_stalled(focus, now_s, ee_xy):
            why = (f'stalled (Tr(P) fell less than {self.perception_stall_gain:.0%} in '
                   f'{self.perception_stall_s:.1f} s with the wrist at it)')
        elif ((room_m := self._host_room_left(focus, ctx, task_target)) is not None
              and room_m < self.staging.room_margin_m - ROOM_TOLERANCE_M):
            why = (f'out of room (it holds the task target, and {room_m * 100:.1f} cm on the '
                   'cost map lie ahead of it along the push)')
        else:
            return
        self._perception_ended.add(focus.id)
        self.perception_note = (f'perception of object {focus.id} ended, {why}: its estimate '
                                f'(Tr(P) = {focus.trace:.3g}) is used as it is')

    def _host_room_left(self, focus: PoolObject, ctx: StagingContext | None,
                        task_target: np.ndarray | None) -> float | None:
        """The room ahead of a host being perceived, on the cost map (None: no such rule).

        With host_after_perception, for an object within the wrist's radius of the task target
        and the wrist at it (perception_reach_m), the free translation along the perception
        push (end effector to centroid) on the map, up to room_margin_m and a step. Why: that
        push carries a host straight back, and in 4 of the 7 E3 ``wall`` cabinets lost again
        on 3583442 it ran on until the host jammed on the back wall and stalled (9 s16 and 10
        s14: proven inoperable, UNREACHABLE at once), where no sideways push clears it any
        more. Stopped short of the wall, the host is settled, and its clearing push is chosen
        then (_may_reaim), on the footprint its perception has sensed, with none of the
        detours that choosing it before the first touch costs (host_push_staging: 103 of 120
        against 107 on E3 seeds 0 to 5 and 12 to 17).
        """
        cfg = self.staging
        if (cfg is None or not cfg.host_after_perception or ctx is None or ctx.view is None
                or ctx.ee_xy is None or task_target is None or len(focus.footprint) < 3):
            return None
        if polyline_polygon_distance(np.asarray(ctx.ee_xy, dtype=float)[None, :],
                                     focus.footprint) > self.perception_reach_m:
            return None
        if all(o.id != focus.id for o in self.near_target(task_target, ctx.objects)):
            return None
        direction = unit(focus.centroid - ctx.ee_xy)
        if direction is None:
            return None
        step = cfg.geometry.step_m
        return room_on_map(ctx.view, ctx.view.object_cells(focus.footprint), direction, step,
                           cfg.room_margin_m + step)

    def _perception_stalled(self, focus: PoolObject, now_s: float | None,
                            ee_xy: np.ndarray | None) -> bool:
        """Tr(P) fell by less than the stall gain over the last stall_s at the object."""
        if self.perception_stall_s <= 0.0 or now_s is None or ee_xy is None:
            return False
        shape = focus.footprint if len(focus.footprint) >= 3 else focus.centroid[None, :]
        if polyline_polygon_distance(np.asarray(ee_xy, dtype=float)[None, :],
                                     shape) > self.perception_reach_m:
            self._traces.clear()   # not at it (yet, or any more): the clock starts again
            return False
        self._traces.append((now_s, focus.trace))
        while len(self._traces) > 1 and now_s - self._traces[1][0] >= self.perception_stall_s:
            self._traces.popleft()   # keep the newest record at least stall_s old first
        then_s, then_trace = self._traces[0]
        return (now_s - then_s >= self.perception_stall_s and np.isfinite(then_trace)
                and focus.trace > (1.0 - self.perception_stall_gain) * then_trace)

    def _clearing_order(self, task_target: np.ndarray,
                        by_id: dict[int, PoolObject]) -> list[PoolObject]:
        """The object of a clearing push under way first, then the objects near the target.

        A push under way is followed even when its object has left the wrist's radius of the
        target on the pool's view (its footprint is re-fitted as the skin senses it; measured:
        E3 objects_12 seed 1, a jam-recovery staging dropped after 0.8 s).
        """
        push = self._push
        first = (by_id.get(push.object_id)
                 if push is not None and self._push_purpose == 'clear' else None)
        near = ([o for o in self.near_target(task_target, list(by_id.values())) if o is not first]
                if self._reaims_clearing() else [])
        return ([first] if first is not None else []) + near

    def _reaims_clearing(self) -> bool:
        """Whether a clearing push may be re-aimed before it starts (_may_reaim, any object).

        Without it only a push under way leads anywhere, and the objects near the target need
        no look every cycle (host recovery alone, the default, finds its object in update()).
        """
        cfg = self.staging
        return cfg is not None and (cfg.proactive or cfg.proactive_host
                                    or cfg.host_after_perception)

    def planner_verdict(self, intent: Intent, failure_reason: str,
                        now_s: float | None = None) -> Intent:
        """The intent after the planner's answer for it ('' when it found a path).

        A proof of unreachability of the task target becomes UNREACHABLE: at once for a target
        outside the map, after unreachable_confirm_s of proofs in a row (node clock ``now_s``)
        for one that rests on the map; before that, MOTION with ``approach`` set.
        """
        if intent.mode != MOTION or intent.staging:
            self._proof_since_s = None   # perceiving changes the map: a fresh clock after it
            return intent                # (a staging point is not the task target)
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

    def _through_staging(self, intent: Intent, obj: PoolObject, purpose: str,
                         ctx: StagingContext, task_target: np.ndarray | None = None) -> Intent:
        """``intent``, or first a push of ``obj`` along a direction with room (push_direction).

        purpose 'perceive': the push is ``intent`` itself (towards the centroid) once the arm
        is at the staging point. 'clear': the object stands within the wrist's radius of the
        task target; it is pushed along the line through the target, the wrist ending there
        (push_end, _decide_push says why), then ``intent``. One choice per object and
        purpose, made when the object first needs pushing (for a clearing push made again
        while the object is perceived until one is taken, _choice_due), and one more once the
        object is settled (perceived) if no push of it is under way: the first choice of a
        clearing push is often made before the skin has touched the object, on a sliver of its
        front face, where the pool shows room the object itself fills (E3 objects_10 seed 6,
        2026-12-24: a 'clear' choice at 1.8 s kept the push straight back; at 13.8 s,
        perceived and 9 cm deep, the same chooser went round to push it left with 10 cm of
        room, and straight back it jammed on the back wall 2 cm short).
        Each phase ends within staging_tolerance_m or after staging_timeout_s.
        """
        cfg = self.staging
        if cfg is None or ctx.staging_ok is None or ctx.ee_xy is None:
            return intent
        key = (obj.id, purpose, self.settled(obj))
        if self._choice_due(key, ctx.now_s):
            under_way = (self._push is not None and self._push.object_id == obj.id
                         and self._push_purpose == purpose)
            may = self._may_reaim(purpose, key[2]) and obj.operable and not under_way
            chosen = may and self._decide_push(obj, purpose, ctx, task_target)
            self._push_decided[key] = (ctx.now_s, chosen or under_way)
            if may and not chosen and key[1:] == ('clear', True):
                self.choice_note = (
                    f'object {obj.id}, perceived, keeps the way the arm comes: ' + (
                        self.push_refusals.describe() if self.push_refusals.candidates
                        else 'it has room enough'))
        push = self._push
        if push is None or push.object_id != obj.id or self._push_purpose != purpose:
            return intent
        goal = push.staging if self._push_phase == 'staging' else push.push_end
        waited = (ctx.now_s - self._push_since_s
                  if ctx.now_s is not None and self._push_since_s is not None else 0.0)
        if (np.linalg.norm(ctx.ee_xy - goal) <= cfg.staging_tolerance_m
                or waited > cfg.staging_timeout_s):
            if self._push_phase == 'staging' and push.push_end is not None:
                self._push_phase, self._push_since_s = 'pushing', ctx.now_s
                self.staging_version += 1
                return self._push_intent(intent, obj, push)
            self._push = None
            return intent
        if self._push_phase == 'pushing':
            return self._push_intent(intent, obj, push)
        d = push.direction
        return Intent(intent.mode, push.staging.copy(), obj.id,
                      f'going round object {obj.id} to push it along ({d[0]:.2f}, {d[1]:.2f}): '
                      f'{push.room_m * 100:.1f} cm of room there, '
                      f'{push.natural_room_m * 100:.1f} cm the way the arm came',
                      staging=True, avoid=push.avoid)

    def _going_round(self, push: PushPlan, staging_ok) -> PushPlan:
        """The push with what the way to its staging point avoids: the object's likely extent.

        The footprint carried on along the arm's way (push_direction.likely_extent), unless
        that covers the staging point itself (a push back towards the arm). With the arm's body
        shadow known, the way keeps the whole body off that extent (where_body_meets) and the
        push starts where the body is clear of it, further back on the same line, as long as
        that staging point is still reachable. Why: going round a host, the links above the
        wrist pressed it onto the back wall before the sideways push began (E3 objects_6 seed
        16, 2026-12-24: lbr_iiwa_link_6 at 10.9 N, 19 cm up, the box 6 cm back by then).
        """
        cfg = self.staging
        extent = likely_extent(push.footprint, push.natural, cfg.object_min_depth_m)
        if point_in_polygon(push.staging, extent):
            return replace(push, avoid=push.footprint)
        if cfg.body_shadow is not None and len(cfg.body_shadow) >= 3:
            kept_off = where_body_meets(extent, cfg.body_shadow)
            staging = backed_off(push.staging, push.direction, kept_off, cfg.geometry.step_m,
                                 cfg.max_push_m)
            if staging is not None and staging_ok(staging):
                return replace(push, staging=staging, avoid=kept_off)
        return replace(push, avoid=extent)

    def _choice_due(self, key: tuple[int, str, bool], now_s: float | None) -> bool:
        """Whether to choose a push for (id, purpose, settled) now.

        Once per key, except a clearing push while its object is still being perceived, which
        is chosen again every reconsider_s until one is taken: the skin senses the object
        deeper as the perception push goes on, and a first look at its front face shows room
        straight back that the object itself fills (E3 objects_6 seed 16, 2026-12-24: the
        box holding the target kept the natural way on its first look at 13.7 s; by 15.5 s, 3
        cm deeper, the same chooser went round to push it along the wall with 10 cm of room).
        """
        if key not in self._push_decided:
            return True
        then_s, chosen = self._push_decided[key]
        _, purpose, settled = key
        return (not chosen and purpose == 'clear' and not settled and now_s is not None
                and then_s is not None and now_s - then_s >= self.staging.reconsider_s)

    def _may_reaim(self, purpose: str, settled: bool) -> bool:
        """Whether a push of this purpose is re-aimed before it starts (not after a jam)."""
        cfg = self.staging
        return cfg.proactive or (purpose == 'clear' and (
            cfg.proactive_host or (cfg.host_after_perception and settled)))

    def _push_intent(self, intent: Intent, obj: PoolObject, push: PushPlan) -> Intent:
        """The push leg of a clearing push, kept to its line (``push_line_from``).

        Why: a path that curves round the object pushes it the old way (measured 2026-12-17,
        E3 objects_11 seed 2: the planner's path from the staging point dipped 6 cm towards the
        entrance and met the box from the front again, where it had jammed), and so does a
        straight one re-drawn each cycle from wherever the contact has deflected the compliant
        arm (the same cabinet: it slid 5 cm down the box's slanted face).
        """
        d = push.direction
        return Intent(intent.mode, push.push_end.copy(), obj.id,
                      f'pushing object {obj.id} along ({d[0]:.2f}, {d[1]:.2f}) clear of the '
                      'task target', staging=True,
                      through=None if obj.operable else obj.footprint.copy(),
                      push_line_from=push.staging.copy())

    def recover_jam(self, blocked_direction: np.ndarray,
                    now_s: float | None = None) -> PushPlan | None:
        """Re-aim the push of an object holding the arm beside the task target.

        Called when the arm has pressed towards the task target (along ``blocked_direction``,
        world) without progress: the object it pushes has jammed, against a wall or its
        neighbours, though the pool and the map showed room (the skin has seldom sensed what is
        behind it). Why not give up: a jammed object is stuck one way, not every way (E3
        objects_11 seed 2 and objects_12 seed 1: the arm held 7 to 8 mm short of the target at
        11 to 18 N for the rest of the episode, the wrist on an object 4 to 5 cm behind the
        target that this push had proven inoperable, stall bound). So, once per object within
        the wrist's radius of the target and near the end effector (_holds_arm; nearest the
        target first), operable or inoperable by friction alone (held_by_friction_only), a push
        turned at least blocked_cone_rad from the jammed one is chosen as push_direction does
        (room, a reachable staging point), and the intent goes round to it; the push leg may
        cross an inoperable object's cells (``through``). None when no object has such a push
        (``jam_note`` says why): the arm presses on. The objects and the map are those of the
        last update(); ``now_s`` starts the staging clock.
        """
        cfg = self.staging
        if cfg is None or not cfg.jam_recovery or self._last_context is None:
            return None
        task_target, ctx = self._last_context
        if ctx.staging_ok is None or ctx.ee_xy is None:
            return None
        ctx = replace(ctx, now_s=now_s if now_s is not None else ctx.now_s)
        tried = []
        for obj in self.near_target(task_target, ctx.objects):
            if obj.id in self._jam_recovered or not self._holds_arm(obj, ctx.ee_xy):
                continue
            if not obj.operable and not held_by_friction_only(obj, cfg.theta_max):
                continue
            self._jam_recovered.add(obj.id)
            self._end_proactive_clearing(obj.id)
            if self._decide_push(obj, 'clear', ctx, task_target, blocked_direction):
                return self._push
            tried.append(f'object {obj.id}: {self.push_refusals.describe()}')
        self.jam_note = ('no push with room and a reachable staging point outside the jammed '
                         f'cone; {"; ".join(tried)}' if tried else
                         'no object near both the target and the arm left to push')
        return None

    def _end_proactive_clearing(self, object_id: int) -> None:
        """No more proactive clearing choices for this object: a jam recovery's push rules it."""
        self._push_decided.update({(object_id, 'clear', settled): (None, True)
                                   for settled in (False, True)})

    def _holds_arm(self, obj: PoolObject, ee_xy: np.ndarray) -> bool:
        """Whether obj may be what holds the arm: its footprint near the wrist.

        With holding_margin_m beyond the wrist's radius, as the pool's footprint of a pushed
        object lags it (E3 objects_11 seed 2: 5.53 cm from the end effector of a wrist of
        5.3 cm resting on it).
        """
        reach = self.staging.wrist_radius_m + self.staging.holding_margin_m
        return polyline_polygon_distance(ee_xy[None, :], obj.footprint) <= reach

    def _recover_inoperable_host(self, obj: PoolObject, task_target: np.ndarray,
                                 ctx: StagingContext) -> Intent | None:
        """A push of the inoperable object holding the task target another way, or None.

        Once per object, only for the object the arm was pushing (near the end effector,
        _holds_arm), and only when friction alone makes it inoperable
        (held_by_friction_only): its stall or blocked verdict (perception's estimator) proves
        that push failed, which a jam against a wall or a neighbour does as well as a fixed
        object (E3 objects_9 seed 5: every object movable, the one holding the target proven
        inoperable 16 N into its first push). The push along another direction is chosen as
        recover_jam does and may cross the object's cells (``through``); a fixed object stays
        put under it, and after it the target is still inside: UNREACHABLE.

        On by default (host_recovery, the planner's inoperable_host_recovery), unlike the rest
        of jam recovery: it acts only in the cycle that would otherwise end the task
        UNREACHABLE, so it changes nothing in a task that does not end so, and in the paper's
        experiments every such verdict is a jam (E3 and E4 hold no inoperable movable object
        and no target inside a fixed one): on 365a4d4 the E3 losses 13 s20 and 13 s22 ended so
        after the blocked test held the host, a light box pushed 9 cm, against the back wall
        at 20 N and against a neighbour at 13 N.
        """
        cfg, push = self.staging, self._push
        if cfg is None or not cfg.host_recovery or ctx.ee_xy is None or ctx.staging_ok is None:
            return None
        active = (push is not None and push.object_id == obj.id
                  and self._push_purpose == 'clear')
        if not active:
            if obj.id in self._jam_recovered:
                self._host_notes.setdefault(obj.id, 'pushed another way once already')
                return None
            note = self._host_refusal(obj, task_target, ctx)
            if note:
                self._host_notes[obj.id] = note
                return None
            self._jam_recovered.add(obj.id)
            self._end_proactive_clearing(obj.id)
            self._host_notes[obj.id] = 'pushed another way once, the target still inside'
            if not self._decide_push(obj, 'clear', ctx, task_target,
                                     unit(task_target - ctx.ee_xy)):
                self._host_notes[obj.id] = ('no push with room and a reachable staging point '
                                            'outside the jammed cone: '
                                            + self.push_refusals.describe())
                return None
        plain = Intent(MOTION, task_target, 0,
                       f'task target inside object {obj.id}, found inoperable pushed this way: '
                       'pushing it another way')
        intent = self._through_staging(plain, obj, 'clear', ctx, task_target)
        return intent if intent.staging else None

    def _host_refusal(self, obj: PoolObject, task_target: np.ndarray,
                      ctx: StagingContext) -> str:
        """Why the inoperable host of the task target is not pushed again ('' : it may be).

        Said in the UNREACHABLE reason, since a user reading that verdict needs to know
        whether jam recovery looked at the object at all (E3 objects_9 seed 5, 2026-12-22:
        UNREACHABLE with jam recovery on and nothing in the log to say why it did not act).
        """
        if not held_by_friction_only(obj, self.staging.theta_max):
            return 'inoperable by its spring or damper, never pushed again'
        if unit(task_target - ctx.ee_xy) is None:
            return 'the end effector stands at the target'
        if not self._holds_arm(obj, ctx.ee_xy):
            return 'the arm was not the one pushing it'
        return ''

    def _decide_push(self, obj: PoolObject, purpose: str, ctx: StagingContext,
                     task_target: np.ndarray | None,
                     blocked_direction: np.ndarray | None = None) -> bool:
        """Choose a push for obj (push_direction.choose_push); True when one was set."""
        cfg = self.staging
        obstacles = [o.footprint for o in ctx.objects if o.id != obj.id and len(o.footprint) >= 3]
        if purpose == 'perceive':
            def needed(_direction):
                return cfg.perception_push_m
            natural = obj.centroid - ctx.ee_xy
        else:
            def needed(direction):
                return clear_shift(obj.footprint, direction, task_target, cfg.wrist_radius_m,
                                   cfg.geometry, cfg.max_push_m)
            natural = task_target - ctx.ee_xy
        cone, through = None, obj.centroid
        if blocked_direction is not None:
            natural, cone = blocked_direction, cfg.blocked_cone_rad
        # a clearing push runs through the task target and ends there: every movable object
        # is held by a spring to where it stood (theta's k), so one pushed aside and let go
        # slides back before the arm, coming round again, reaches the target (measured
        # 2026-12-17, E3 objects_12 seed 1: a box pushed 5 cm sideways was back 3 cm of it 4 s
        # later, the wrist 5.7 cm from it again; objects_11 seed 2 the same). Ending at the
        # target, the wrist itself holds the object clear. And a line through the target is
        # one through the part of the object that has to move: through the pool's centroid,
        # which lies towards the faces the skin has sensed, a sideways push met a host box 5 cm
        # below its centre and turned it onto the back wall (E3 objects_6 seed 16, 2026-12-24).
        clearing = purpose == 'clear'
        if clearing:
            through = task_target
        refusals = PushRefusals()
        plan = choose_push(obj.id, obj.footprint, through, natural, needed, obstacles,
                           cfg.geometry, ctx.staging_ok, cfg.max_push_m, ctx.view, cone,
                           refusals=refusals,
                           sideways=clearing and blocked_direction is None)
        if plan is None:
            self.push_refusals = refusals
            return False
        if clearing:
            plan = replace(plan, push_end=task_target.copy())
        plan = self._going_round(plan, ctx.staging_ok)   # once, not every cycle
        self._push, self._push_purpose, self._push_phase = plan, purpose, 'staging'
        self._push_since_s = ctx.now_s
        self.staging_version += 1
        return True

    def near_target(self, task_target: np.ndarray, objects: list[PoolObject]) -> list[PoolObject]:
        """Objects within the wrist's radius of the task target, nearest first.

        Inoperable ones too: jam recovery may push those (recover_jam), re-aiming before a push
        does not (_through_staging).
        """
        if self.staging is None:
            return []
        radius = self.staging.wrist_radius_m
        # the exact distance only where the bounding box is near: this runs every cycle
        # (50 Hz) over the whole pool whenever a push may be re-aimed
        distance = {o.id: polyline_polygon_distance(task_target[None, :], o.footprint)
                    for o in objects if len(o.footprint) >= 3
                    and box_distance(task_target, o.footprint) < radius}
        return sorted((o for o in objects if distance.get(o.id, np.inf) < radius),
                      key=lambda o: distance[o.id])
