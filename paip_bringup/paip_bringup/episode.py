"""What one closed-loop episode did, in the terms the paper's experiments count (no rclpy).

An episode succeeds when every target is reached within tolerance inside the sim-time budget
with no catastrophic event (contact force over the damage limit, an inoperable object displaced,
the arm leaving the cabinet); the simulator judges reaching and catastrophes
(paip_msgs/EpisodeStatus), this module only tracks them and summarises.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field

from paip_msgs.msg import InteractionObject

# The memory pool's object states by name, as summaries and diagnostics write them.
STATE_NAMES = {InteractionObject.UNMODELLED: 'unmodelled',
               InteractionObject.ESTIMATING: 'estimating',
               InteractionObject.MODELLED: 'modelled'}


@dataclass
class ObjectReport:
    """One memory-pool object as the robot ended up believing it."""

    id: int
    state: str
    theta: list[float]
    operable: bool
    operational_cost: float
    samples: int


@dataclass
class EpisodeSummary:
    """The record ``paip experiment`` writes per episode (one JSON line)."""

    success: bool = False
    catastrophic: bool = False
    outcome: str = 'running'
    events: list[str] = field(default_factory=list)
    targets_reached: list[bool] = field(default_factory=list)
    sim_time_s: float = 0.0
    wall_time_s: float = 0.0
    replan_hz: float = 0.0
    replans: int = 0
    max_contact_force_n: float = 0.0
    body_guard_s: float = 0.0            # sim time the body guard pushed the arm off the cabinet
    body_guard_max_force_n: float = 0.0  # its largest repulsion, N
    body_yield_s: float = 0.0            # sim time the task yielded to the guard (held)
    backoff_s: float = 0.0               # sim time the controller backed off a contact
    tactile_frames: int = 0              # skin frames perception took in during the episode
    tactile_frames_missed: int = 0       # ... and those its stamps show it never got
    lockstep_timeouts: int = 0           # bridge steps with the hold: an answer came late
    lockstep_resyncs: int = 0            # ... and waits after a late answer that expired
    # where it ended: the control point's planar distance to the first target not reached, m
    # (0: all reached; -1: not known). Why: a time-out held 5.6 mm from a target (5 mm to
    # reach) and one 5 cm away are different failures (E3 objects_6 seed 14, 2026-12-24)
    distance_to_target_m: float = -1.0
    objects: list[ObjectReport] = field(default_factory=list)

    def to_dict(self) -> dict:
        """Plain data for JSON."""
        return asdict(self)

    def _shortfall(self) -> str:
        """', ended N mm from the next' when a target was left and the distance is known."""
        if all(self.targets_reached) or self.distance_to_target_m < 0.0:
            return ''
        return f', ended {self.distance_to_target_m * 1e3:.1f} mm from the next'

    def describe(self) -> str:
        """The lines the demo prints: what happened, in words."""
        touched = [o for o in self.objects if o.samples > 0]
        inoperable = [o for o in touched if not o.operable]
        missed_pct = 100.0 * missed_fraction(self.tactile_frames, self.tactile_frames_missed)
        lines = [
            f'outcome: {self.outcome} (success={self.success}, catastrophic={self.catastrophic}'
            f'{", events: " + ", ".join(self.events) if self.events else ""})',
            f'targets reached: {sum(self.targets_reached)}/{len(self.targets_reached)}'
            + self._shortfall(),
            f'time: {self.sim_time_s:.1f} s sim, {self.wall_time_s:.1f} s wall; '
            f'replan rate {self.replan_hz:.1f} Hz (sim time), {self.replans} replans',
            f'objects in the memory pool: {len(self.objects)}, touched: {len(touched)}, '
            f'found inoperable (avoided): {len(inoperable)}',
            f'largest contact force: {self.max_contact_force_n:.1f} N',
            f'controller: body guard active {self.body_guard_s:.1f} s (largest repulsion '
            f'{self.body_guard_max_force_n:.1f} N), the task yielding to it '
            f'{self.body_yield_s:.1f} s, backing off a contact {self.backoff_s:.1f} s',
            f'perception: {self.tactile_frames} skin frames, {self.tactile_frames_missed} '
            f'missed ({missed_pct:.1f} %)',
            f'lockstep: {self.lockstep_timeouts} time-outs, {self.lockstep_resyncs} expired '
            'waits after a late answer',
        ]
        for o in touched:
            k, c, f = o.theta
            lines.append(f'  object {o.id}: {o.state}, theta = [k {k:.0f} N/m, c {c:.1f} N s/m, '
                         f'f {f:.2f} N], {"operable" if o.operable else "INOPERABLE"}, '
                         f'cost {o.operational_cost:.2f}, {o.samples} samples')
        return '\n'.join(lines)


# The status message of impedance_controller's /diagnostics while it backs off a contact
# (paip_control.safety.ControlState.BACKOFF; paip_control depends on this package, not back).
BACKOFF_STATE = 'BACKOFF'
CONTROLLER_DIAGNOSTICS = 'impedance_controller'


@dataclass
class ControllerActivity:
    """Sim time the controller spent in its safety behaviours, from its /diagnostics.

    Why from /diagnostics: the controller already reports its state and the body guard's force
    there (at diagnostics_rate_hz, 10 Hz by default, and on every state change), so the summary
    needs no new interface. Each sample stands for the sim time since the previous one, so a
    behaviour is resolved to one diagnostics period; samples whose stamp does not advance (a
    reset clock, a duplicate) count for nothing.
    """

    body_guard_s: float = 0.0
    body_guard_max_force_n: float = 0.0
    body_yield_s: float = 0.0
    backoff_s: float = 0.0
    _last_stamp_s: float | None = None

    def add(self, stamp_s: float, state: str, body_guard_force_n: float,
            body_yield: bool = False) -> None:
        """One controller diagnostics sample (state as ControlState's value)."""
        dt = 0.0 if self._last_stamp_s is None else stamp_s - self._last_stamp_s
        if self._last_stamp_s is None or dt > 0.0:
            self._last_stamp_s = stamp_s
        dt = max(dt, 0.0)
        if body_guard_force_n > 0.0:
            self.body_guard_s += dt
            self.body_guard_max_force_n = max(self.body_guard_max_force_n, body_guard_force_n)
        if body_yield:
            self.body_yield_s += dt
        if state == BACKOFF_STATE:
            self.backoff_s += dt


PERCEPTION_DIAGNOSTICS = 'tactile_estimator'


def missed_fraction(frames: int, missed: int) -> float:
    """Share of a stream's frames that never reached the node (0 when nothing was sent)."""
    return missed / (frames + missed) if frames + missed > 0 else 0.0


@dataclass
class SkinFrameCount:
    """Skin frames perception took in and missed over the episode, from its /diagnostics.

    Its counters run from the node's start; the first report inside the episode is the zero,
    so start-up (no contact yet) does not count, at the cost of up to one diagnostics period
    (1 s by default) at the episode's start.
    """

    frames: int = 0
    missed: int = 0
    _zero: tuple[int, int] | None = None

    def add(self, frames: int, missed: int) -> None:
        """One report of perception's cumulative counters."""
        if self._zero is None or frames < self._zero[0]:      # first, or the node restarted
            self._zero = (frames, missed)
        self.frames = frames - self._zero[0]
        self.missed = missed - self._zero[1]


def named_statuses(array, name: str):
    """(status, its key/values as a dict) for each status of that name in a DiagnosticArray."""
    for status in array.status:
        if status.name == name:
            yield status, {kv.key: kv.value for kv in status.values}


def integer_counts(array, name: str, keys: tuple[str, ...]) -> list[tuple[int, ...]]:
    """The integer values under ``keys`` of each status ``name`` in a DiagnosticArray.

    A status lacking one, or with one that does not parse, is skipped: diagnostics are text.
    """
    counts = []
    for _, values in named_statuses(array, name):
        try:
            counts.append(tuple(int(values[key]) for key in keys))
        except (KeyError, ValueError):
            continue
    return counts


def perception_counts(array) -> list[tuple[int, int]]:
    """(tactile_frames, tactile_frames_missed) of each perception status in a DiagnosticArray."""
    return integer_counts(array, PERCEPTION_DIAGNOSTICS,
                          ('tactile_frames', 'tactile_frames_missed'))


BRIDGE_DIAGNOSTICS = 'sim_bridge'


def lockstep_counts(array) -> list[tuple[int, int]]:
    """(lockstep_timeouts, lockstep_resyncs) of each bridge status in a DiagnosticArray.

    The bridge counts from its episode's start, so the newest report is the episode's count.
    """
    return integer_counts(array, BRIDGE_DIAGNOSTICS, ('lockstep_timeouts', 'lockstep_resyncs'))


def controller_samples(array) -> list[tuple[float, str, float, bool]]:
    """(stamp_s, state, body_guard_force_n, body_yield) of each controller status.

    A value that does not parse counts as no repulsion and no yield: diagnostics are text.
    """
    stamp_s = array.header.stamp.sec + array.header.stamp.nanosec * 1e-9
    samples = []
    for status, values in named_statuses(array, CONTROLLER_DIAGNOSTICS):
        try:
            guard_force_n = float(values.get('body_guard_force_n', 0.0))
        except ValueError:
            guard_force_n = 0.0
        samples.append((stamp_s, status.message, guard_force_n,
                        values.get('body_yield') == 'True'))
    return samples


class TargetSequencer:
    """Hands out the task targets one at a time, skipping those already reached or given up."""

    def __init__(self, targets: list[tuple[float, float]]):
        self.targets = list(targets)
        self.abandoned: set[int] = set()
        self.reached: list[bool] = [False] * len(targets)

    def update_reached(self, reached: list[bool]) -> None:
        """Take the simulator's view of which targets were reached."""
        if len(reached) == len(self.targets):
            self.reached = [a or b for a, b in zip(self.reached, reached)]

    def abandon(self, index: int) -> None:
        """The planner reported this target unreachable."""
        self.abandoned.add(index)

    def next_index(self) -> int | None:
        """The first target neither reached nor abandoned, or None when none is left."""
        for index, done in enumerate(self.reached):
            if not done and index not in self.abandoned:
                return index
        return None
