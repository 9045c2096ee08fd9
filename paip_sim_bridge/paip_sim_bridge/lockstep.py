"""Which effort command answers the newest joint state, in lockstep.

An effort command (std_msgs/Float64MultiArray, the ros2_control forward-command type) carries
no stamp, so the bridge cannot read which state a command answers. In lockstep it steps once
per answer; when an answer is late past ``lockstep_timeout_s`` the bridge steps once with its
hold and publishes another state. The late answer then arrives, and taken as the answer to the
newest state it would step the bridge again: two states in flight, and every later command
applied one step after the state it was computed from (a plain impedance law in a test knocked
a box out of the cabinet that way, CI 2026-12-21).

So after each such time-out one more answer is owed for an older state: the next command is
taken as that one (applied, since it is the freshest torque there is, but it does not step).
A controller answers every state it gets, so the answer to the newest state follows at once.
A controller that never got an older state (it was not yet subscribed, or its queue dropped
it) would leave the bridge waiting: ``resync_s`` after the last command taken as late, the
bridge steps with that command and the count starts again from zero.

While that wait runs the bridge does not time out again (``resync_pending``): the controller
is answering, only slowly. A time-out inside it dropped the late command for the hold and
owed one more answer, and then the resync stepped with the hold and forgot both debts, so the
answers still to come stepped the bridge again: two states in flight (CI, 2026-12-21, with a
test controller answering 0.1 to 0.3 s after a late answer). And the node waits its own
time-out for the resync, not less: one that fires while the newest answer is still on its way
puts two states in flight as well.

Both events are counted (``timeouts``, ``resyncs``) for the bridge's /diagnostics, so an
episode's summary says whether it ran in step (before, only the bridge's log did).
"""
from __future__ import annotations


class LockstepAnswers:
    """Counts the answers owed for states older than the newest one."""

    def __init__(self, resync_s: float):
        self.resync_s = resync_s
        self.owed = 0                          # late answers still to come
        self._resync_at: float | None = None   # wall time to step with a command taken as late
        self.timeouts = 0                      # steps with the hold for a controller that is up
        self.resyncs = 0                       # waits after a late answer that expired

    def timed_out(self) -> None:
        """The bridge stepped without an answer: the state before the newest is owed one."""
        self.owed += 1
        self.timeouts += 1

    def command(self, now_s: float) -> bool:
        """A command arrived: True when it answers the newest state (step now)."""
        if self.owed > 0:
            self.owed -= 1
            self._resync_at = now_s + self.resync_s
            return False
        self._resync_at = None
        return True

    def resync_pending(self) -> bool:
        """A late answer came and the wait for the next one runs: no time-out meanwhile."""
        return self._resync_at is not None

    def resync_due(self, now_s: float) -> bool:
        """True once: no answer followed the last late one within resync_s (step with it)."""
        if self._resync_at is None or now_s < self._resync_at:
            return False
        self.owed = 0
        self._resync_at = None
        self.resyncs += 1
        return True

    def reset(self) -> None:
        """A new episode: nothing owed, nothing counted."""
        self.owed = 0
        self._resync_at = None
        self.timeouts = 0
        self.resyncs = 0
