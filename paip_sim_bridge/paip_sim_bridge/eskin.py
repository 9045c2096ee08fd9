"""The e-skin: skin units on the distal links, each with proximity rays and a contact sensor.

Layout: rings of units around the last three links (``lbr_iiwa_link_5..7``), plus contact-only
rings (no rays) on the elbow links (``lbr_iiwa_link_3..4``). Each unit sits on
the link surface (found once by casting inward rays at the link in the zero configuration) and
looks outward along its surface normal. Proximity rays fan out from the unit within its angular
sector and are turned horizontal (into the shelf plane, where the objects are). The rays are cast
in a second client that holds only the environment, because casting where the arm's meshes are
is 20 times slower.

Contacts: ``getContactPoints(robot)`` grouped by the unit nearest to each contact point on its
link; a unit reports the total normal force on its patch, the force-weighted contact point and
the force-weighted normal (from the object into the skin), with Gaussian force noise.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet as pb

# (link index, link-frame z of the ring in m, units around the ring)
DEFAULT_RINGS = ((6, 0.0, 8), (6, 0.03, 8), (5, 0.0, 8), (4, 0.12, 8))
# Contact-only rings on the elbow (lbr_iiwa_link_3 and link_4): no proximity rays (they sit
# 0.4 to 0.6 m up, above every object, and would only see the walls), but their contacts are
# reported, so the controller's supervisor backs off when the elbow meets a side wall: without
# them it pressed on unseen to 92-245 N (the damage limit is 80 N) in every catastrophe of the
# E3 / E4 / E5 runs of 2026-12-13.
CONTACT_ONLY_RINGS = ((2, 0.0, 4), (3, 0.0, 4))
SURFACE_OFFSET_M = 0.002


@dataclass(frozen=True)
class SkinLayout:
    """Skin units (surface point and outward normal in their link frame) and their rays."""

    unit_links: np.ndarray      # (U,) link index of each unit
    unit_points: np.ndarray     # (U, 3) link-frame surface point
    unit_normals: np.ndarray    # (U, 3) link-frame outward normal
    link_names: tuple[str, ...]  # (U,) link name of each unit
    ray_units: np.ndarray       # (R,) unit of each ray
    ray_azimuths: np.ndarray    # (R,) fan offset of each ray about the unit normal, rad

    @property
    def unit_count(self) -> int:
        """Number of skin units."""
        return len(self.unit_links)

    @property
    def ray_count(self) -> int:
        """Number of proximity rays."""
        return len(self.ray_units)


def _frame_matrix(position: tuple, orientation: tuple) -> tuple[np.ndarray, np.ndarray]:
    """Rotation matrix and translation of a pose."""
    rot = np.array(pb.getMatrixFromQuaternion(orientation)).reshape(3, 3)
    return rot, np.asarray(position)


def link_frames(client: int, body: int, links: list[int]) -> dict[int, tuple]:
    """World rotation and origin of each link's URDF frame."""
    states = pb.getLinkStates(body, links, computeForwardKinematics=1, physicsClientId=client)
    return {link: _frame_matrix(s[4], s[5]) for link, s in zip(links, states)}


def build_layout(client: int, body: int, link_names: list[str], ray_count: int,
                 rings: tuple = DEFAULT_RINGS,
                 contact_rings: tuple = CONTACT_ONLY_RINGS) -> SkinLayout:
    """Find each unit's surface point by casting at the link in the zero configuration.

    The arm's joints are put at zero for the casts and restored afterwards. The units of
    ``contact_rings`` come after those of ``rings`` and get no rays.
    """
    joints = list(range(pb.getNumJoints(body, physicsClientId=client)))
    saved = [s[0] for s in pb.getJointStates(body, joints, physicsClientId=client)]
    for j in joints:
        pb.resetJointState(body, j, 0.0, physicsClientId=client)
    links, points, normals, sectors = [], [], [], []
    frames = link_frames(client, body, sorted({r[0] for r in rings + contact_rings}))
    for link, z, count in rings + contact_rings:
        rot, origin = frames[link]
        for k in range(count):
            angle = 2.0 * math.pi * k / count
            normal = np.array([math.cos(angle), math.sin(angle), 0.0])
            centre = np.array([0.0, 0.0, z])
            start = origin + rot @ (centre + 0.3 * normal)
            end = origin + rot @ centre
            hits = pb.rayTestBatch([start.tolist()], [end.tolist()], physicsClientId=client)
            hit = hits[0]
            if hit[0] == body and hit[1] == link:
                surface = rot.T @ (np.asarray(hit[3]) - origin)
            else:
                surface = centre + 0.05 * normal
            links.append(link)
            sectors.append(2.0 * math.pi / count)
            points.append(surface + SURFACE_OFFSET_M * normal)
            normals.append(normal)
    for j, value in zip(joints, saved):
        pb.resetJointState(body, j, value, physicsClientId=client)
    ray_unit_count = sum(count for _, _, count in rings)
    ray_units = np.repeat(np.arange(ray_unit_count), ray_count // ray_unit_count)
    ray_units = np.sort(np.concatenate([ray_units, np.arange(ray_count % ray_unit_count)]))
    azimuths = np.zeros(ray_count)
    for u in range(ray_unit_count):
        idx = np.flatnonzero(ray_units == u)
        n = len(idx)
        if n:
            azimuths[idx] = ((np.arange(n) + 0.5) / n - 0.5) * sectors[u]
    return SkinLayout(np.array(links), np.array(points), np.array(normals),
                      tuple(link_names[lk] for lk in links), ray_units, azimuths)


@dataclass(frozen=True)
class ProximityReading:
    """One cast of every ray, world frame."""

    unit_ids: np.ndarray   # (R,) uint32
    origins: np.ndarray    # (R, 3)
    directions: np.ndarray  # (R, 3) unit vectors
    ranges: np.ndarray     # (R,) m, max_range_m when nothing was hit
    min_range_m: float
    max_range_m: float


@dataclass(frozen=True)
class TactileReading:
    """Units in contact (ordered by unit id), world frame."""

    unit_count: int
    unit_ids: np.ndarray    # (C,)
    link_names: tuple[str, ...]
    points: np.ndarray      # (C, 3)
    normals: np.ndarray     # (C, 3) from the object into the skin
    forces_n: np.ndarray    # (C,) >= 0


class ESkin:
    """Proximity casts and contact grouping for one arm, using a layout."""

    def __init__(self, layout: SkinLayout, range_m: float = 0.05, min_range_m: float = 0.002,
                 noise_n: float = 0.0, seed: int = 0):
        self.layout = layout
        self.range_m = range_m
        self.min_range_m = min_range_m
        self.noise_n = noise_n
        self.rng = np.random.default_rng(seed)
        self.links = sorted(set(layout.unit_links.tolist()))
        cos, sin = np.cos(layout.ray_azimuths), np.sin(layout.ray_azimuths)
        self._fan = np.stack([cos, sin], axis=1)

    def unit_world(self, frames: dict[int, tuple]) -> tuple[np.ndarray, np.ndarray]:
        """World surface points and normals of every unit."""
        lay = self.layout
        points = np.empty((lay.unit_count, 3))
        normals = np.empty((lay.unit_count, 3))
        for link in self.links:
            rot, origin = frames[link]
            sel = lay.unit_links == link
            points[sel] = lay.unit_points[sel] @ rot.T + origin
            normals[sel] = lay.unit_normals[sel] @ rot.T
        return points, normals

    def rays(self, frames: dict[int, tuple]) -> tuple[np.ndarray, np.ndarray]:
        """World origins and horizontal directions of every ray."""
        points, normals = self.unit_world(frames)
        units = self.layout.ray_units
        horiz = normals[:, :2].copy()
        norm = np.linalg.norm(horiz, axis=1, keepdims=True)
        flat = norm[:, 0] < 1e-3
        horiz[flat] = [1.0, 0.0]
        horiz /= np.where(flat[:, None], 1.0, norm)
        base = horiz[units]
        c, s = self._fan[:, 0], self._fan[:, 1]
        dirs = np.zeros((len(units), 3))
        dirs[:, 0] = c * base[:, 0] - s * base[:, 1]
        dirs[:, 1] = s * base[:, 0] + c * base[:, 1]
        return points[units], dirs

    def cast(self, ray_client: int, frames: dict[int, tuple]) -> ProximityReading:
        """Cast every ray in the environment-only client."""
        origins, dirs = self.rays(frames)
        ends = origins + self.range_m * dirs
        hits = pb.rayTestBatch(origins.tolist(), ends.tolist(), physicsClientId=ray_client)
        fractions = np.fromiter((h[2] if h[0] >= 0 else 1.0 for h in hits), float, len(hits))
        return ProximityReading(self.layout.ray_units.astype(np.uint32), origins, dirs,
                                fractions * self.range_m, self.min_range_m, self.range_m)

    def tactile(self, client: int, body: int, frames: dict[int, tuple],
                contacts: list | None = None) -> TactileReading:
        """Group the arm's contacts into skin units."""
        if contacts is None:
            contacts = pb.getContactPoints(bodyA=body, physicsClientId=client)
        lay = self.layout
        force = np.zeros(lay.unit_count)
        point_sum = np.zeros((lay.unit_count, 3))
        normal_sum = np.zeros((lay.unit_count, 3))
        if contacts:
            unit_points, _ = self.unit_world(frames)
            for c in contacts:
                link, f = c[3], c[9]
                if f <= 0.0 or link not in frames:
                    continue
                candidates = np.flatnonzero(lay.unit_links == link)
                if candidates.size == 0:
                    continue
                pos = np.asarray(c[5])
                u = candidates[np.argmin(np.linalg.norm(unit_points[candidates] - pos, axis=1))]
                force[u] += f
                point_sum[u] += f * pos
                normal_sum[u] += f * np.asarray(c[7])
        ids = np.flatnonzero(force > 0.0)
        forces = force[ids]
        points = point_sum[ids] / forces[:, None]
        normals = normal_sum[ids]
        normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
        if self.noise_n > 0.0 and ids.size:
            forces = np.maximum(forces + self.rng.normal(0.0, self.noise_n, ids.size), 0.0)
        return TactileReading(lay.unit_count, ids.astype(np.uint32),
                              tuple(lay.link_names[i] for i in ids), points, normals, forces)
