"""Episode bookkeeping: targets reached, and the events that count as catastrophic.

Success: every target reached (the control point came within ``tolerance_m`` of it in the shelf
plane; the arm works at a fixed height, so z is not counted) and nothing catastrophic happened.
Catastrophic events (latched for the episode): ``force_limit`` (a contact force on the arm above
the damage limit), ``inoperable_pushed`` (an inoperable object displaced more than a tolerance
from its rest position), ``left_cabinet`` (the control point left the workspace by more than a
margin).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

FORCE_LIMIT = 'force_limit'
INOPERABLE_PUSHED = 'inoperable_pushed'
LEFT_CABINET = 'left_cabinet'


@dataclass(frozen=True)
class EpisodeConfig:
    """Thresholds of the bookkeeping."""

    tolerance_m: float = 0.005
    damage_force_limit_n: float = 80.0
    inoperable_displacement_m: float = 0.01
    workspace_min_xy: tuple[float, float] = (0.30, 0.05)
    workspace_max_xy: tuple[float, float] = (0.85, 0.60)
    workspace_margin_m: float = 0.03


@dataclass
class EpisodeSnapshot:
    """What /paip/sim/episode publishes."""

    episode: int
    seed: int
    targets: np.ndarray
    targets_reached: np.ndarray
    tolerance_m: float
    distance_to_target_m: float
    success: bool
    catastrophic: bool
    events: list[str]
    max_contact_force_n: float
    sim_time_s: float


@dataclass
class EpisodeTracker:
    """Updated every physics step with the control point, the contact force and the objects."""

    config: EpisodeConfig
    targets: np.ndarray
    seed: int = 0
    episode: int = 0
    reached: np.ndarray = field(init=False)
    events: list[str] = field(default_factory=list)
    max_force_n: float = 0.0
    distance_m: float = float('inf')
    start_time_s: float = 0.0
    sim_time_s: float = 0.0

    def __post_init__(self) -> None:
        self.targets = np.asarray(self.targets, dtype=float).reshape(-1, 3)
        self.reached = np.zeros(len(self.targets), dtype=bool)

    def restart(self, targets: np.ndarray, seed: int, sim_time_s: float) -> None:
        """A new episode (scenario load or reset)."""
        self.targets = np.asarray(targets, dtype=float).reshape(-1, 3)
        self.reached = np.zeros(len(self.targets), dtype=bool)
        self.seed = seed
        self.episode += 1
        self.events = []
        self.max_force_n = 0.0
        self.distance_m = float('inf')
        self.start_time_s = sim_time_s
        self.sim_time_s = sim_time_s

    def _event(self, name: str) -> bool:
        """Latch an event; True when it is new."""
        if name in self.events:
            return False
        self.events.append(name)
        return True

    def update(self, sim_time_s: float, ee_xyz: np.ndarray, max_force_n: float,
               inoperable_displacements_m: np.ndarray) -> list[str]:
        """One step of bookkeeping; returns the events that happened for the first time."""
        self.sim_time_s = sim_time_s
        new = []
        planar = np.linalg.norm(self.targets[:, :2] - np.asarray(ee_xyz)[:2], axis=1)
        self.reached |= planar <= self.config.tolerance_m
        unreached = np.flatnonzero(~self.reached)
        self.distance_m = float(planar[unreached[0]]) if unreached.size else 0.0
        self.max_force_n = max(self.max_force_n, float(max_force_n))
        if max_force_n > self.config.damage_force_limit_n and self._event(FORCE_LIMIT):
            new.append(FORCE_LIMIT)
        moved = np.asarray(inoperable_displacements_m)
        if moved.size and np.max(moved) > self.config.inoperable_displacement_m and \
                self._event(INOPERABLE_PUSHED):
            new.append(INOPERABLE_PUSHED)
        lo = np.asarray(self.config.workspace_min_xy) - self.config.workspace_margin_m
        hi = np.asarray(self.config.workspace_max_xy) + self.config.workspace_margin_m
        xy = np.asarray(ee_xyz)[:2]
        if (np.any(xy < lo) or np.any(xy > hi)) and self._event(LEFT_CABINET):
            new.append(LEFT_CABINET)
        return new

    def snapshot(self) -> EpisodeSnapshot:
        """Current state, as plain data."""
        catastrophic = bool(self.events)
        return EpisodeSnapshot(
            episode=self.episode, seed=self.seed, targets=self.targets.copy(),
            targets_reached=self.reached.copy(), tolerance_m=self.config.tolerance_m,
            distance_to_target_m=self.distance_m,
            success=bool(self.reached.all()) and not catastrophic,
            catastrophic=catastrophic, events=list(self.events),
            max_contact_force_n=self.max_force_n,
            sim_time_s=self.sim_time_s - self.start_time_s)
