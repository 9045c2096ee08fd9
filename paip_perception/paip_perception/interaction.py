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
- dx_dot, by velocity_source:
  'contact' (default): the slope of the contact displacement dx over the block (below). The
  contact location moves with the object, whatever the arm does at it.
  'kinematics': v_c . n with v_c = J(q_c) q_dot, the velocity of the contact point as a point
  of the link it touches (contact_kinematics.py, from /joint_states), the paper's formula.
  'ee_twist': the EE twist of /paip/ee_odom, v_ee + omega_ee x (p_c - p_ee).
  Why 'contact': in the simulated cabinet the arm mostly pushes with the rim of the wrist
  link (lbr_iiwa_link_6) at an object's top edge; the link's material point slides along the
  edge, so J(q_c) q_dot was 2 to 4 times the object's speed (55 to 120 mm/s against 14 to
  40 mm/s measured) and the EE twist as far off, while the contact location followed the
  object's true displacement within about 1 mm.
- Blocks: consecutive frames are averaged in non-overlapping blocks of block_samples (even):
  psi = [mean dx, dx_dot, mean F] per block. The model is linear, so block means obey it
  too. Why: the simulated contact chatters at the Nyquist rate (measured: force alternating
  25 / 10.7 N and object speed 38 / 22 mm/s on successive 240 Hz steps, while the two-step
  mean matched k dx + c v + f within 0.4 N); an even block cancels that, and non-overlapping
  blocks keep the force errors of the pairs independent, so the covariance stays honest.
  For 'contact', dx_dot is the slope over a longer window of velocity_window_samples frames
  centred on the block: the contact location jitters by about 0.3 mm, which gave 5 to 9 mm/s
  of slope noise over an 8-frame block against speeds of 15 to 35 mm/s, and noise in a
  regressor biases its coefficient towards zero (c came out 30 to 60 % low); over 0.1 s
  the noise drops about fivefold while a push profile of 1 s period passes almost unchanged.
The first onset_skip_samples pairs after each onset are dropped: impact spikes are inertia,
not the object's steady response.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np

from paip_perception.frames import ContactReading, EeState


@dataclass(frozen=True)
class InteractionConfig:
    """Tuning of the pair extraction."""

    reuse_angle_deg: float = 30.0
    onset_skip_samples: int = 2
    min_horizontal_normal: float = 0.3
    min_speed_for_direction_m_s: float = 0.005
    velocity_source: str = 'contact'
    direction_mode: str = 'onset'
    block_samples: int = 8
    velocity_window_samples: int = 24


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
    last_point: np.ndarray | None = None
    frame: tuple[float, float, float, float] | None = None
    recent: deque = field(default_factory=deque)
    last_pair_dx_dot: float = 0.0
    window: deque = field(default_factory=deque)
    since_block: int = 0

    def clear_touch(self) -> None:
        """Forget what the last touch gathered; the push reference (ref_point, direction) stays."""
        self.last_dx_m = None
        self.last_point = None
        self.frame = None
        self.recent.clear()
        self.last_pair_dx_dot = 0.0
        self.window.clear()
        self.since_block = 0


VELOCITY_SOURCES = ('contact', 'kinematics', 'ee_twist')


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
            track.clear_touch()

    def direction(self, object_id: int) -> np.ndarray | None:
        """The object's current push direction (unit, shelf plane), if it was ever touched."""
        track = self._tracks.get(object_id)
        return None if track is None else track.direction

    def in_contact(self, object_id: int) -> bool:
        """Whether the object was touched in the last frame."""
        track = self._tracks.get(object_id)
        return bool(track and track.in_contact)

    def step(self, object_id: int, contacts: list[ContactReading], ee: EeState,
             stamp_s: float) -> tuple[InteractionPair | None, np.ndarray]:
        """Fold one frame's contacts on one object into a pair.

        Returns the pair (None while a block fills, during the onset transient or without a
        push direction) and the contact's displacement along n since the previous frame, as a
        world vector (m), which the pool uses to move the object.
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
                return None, np.zeros(2)
            self._start_episode(track, point, direction)
        n = track.direction
        if self.config.direction_mode == 'current':
            current = -normal[:2]
            norm = float(np.linalg.norm(current))
            if norm >= self.config.min_horizontal_normal:
                n = current / norm
        dx = float((point[:2] - track.ref_point[:2]) @ n)
        step = (np.zeros(2) if track.last_point is None
                else float((point[:2] - track.last_point) @ n) * n)
        track.last_point = point[:2].copy()
        track.last_dx_m = dx
        track.since_onset += 1
        if track.since_onset <= self.config.onset_skip_samples:
            return None, step
        normals = np.array([c.normal for c in contacts])
        force = float((forces * (-(normals[:, :2] @ n))).sum())
        velocity = np.nan
        if self.config.velocity_source == 'ee_twist' or (
                self.config.velocity_source == 'kinematics'
                and any(c.velocity is None for c in contacts)):
            velocity = float(ee.point_velocity(point)[:2] @ n)
        elif self.config.velocity_source == 'kinematics':
            v = (weights[:, None] * np.array([c.velocity for c in contacts])).sum(axis=0)
            velocity = float(v[:2] @ n)
        pair = self._block(track, stamp_s, dx, velocity, force, point[:2], n)
        if pair is not None:
            track.last_pair_dx_dot = pair.dx_dot_m_s
        track.recent.append((stamp_s, dx, force))
        if len(track.recent) > 8:
            track.recent.popleft()
        last_two = list(track.recent)[-2:]
        track.frame = (float(np.mean([r[1] for r in last_two])),
                       max(track.last_pair_dx_dot, self._recent_speed(track)),
                       float(np.mean([r[2] for r in last_two])),
                       float(np.linalg.norm(point[:2] - track.ref_point[:2])))
        return pair, step

    def frame_sample(self, object_id: int) -> tuple[float, float, float, float] | None:
        """The latest frame of an object in contact, (dx, dx_dot, F, moved), for the stall test.

        moved is the contact's planar distance from the reference point (m).

        dx and F are means of the last two frames: the contact chatters at the Nyquist rate
        (against a fixed box the force alternated between about 13 and 30 N on successive
        240 Hz frames), which would keep any run of single frames from lasting. dx_dot is the
        larger of the last pair's and an 8-frame slope: the stall bound grows with dx_dot, so
        erring high never flags a moving object by mistake.
        """
        track = self._tracks.get(object_id)
        if track is None or not track.in_contact:
            return None
        return track.frame

    @staticmethod
    def _recent_speed(track: _Track) -> float:
        """Slope of dx over the last 8 frames (0 with fewer)."""
        rows = list(track.recent)
        if len(rows) < 8:
            return 0.0
        t = np.array([r[0] for r in rows])
        x = np.array([r[1] for r in rows])
        tc = t - t.mean()
        denom = float(tc @ tc)
        return float(tc @ (x - x.mean())) / denom if denom > 0 else 0.0

    def _block(self, track: _Track, stamp_s: float, dx: float, velocity: float, force: float,
               contact_xy: np.ndarray, n: np.ndarray) -> InteractionPair | None:
        """Collect a frame; every block_samples frames, the pair of the centred block.

        The block sits in the middle of the velocity window, so the pair lags by half a window;
        nothing is lost but the edges of each contact episode.
        """
        block = max(1, self.config.block_samples)
        span = block
        if self.config.velocity_source == 'contact':
            span = max(block, self.config.velocity_window_samples)
        track.window.append((stamp_s, dx, velocity, force, contact_xy.copy(), n.copy()))
        if len(track.window) > span:
            track.window.popleft()
        track.since_block += 1
        if len(track.window) < span or track.since_block < block:
            return None
        track.since_block = 0
        rows = list(track.window)
        lo = (span - block) // 2
        centre = rows[lo:lo + block]
        t_c = np.array([r[0] for r in centre])
        n_c = np.mean([r[5] for r in centre], axis=0)
        n_c /= max(float(np.linalg.norm(n_c)), 1e-12)
        if self.config.velocity_source == 'contact':
            t = np.array([r[0] for r in rows])
            tc = t - t.mean()
            denom = float(tc @ tc)
            if denom <= 0.0:
                return None
            if self.config.direction_mode == 'current':
                xy = np.array([r[4] for r in rows])
                dx_dot = float((tc @ (xy - xy.mean(axis=0))) @ n_c) / denom
            else:
                x = np.array([r[1] for r in rows])
                dx_dot = float(tc @ (x - x.mean())) / denom
        else:
            dx_dot = float(np.mean([r[2] for r in centre]))
        return InteractionPair(float(t_c.mean()), float(np.mean([r[1] for r in centre])),
                               dx_dot, float(np.mean([r[3] for r in centre])), n_c,
                               np.mean([r[4] for r in centre], axis=0))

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
        track.clear_touch()
