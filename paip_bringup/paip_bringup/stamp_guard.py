"""Message stamps in order, with simulator restarts allowed (no rclpy).

One rule for every node that must refuse out-of-order input (paip_perception's inputs,
paip_mapping's observed grids): a stamp older than the newest accepted one is refused, except a
jump back by more than restart_jump_s, which is a simulator reset.

The guard also counts the frames it accepted and, from the gaps between their stamps, the
frames that never arrived. A node that falls behind a sensor stream loses the oldest frames in
its subscription queue without any error; the stamps are the only place that shows it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class StampGuard:
    """Refuses stamps older than the newest accepted one; a large backward jump is a restart.

    A simulator reset sends sim time back to zero. Treating that as "out of order" would drop
    every later message, so a jump back by more than restart_jump_s is accepted and reported
    as 'time_reset' (a node may then clear what it accumulated).
    """

    restart_jump_s: float = 1.0
    last_s: float | None = None
    accepted: int = 0
    missed: int = 0
    period_s: float | None = None

    def check(self, stamp_s: float) -> str:
        """Return 'ok', 'time_reset', 'bad_stamp' or 'out_of_order' and advance when accepted."""
        if not np.isfinite(stamp_s):
            return 'bad_stamp'
        if self.last_s is not None and stamp_s < self.last_s:
            if self.last_s - stamp_s > self.restart_jump_s:
                self.last_s = stamp_s
                self.accepted += 1
                return 'time_reset'
            return 'out_of_order'
        if self.last_s is not None:
            self._count_gap(stamp_s - self.last_s)
        self.last_s = stamp_s
        self.accepted += 1
        return 'ok'

    def _count_gap(self, gap_s: float) -> None:
        """Frames missing in a gap, in units of the stream's period.

        The period is the smallest positive gap seen: simulator stamps are exact multiples of
        the physics step, and a stream that loses frames still delivers most of them one period
        apart. Until the first one-period gap arrives, losses are undercounted, never invented.
        """
        if gap_s <= 0.0:
            return
        if self.period_s is None or gap_s < self.period_s:
            self.period_s = gap_s
        self.missed += max(0, round(gap_s / self.period_s) - 1)
