"""Message stamps in order, with simulator restarts allowed (no rclpy).

One rule for every node that must refuse out-of-order input (paip_perception's inputs,
paip_mapping's observed grids): a stamp older than the newest accepted one is refused, except a
jump back by more than restart_jump_s, which is a simulator reset.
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

    def check(self, stamp_s: float) -> str:
        """Return 'ok', 'time_reset', 'bad_stamp' or 'out_of_order' and advance when accepted."""
        if not np.isfinite(stamp_s):
            return 'bad_stamp'
        if self.last_s is not None and stamp_s < self.last_s:
            if self.last_s - stamp_s > self.restart_jump_s:
                self.last_s = stamp_s
                return 'time_reset'
            return 'out_of_order'
        self.last_s = stamp_s
        return 'ok'
