"""Sampling strategies of the E1 benchmark (uniform, hybrid, static, learned), as OMPL shapes them.

A sampler is prepared once per query (``prepare(cost, start, goal)``, where the learned one runs
its network) and then hands out points in continuous cell coordinates one at a time
(``sample()``), drawn in numpy batches so a draw costs about as little as a list pop. The
planners in sampling_planners.py draw from it, and ``OmplValidStateSampler`` wraps it as an
OMPL ValidStateSampler for OMPL's PRM (the bindings' only sampler hook a planner calls).
"""
from __future__ import annotations

import numpy as np

BATCH = 256


class Sampler:
    """Base: uniform over the map [0, W) x [0, H)."""

    name = 'uniform'

    def __init__(self, seed: int = 0):
        self.rng = np.random.default_rng(seed)
        self._buffer: list[tuple[float, float]] = []
        self.shape = (1, 1)

    def prepare(self, cost: np.ndarray, start: np.ndarray, goal: np.ndarray) -> None:
        """Per-query set-up (counted in the query's time)."""
        self.shape = cost.shape
        self._buffer = []

    def _batch(self, n: int) -> np.ndarray:
        h, w = self.shape
        return self.rng.uniform((0.0, 0.0), (w, h), size=(n, 2))

    def sample(self) -> tuple[float, float]:
        """One point (x, y) in cell coordinates."""
        if not self._buffer:
            self._buffer = [tuple(p) for p in self._batch(BATCH).tolist()]
        return self._buffer.pop()


class UniformSampler(Sampler):
    """Uniform over the map."""


class HybridSampler(Sampler):
    """Half uniform, half inside free cells that border a non-free cell (boundary bias).

    The boundary half puts samples where passages between objects are, which is what a narrow
    cabinet needs; the uniform half keeps the sampler complete.
    """

    name = 'hybrid'

    def prepare(self, cost: np.ndarray, start: np.ndarray, goal: np.ndarray) -> None:
        """Find the border cells of this map."""
        super().prepare(cost, start, goal)
        free = cost <= 0.0
        blocked = np.pad(~free, 1, constant_values=False)  # the map edge is no object border
        border = free & (blocked[:-2, 1:-1] | blocked[2:, 1:-1]
                         | blocked[1:-1, :-2] | blocked[1:-1, 2:])
        self.cells = np.argwhere(border)[:, ::-1].astype(float)  # (col, row)

    def _batch(self, n: int) -> np.ndarray:
        points = super()._batch(n)
        if len(self.cells):
            half = n // 2
            pick = self.cells[self.rng.integers(len(self.cells), size=half)]
            points[:half] = pick + self.rng.random((half, 2))
        return points


def halton(n: int, base: int) -> np.ndarray:
    """First n points of the van der Corput sequence in ``base`` (skipping 0)."""
    out = np.zeros(n)
    for i in range(n):
        f, k, x = 1.0, i + 1, 0.0
        while k > 0:
            f /= base
            x += f * (k % base)
            k //= base
        out[i] = x
    return out


class StaticSampler(Sampler):
    """A fixed Halton point set (bases 2 and 3), the same for every query, in order.

    Deterministic and evenly spread: the "static" strategy samples the same places whatever the
    map, so it needs no set-up and no randomness.
    """

    name = 'static'
    _scaled: dict[tuple[int, int], list[tuple[float, float]]] = {}

    def prepare(self, cost: np.ndarray, start: np.ndarray, goal: np.ndarray) -> None:
        """Restart the fixed point set, scaled to this map (built once per map size)."""
        super().prepare(cost, start, goal)
        h, w = cost.shape
        if (h, w) not in StaticSampler._scaled:
            unit = np.stack([halton(4096, 2), halton(4096, 3)], axis=1)
            StaticSampler._scaled[(h, w)] = [tuple(p) for p in (unit * (w, h)).tolist()]
        self._static = StaticSampler._scaled[(h, w)]
        self._next = 0

    def sample(self) -> tuple[float, float]:
        """The next fixed point (uniform once all 4096 are used)."""
        if self._next >= len(self._static):
            return super().sample()
        self._next += 1
        return self._static[self._next - 1]


class LearnedSampler(Sampler):
    """Cells drawn in proportion to a network's path heat map, 20 % uniform for completeness."""

    name = 'learned'

    def __init__(self, seed: int = 0, model=None):
        super().__init__(seed)
        from paip_planner.learned_sampler import load_model
        self.model = model if model is not None else load_model()

    def prepare(self, cost: np.ndarray, start: np.ndarray, goal: np.ndarray) -> None:
        """Run the network for this query (part of the query's time)."""
        super().prepare(cost, start, goal)
        from paip_planner.learned_sampler import predict
        heat = predict(self.model, cost, start, goal).ravel().astype(float) + 1e-6
        self.cdf = np.cumsum(heat)
        self.cdf /= self.cdf[-1]

    def _batch(self, n: int) -> np.ndarray:
        points = super()._batch(n)
        k = int(0.8 * n)
        h, w = self.shape
        flat = np.searchsorted(self.cdf, self.rng.random(k))
        rows, cols = np.divmod(np.minimum(flat, h * w - 1), w)
        points[:k] = np.stack([cols, rows], axis=1) + self.rng.random((k, 2))
        return points


SAMPLERS = {'uniform': UniformSampler, 'hybrid': HybridSampler, 'static': StaticSampler,
            'learned': LearnedSampler}


def make_valid_state_sampler_class():
    """OMPL ValidStateSampler subclass drawing from a Sampler (built lazily: imports OMPL)."""
    from paip_planner.planning_core import ompl_modules
    ob, _, _ = ompl_modules()

    class OmplValidStateSampler(ob.ValidStateSampler):
        """Draws from ``sampler`` until the space's checker accepts a point (or gives up)."""

        def __init__(self, si, sampler: Sampler, attempts: int = 20):
            super().__init__(si)
            self.si_ref = si
            self.sampler = sampler
            self.attempts = attempts
            self.checker = si.getStateValidityChecker()

        def sample(self, state) -> bool:
            for _ in range(self.attempts):
                x, y = self.sampler.sample()
                state[0], state[1] = x, y
                if self.si_ref.isValid(state):
                    return True
            return False

        def sampleNear(self, state, near, distance) -> bool:  # noqa: N802 - OMPL's name
            return self.sample(state)

    return OmplValidStateSampler
