"""Interaction pairs psi = [dx, dx_dot, F] from skin contacts and the end-effector twist.

Paper IV-A: dx is the displacement of the contact with object O_i, dx_dot its velocity
J(q) q_dot and F the interaction force. Here, per object in contact:
- push direction n: the contact normal reversed (the normal points from the object into the
  skin, so the arm pushes the object along -normal), projected into the shelf plane, fixed at
  contact onset; when the contact is from above (no horizontal normal) the EE velocity
  direction is used instead.
- dx = (p_contact - p_ref) . n, the contact point's displacement along n from the reference
  point. The reference is the contact point at the first touch of the object and is kept for
  later touches in about the same direction (within reuse_angle_deg), so that dx stays the
  object's displacement from where it rested (the spring term k dx needs that) even when the
  arm lets go and comes back. A touch in a new direction starts a new reference.
- dx_dot = (v_ee + omega_ee x (p_contact - p_ee)) . n, from the EE twist of /paip/ee_odom.
  The bridge computes that twist as J(q) q_dot at the EE control point, so this is the
  velocity J(q_c) q_dot of the contact point as a point of the EE link: exact for contacts
  on the last link, first order for the links above it (the arm holds the tool's rotation),
  and far less noisy than differentiating contact points.
- F = sum_i F_i (-normal_i . n): the normal forces of all units touching the object,
  projected on the push direction.
The first onset_skip_samples pairs after each onset are dropped: impact spikes are inertia,
not the object's steady response.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from paip_perception.frames import ContactReading, EeState


@dataclass(frozen=True)
class InteractionConfig:
    """Tuning of the pair extraction."""

    reuse_angle_deg: float = 30.0
    onset_skip_samples: int = 2
    min_horizontal_normal: float = 0.3
    min_speed_for_direction_m_s: float = 0.005


@dataclass(frozen=True)
class InteractionPair:
    """psi(t) = [dx, dx_dot, F] of one object, with the push direction and contact point."""

    stamp_s: float
    dx_m: float
    dx_dot_m_s: float
    force_n: float
    direction: np.ndarray
    contact_xy: np.ndarray


@dataclass
class _Track:
    """Per-object contact state."""

    ref_point: np.ndarray | None = None
    direction: np.ndarray | None = None
    in_contact: bool = False
    since_onset: int = 0
    last_dx_m: float | None = None


class InteractionTracker:
    """Per-object push references and the pairs they give."""

    def __init__(self, config: InteractionConfig | None = None) -> None:
        self.config = config or InteractionConfig()
        self._tracks: dict[int, _Track] = {}

    def reset(self) -> None:
        """Forget every object's reference."""
        self._tracks.clear()

    def forget(self, object_id: int) -> None:
        """Drop one object's reference (when the pool removes or merges it)."""
        self._tracks.pop(object_id, None)

    def lose_contact(self, object_id: int) -> None:
        """The object is no longer touched: the next touch is a new onset."""
        track = self._tracks.get(object_id)
        if track is not None:
            track.in_contact = False
            track.last_dx_m = None

    def direction(self, object_id: int) -> np.ndarray | None:
        """The object's current push direction (unit, shelf plane), if it was ever touched."""
        track = self._tracks.get(object_id)
        return None if track is None else track.direction

    def in_contact(self, object_id: int) -> bool:
        """Whether the object was touched in the last frame."""
        track = self._tracks.get(object_id)
        return bool(track and track.in_contact)

    def step(self, object_id: int, contacts: list[ContactReading], ee: EeState,
             stamp_s: float) -> tuple[InteractionPair | None, float]:
        """Fold one frame's contacts on one object into a pair.

        Returns the pair (None during the onset transient or without a push direction) and
        the contact displacement increment along n since the previous frame (m), which the
        pool uses to move the object.
        """
        track = self._tracks.setdefault(object_id, _Track())
        forces = np.array([c.force_n for c in contacts])
        weights = forces / forces.sum() if forces.sum() > 0 else np.full(len(forces),
                                                                           1 / len(forces))
        point = (weights[:, None] * np.array([c.point for c in contacts])).sum(axis=0)
        normal = (weights[:, None] * np.array([c.normal for c in contacts])).sum(axis=0)
        if not track.in_contact:
            direction = self._onset_direction(normal, ee)
            if direction is None:
                return None, 0.0
            self._start_episode(track, point, direction)
        n = track.direction
        dx = float((point[:2] - track.ref_point[:2]) @ n)
        step_m = 0.0 if track.last_dx_m is None else dx - track.last_dx_m
        track.last_dx_m = dx
        track.since_onset += 1
        if track.since_onset <= self.config.onset_skip_samples:
            return None, step_m
        normals = np.array([c.normal for c in contacts])
        force = float((forces * (-(normals[:, :2] @ n))).sum())
        dx_dot = float(ee.point_velocity(point)[:2] @ n)
        return InteractionPair(stamp_s, dx, dx_dot, force, n.copy(), point[:2].copy()), step_m

    def _onset_direction(self, normal: np.ndarray, ee: EeState) -> np.ndarray | None:
        """Push direction at onset: -normal in the shelf plane, else the EE velocity."""
        horizontal = -normal[:2]
        norm = float(np.linalg.norm(horizontal))
        if norm >= self.config.min_horizontal_normal:
            return horizontal / norm
        v = ee.velocity[:2]
        speed = float(np.linalg.norm(v))
        if speed >= self.config.min_speed_for_direction_m_s:
            return v / speed
        return None

    def _start_episode(self, track: _Track, point: np.ndarray, direction: np.ndarray) -> None:
        """New onset: keep the reference when the direction is about the same, else renew."""
        reuse = np.cos(np.radians(self.config.reuse_angle_deg))
        if track.direction is None or float(track.direction @ direction) < reuse:
            track.ref_point = point.copy()
            track.direction = direction
        track.in_contact = True
        track.since_onset = 0
        track.last_dx_m = None
