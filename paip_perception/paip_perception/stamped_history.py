"""The last second of one input stream, to pair a skin frame with the state of its instant.

Why: the skin, the end-effector state and the joint states arrive on separate topics, each
with its own queue (100 deep, tactile_estimator's input_queue_depth), and rclpy's executor
takes them in no fixed order. When the node falls behind, a skin frame can be handled a few
hundred milliseconds after the arm states that followed it; pairing it with the latest state
would give it the arm's velocity (the onset direction, the 'kinematics' and 'ee_twist' contact
velocities) from a later instant. The bridge stamps every stream of one physics step alike, so
the state with the frame's own stamp is kept here and found again.
"""
from __future__ import annotations

from collections import deque
from typing import Generic, TypeVar

Item = TypeVar('Item')

STAMP_TOLERANCE_S = 1e-6   # one physics step's stamp, read back from two messages


class StampedHistory(Generic[Item]):
    """Items by stamp (s) over the last horizon_s; at(t) finds the one for instant t."""

    def __init__(self, horizon_s: float = 1.0) -> None:
        if horizon_s <= 0.0:
            raise ValueError(f'horizon_s must be positive, got {horizon_s}')
        self.horizon_s = horizon_s
        self._items: deque[tuple[float, Item]] = deque()

    def __len__(self) -> int:
        return len(self._items)

    def add(self, stamp_s: float, item: Item) -> None:
        """Keep item; forget what is more than horizon_s older than it.

        A stamp before the newest kept one (time went back: a sim restart) starts over.
        """
        if self._items and stamp_s < self._items[-1][0] - STAMP_TOLERANCE_S:
            self._items.clear()
        self._items.append((stamp_s, item))
        while self._items[0][0] < stamp_s - self.horizon_s:
            self._items.popleft()

    def at(self, stamp_s: float) -> Item | None:
        """The newest item not after stamp_s; the oldest kept when all are after; None if empty.

        Not after: the state of the frame's own step, or the last one before it when that
        step's state has not arrived yet (never a state from the frame's future, except when
        the history holds nothing older).
        """
        for stamp, item in reversed(self._items):
            if stamp <= stamp_s + STAMP_TOLERANCE_S:
                return item
        return self._items[0][1] if self._items else None

    @property
    def latest(self) -> Item | None:
        """The newest item, None when empty."""
        return self._items[-1][1] if self._items else None

    def clear(self) -> None:
        """Forget everything."""
        self._items.clear()
