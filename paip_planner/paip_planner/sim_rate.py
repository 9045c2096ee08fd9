"""How fast sim time runs against the wall clock, so that a sim-time budget can be kept.

The planner's budget of one replan is meant in sim time (50 Hz on sim time is the contract), but
a search can only be stopped by the wall clock. On a machine shared by many processes the sim
runs slower than real time (E3 with 2 workers: 0.33 of real time; 0.09 on slower cores), and a
fixed wall budget then gave each replan a smaller part of a sim period than on an idle machine, so
plans changed with the load. The wall-clock cap of a replan is therefore the sim budget divided
by the rate measured here, over the last second of sim time.
"""
from __future__ import annotations

from collections import deque


class SimRate:
    """Sim seconds per wall second over the last ``window_s`` of sim time.

    ``ratio`` is 1 until the window spans ``min_span_s`` of sim time, and is clipped to
    [floor, ceiling]: a paused sim (no /clock for a while) must not give an unbounded budget.
    A sim clock that runs backwards (a new episode, a reset) empties the window.
    """

    def __init__(self, window_s: float = 1.0, min_span_s: float = 0.2,
                 floor: float = 0.1, ceiling: float = 10.0):
        if not 0.0 < floor <= ceiling:
            raise ValueError(f'need 0 < floor <= ceiling, got {floor}, {ceiling}')
        self.window_s = window_s
        self.min_span_s = min_span_s
        self.floor = floor
        self.ceiling = ceiling
        self._samples: deque[tuple[float, float]] = deque()

    def update(self, sim_s: float, wall_s: float) -> None:
        """Add one (sim time, wall time) pair, both in seconds."""
        if self._samples and sim_s < self._samples[-1][0]:
            self._samples.clear()
        self._samples.append((sim_s, wall_s))
        while len(self._samples) > 2 and self._samples[1][0] <= sim_s - self.window_s:
            self._samples.popleft()

    @property
    def known(self) -> bool:
        """Whether the window spans enough sim time to measure the rate."""
        if len(self._samples) < 2:
            return False
        (sim0, wall0), (sim1, wall1) = self._samples[0], self._samples[-1]
        return sim1 - sim0 >= self.min_span_s and wall1 > wall0

    @property
    def ratio(self) -> float:
        """Sim seconds per wall second (1 until enough is known)."""
        if not self.known:
            return 1.0
        (sim0, wall0), (sim1, wall1) = self._samples[0], self._samples[-1]
        return min(self.ceiling, max(self.floor, (sim1 - sim0) / (wall1 - wall0)))

    def wall_budget_s(self, sim_budget_s: float) -> float:
        """The wall-clock time that corresponds to sim_budget_s at the measured rate."""
        return sim_budget_s / self.ratio

    def wall_cap_s(self, sim_budget_s: float) -> float:
        """The wall-clock cap of a search whose own bound is an iteration count.

        The cap is then only a safety net, so until the rate is known (the first min_span_s of
        sim time, while the other nodes still load and the sim may run at a tenth of real
        time) it is that of the slowest rate, not of real time: at real time the first
        replans of 2 of 66 E4 episodes on c300eee ended "after 1 iterations".
        """
        return sim_budget_s / (self.ratio if self.known else self.floor)
