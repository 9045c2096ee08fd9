"""The memory pool (paper IV-C): every object the skin has sensed, kept object-centric.

Proximity has a low spatial resolution, so single rays mean little; accumulated over time
they outline objects. Each hit joins the object it lies near (within cluster_radius_m of one
of its points) or starts a new one; a hit that bridges objects nobody has touched yet merges
them (they were one object seen in parts). Neither may make an object wider than
max_object_extent_m: neighbours a few mm apart are within cluster_radius_m of each other, so
without the cap the first object pushed grew over its neighbours (in E3 up to 31.5 cm across,
the cabinet's widest object being 14.4 cm), held task targets no true object held, and
proven inoperable ended episodes UNREACHABLE. Contacts are associated the same way and feed the
object's interaction tracker and theta estimator. A pushed object moves: its points shift by
the contact displacement along the push direction, so the pool follows what the arm does.

Walls (within wall_margin_m of the workspace's x limits and beyond its y limits) and the
shelf (hits below shelf_hit_max_z_m) are structure, not objects, and never enter the pool.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from paip_perception.estimator import EstimatorConfig, ThetaEstimator
from paip_perception.frames import ContactReading, EeState, ProximityScan, TactileFrame
from paip_perception.geometry import convex_hull, polygon_centroid
from paip_perception.interaction import InteractionConfig, InteractionPair, InteractionTracker
from paip_perception.workspace import Workspace

UNMODELLED = 0
ESTIMATING = 1
MODELLED = 2


@dataclass(frozen=True)
class PoolConfig:
    """Clustering and bookkeeping of the pool."""

    cluster_radius_m: float = 0.02
    contact_association_m: float = 0.03
    point_resolution_m: float = 0.003
    max_points_per_object: int = 400
    wall_margin_m: float = 0.006
    shelf_hit_max_z_m: float = 0.005
    carve_radius_m: float = 0.003
    carve_margin_m: float = 0.01
    sweep_max_z_m: float = 0.14
    max_object_extent_m: float = 0.16  # no object grows wider than this, m (0: no cap)


@dataclass
class PoolObject:
    """One object: surface points, theta estimate and state."""

    id: int
    _points: np.ndarray
    estimator: ThetaEstimator
    touched: bool = False
    modelled_latched: bool = False
    first_seen_s: float = 0.0
    last_seen_s: float = 0.0
    contact_count: int = 0
    displacement: np.ndarray = field(default_factory=lambda: np.zeros(2))
    path_m: float = 0.0
    _hull: np.ndarray | None = field(default=None, repr=False)
    _version: int = 0
    _hull_version: int = -1

    @property
    def points(self) -> np.ndarray:
        """Surface points in world (N, 2); assigning a new array invalidates the hull."""
        return self._points

    @points.setter
    def points(self, value: np.ndarray) -> None:
        self._points = value
        self._version += 1

    @property
    def state(self) -> int:
        """UNMODELLED (never touched), ESTIMATING, or MODELLED (latched once reached)."""
        if self.estimator.modelled:
            self.modelled_latched = True
        if self.modelled_latched:
            return MODELLED
        return ESTIMATING if self.touched else UNMODELLED

    def footprint(self) -> np.ndarray:
        """Convex hull of the surface points, counter-clockwise (M, 2), cached per point set."""
        if self._hull_version != self._version:
            self._hull = convex_hull(self._points)
            self._hull_version = self._version
        return self._hull

    def centroid(self) -> np.ndarray:
        """Area centroid of the footprint."""
        return polygon_centroid(self.footprint())


class MemoryPool:
    """Object-centric store of proximity hits, contacts and theta estimates."""

    def __init__(self, workspace: Workspace, config: PoolConfig | None = None,
                 estimator_config: EstimatorConfig | None = None,
                 interaction_config: InteractionConfig | None = None) -> None:
        self.workspace = workspace
        self.config = config or PoolConfig()
        self.estimator_config = estimator_config or EstimatorConfig()
        self.tracker = InteractionTracker(interaction_config)
        self.objects: dict[int, PoolObject] = {}
        self._next_id = 1

    def reset(self) -> None:
        """Empty the pool; ids start again from 1."""
        self.objects.clear()
        self.tracker.reset()
        self._next_id = 1

    # ----------------------------------------------------------------- proximity
    def object_points(self, xy: np.ndarray) -> np.ndarray:
        """Mask of hit points (N, 2) that may belong to objects (not walls)."""
        m = self.config.wall_margin_m
        ws = self.workspace
        return ((xy[:, 0] > ws.min_x_m + m) & (xy[:, 0] < ws.max_x_m - m)
                & (xy[:, 1] >= ws.min_y_m) & (xy[:, 1] < ws.max_y_m - m))

    def add_proximity(self, scan: ProximityScan) -> Counter:
        """Carve stale points, then cluster the scan's object hits; return what happened."""
        stats: Counter = Counter()
        stats['carved_points'] += self.carve(scan)
        pts = scan.hit_points
        if len(pts) == 0:
            return stats
        keep = (pts[:, 2] > self.config.shelf_hit_max_z_m) & self.object_points(pts[:, :2])
        stats['structure_hits'] += int((~keep).sum())
        hits = pts[keep, :2]
        stats['object_hits'] += len(hits)
        for xy in self._add_unambiguous(hits, scan.stamp_s):
            self._add_hit(xy, scan.stamp_s)
        return stats

    def _add_unambiguous(self, hits: np.ndarray, stamp_s: float) -> np.ndarray:
        """Add, in one pass, the hits near exactly one object; return the others.

        One distance matrix per scan instead of a loop over hits and objects; the hits near no
        object (new objects) or near several (merges) go through the sequential path.
        """
        if len(hits) == 0 or not self.objects:
            return hits
        objs = list(self.objects.values())
        near = np.empty((len(hits), len(objs)), dtype=bool)
        nearest = np.empty((len(hits), len(objs)))
        for j, obj in enumerate(objs):
            d = np.linalg.norm(hits[:, None, :] - obj.points[None, :, :], axis=2).min(axis=1)
            nearest[:, j] = d
            near[:, j] = (d <= self.config.cluster_radius_m) & self._fits(obj, hits)
        count = near.sum(axis=1)
        grown = []
        for j, obj in enumerate(objs):
            mine = (count == 1) & near[:, j]
            if not mine.any():
                continue
            obj.last_seen_s = stamp_s
            fresh = hits[mine & (nearest[:, j] >= self.config.point_resolution_m)]
            if len(fresh):
                res = max(self.config.point_resolution_m, 1e-6)
                _, first = np.unique(np.floor(fresh / res), axis=0, return_index=True)
                fresh = fresh[np.sort(first)]
                self._append_points(obj, fresh)
                grown.append((obj.id, fresh))
        for oid, fresh in grown:
            if oid not in self.objects:
                continue
            bridged = [other.id for other in self.objects.values() if other.id != oid
                       and np.linalg.norm(fresh[:, None, :] - other.points[None, :, :],
                                          axis=2).min() <= self.config.cluster_radius_m]
            if bridged:
                self._merge([oid, *bridged])
        return hits[count != 1]

    def _append_points(self, obj: PoolObject, xy: np.ndarray) -> None:
        """Append points and keep the newest max_points_per_object."""
        obj.points = np.vstack([obj.points, xy])
        cap = self.config.max_points_per_object
        if len(obj.points) > cap:
            obj.points = obj.points[-cap:]

    def carve(self, scan: ProximityScan) -> int:
        """Remove object points that a ray of this scan passed clearly through.

        A ray that travels through a stored surface point (within carve_radius_m of it) and
        ends at least carve_margin_m beyond it proves that the surface is no longer there:
        the object was pushed away or slid. This is ray carving as in occupancy mapping; the
        margin keeps a ray that ends on the same surface from erasing it. Only rays starting
        at most sweep_max_z_m above the shelf carve: higher rays (the wrist and forearm rings)
        pass over short objects, and in the bridge they carved real objects away. Objects left
        without points are dropped unless they were touched (their estimate is kept).
        """
        if not self.objects or len(scan.ranges) == 0:
            return 0
        origins = scan.origins[:, :2]
        dirs = scan.directions[:, :2]
        norms = np.linalg.norm(dirs, axis=1)
        flat = (norms > 0.5) & (scan.origins[:, 2] <= self.config.sweep_max_z_m)
        if not flat.any():
            return 0
        origins, dirs = origins[flat], dirs[flat] / norms[flat, None]
        ends = scan.ranges[flat] * norms[flat]
        objs = list(self.objects.values())
        sizes = [len(o.points) for o in objs]
        pts = np.vstack([o.points for o in objs])
        # only points inside the box the rays sweep can be carved (rays are a few cm long)
        lo = np.minimum(origins, origins + dirs * ends[:, None]).min(axis=0) - 1e-3
        hi = np.maximum(origins, origins + dirs * ends[:, None]).max(axis=0) + 1e-3
        candidate = np.flatnonzero(((pts >= lo) & (pts <= hi)).all(axis=1))
        if len(candidate) == 0:
            return 0
        rel = pts[None, candidate, :] - origins[:, None, :]
        along = rel[..., 0] * dirs[:, None, 0] + rel[..., 1] * dirs[:, None, 1]
        across = np.abs(rel[..., 0] * dirs[:, None, 1] - rel[..., 1] * dirs[:, None, 0])
        hit = ((along > 0.0) & (along < ends[:, None] - self.config.carve_margin_m)
               & (across < self.config.carve_radius_m)).any(axis=0)
        if not hit.any():
            return 0
        gone_all = np.zeros(len(pts), dtype=bool)
        gone_all[candidate[hit]] = True
        carved = 0
        for obj, gone in zip(objs, np.split(gone_all, np.cumsum(sizes)[:-1])):
            if not gone.any():
                continue
            if gone.all():
                if obj.touched:
                    continue
                carved += int(gone.sum())
                self.tracker.forget(obj.id)
                del self.objects[obj.id]
                continue
            carved += int(gone.sum())
            obj.points = obj.points[~gone]
        return carved

    def _near(self, xy: np.ndarray, radius_m: float) -> list[tuple[float, int]]:
        """(distance, id) of objects with a point within radius_m of xy, nearest first."""
        found = []
        for obj in self.objects.values():
            d = float(np.min(np.linalg.norm(obj.points - xy, axis=1)))
            if d <= radius_m and self._fits(obj, xy.reshape(1, 2))[0]:
                found.append((d, obj.id))
        return sorted(found)

    def _add_hit(self, xy: np.ndarray, stamp_s: float) -> None:
        near = self._near(xy, self.config.cluster_radius_m)
        if not near:
            self._create(xy, stamp_s)
            return
        target = self._merge([oid for _, oid in near])
        self._add_point(target, xy, stamp_s)

    def _create(self, xy: np.ndarray, stamp_s: float) -> PoolObject:
        obj = PoolObject(self._next_id, np.asarray(xy, float).reshape(1, 2),
                         ThetaEstimator(self.estimator_config), first_seen_s=stamp_s,
                         last_seen_s=stamp_s)
        self.objects[obj.id] = obj
        self._next_id += 1
        return obj

    def _merge(self, ids: list[int]) -> PoolObject:
        """Merge untouched objects among ids into the best one; return the one kept.

        A merge that would make the kept object wider than max_object_extent_m is refused: no
        object of the cabinet is that wide, so the hit bridging the two is ambiguous (two
        neighbours a few mm apart), not proof of one object. Why: in E3 objects_9 seed 5 the
        first object pushed absorbed its neighbours until its footprint was 26 to 31 cm
        across, held the task target that lay in no true object, and once proven inoperable
        ended the episode UNREACHABLE (docs/results/HISTORY.md, "The footprint behind 9 s5's
        UNREACHABLE" and "Jam recovery measured, why it finds no push, and the pool's objects
        capped at 16 cm").
        """
        objs = [self.objects[i] for i in ids]
        keep = max(objs, key=lambda o: (o.estimator.samples, o.touched, -o.id))
        for other in objs:
            if other is keep or other.touched or self._too_wide(keep, other):
                continue
            keep.points = np.vstack([keep.points, other.points])
            keep.first_seen_s = min(keep.first_seen_s, other.first_seen_s)
            self.tracker.forget(other.id)
            del self.objects[other.id]
        return keep

    def _too_wide(self, keep: PoolObject, other: PoolObject) -> bool:
        """Whether keep and other together would be wider than max_object_extent_m."""
        cap = self.config.max_object_extent_m
        if cap <= 0.0:
            return False
        corners = np.vstack([keep.footprint(), other.footprint()])
        return float(np.max(np.linalg.norm(corners[:, None] - corners[None], axis=2))) > cap

    def _fits(self, obj: PoolObject, xy: np.ndarray) -> np.ndarray:
        """Mask of points (N, 2) that leave obj no wider than max_object_extent_m."""
        cap = self.config.max_object_extent_m
        if cap <= 0.0:
            return np.ones(len(xy), dtype=bool)
        corners = obj.footprint()
        return np.linalg.norm(xy[:, None, :] - corners[None, :, :], axis=2).max(axis=1) <= cap

    def _add_point(self, obj: PoolObject, xy: np.ndarray, stamp_s: float) -> None:
        """Add a point unless one lies within point_resolution_m; cap the count (oldest go)."""
        obj.last_seen_s = stamp_s
        if np.min(np.linalg.norm(obj.points - xy, axis=1)) < self.config.point_resolution_m:
            return
        self._append_points(obj, np.asarray(xy, float).reshape(1, 2))

    # ----------------------------------------------------------------- contact
    def add_contacts(self, frame: TactileFrame, ee: EeState | None,
                     ) -> list[tuple[int, InteractionPair | None, str]]:
        """Associate the frame's contacts with objects and update their estimates.

        Returns (object id, pair, estimator outcome) per object in contact. Objects touched
        before but not in this frame lose contact (their next touch is a new onset).
        """
        groups: dict[int, list[ContactReading]] = {}
        for contact in frame.contacts:
            # the shelf below, and the cabinet walls (the elbow's skin touches them), are
            # structure: not objects to create or push
            if contact.point[2] < -0.01 or not self.object_points(contact.point[None, :2])[0]:
                continue
            obj = self._object_for_contact(contact.point[:2], frame.stamp_s)
            groups.setdefault(obj.id, []).append(contact)
        for obj in self.objects.values():
            if obj.id not in groups:
                self.tracker.lose_contact(obj.id)
        results = []
        if ee is None:
            return results
        for oid, contacts in groups.items():
            obj = self.objects[oid]
            obj.touched = True
            obj.contact_count += 1
            obj.last_seen_s = frame.stamp_s
            pair, shift = self.tracker.step(oid, contacts, ee, frame.stamp_s)
            if shift.any():
                obj.points = obj.points + shift
                obj.displacement = obj.displacement + shift
                obj.path_m += float(np.linalg.norm(shift))
            sample = self.tracker.frame_sample(oid)
            if sample is not None:
                # moved: over the object's whole history, since a re-touch in a new direction
                # starts a new dx reference while the object's spring still holds all of it
                dx, dx_dot, force, moved = sample
                sample = (dx, dx_dot, force, max(moved, obj.path_m))
            if sample is not None and obj.estimator.observe_frame(*sample,
                                                                  stamp_s=frame.stamp_s):
                results.append((oid, pair, 'stall'))
            if pair is None:
                results.append((oid, None, 'transient'))
                continue
            self._add_point(obj, pair.contact_xy, frame.stamp_s)
            outcome = obj.estimator.update(pair.dx_m, pair.dx_dot_m_s, pair.force_n,
                                           frame.stamp_s)
            results.append((oid, pair, outcome))
        return results

    def _object_for_contact(self, xy: np.ndarray, stamp_s: float) -> PoolObject:
        """The object the contact touches: the nearest one within reach, else a new one."""
        near = self._near(xy, self.config.contact_association_m)
        if near:
            return self.objects[near[0][1]]
        return self._create(xy, stamp_s)

    # ----------------------------------------------------------------- views
    def all_points(self) -> np.ndarray:
        """Every object's points stacked (N, 2)."""
        if not self.objects:
            return np.zeros((0, 2))
        return np.vstack([o.points for o in self.objects.values()])

    def sorted_objects(self) -> list[PoolObject]:
        """Objects by id."""
        return [self.objects[i] for i in sorted(self.objects)]
