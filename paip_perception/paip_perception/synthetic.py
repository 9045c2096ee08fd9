"""Synthetic interaction data with known theta, for tests and quick checks of the estimator.

A push with a varying speed, v(t) = v0 + v1 sin(2 pi t / period), excites all three
regressors: dx grows (k), the speed changes (c) and the sign term stays on (f); a constant
speed would make c dx_dot and f indistinguishable.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PushProfile:
    """Speed profile and sensor noise (standard deviations) of a synthetic push."""

    duration_s: float = 3.0
    rate_hz: float = 240.0
    mean_speed_m_s: float = 0.02
    speed_swing_m_s: float = 0.015
    period_s: float = 1.0
    force_noise_n: float = 0.2
    speed_noise_m_s: float = 1e-3
    position_noise_m: float = 2e-4


def synthetic_push(theta: np.ndarray, profile: PushProfile, rng: np.random.Generator,
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Stamps, noisy dx, noisy dx_dot and noisy F of a push of an object with theta."""
    k, c, f = np.asarray(theta, float)
    n = int(profile.duration_s * profile.rate_hz)
    t = np.arange(n) / profile.rate_hz
    v = profile.mean_speed_m_s + profile.speed_swing_m_s * np.sin(2 * np.pi * t / profile.period_s)
    x = np.cumsum(v) / profile.rate_hz
    force = k * x + c * v + f * np.sign(v)
    return (t, x + rng.normal(0, profile.position_noise_m, n),
            v + rng.normal(0, profile.speed_noise_m_s, n),
            force + rng.normal(0, profile.force_noise_n, n))


def fixed_object_push(rate_hz: float, force_rate_n_s: float, duration_s: float,
                      rng: np.random.Generator, force_noise_n: float = 0.2,
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A push against an immovable object: force ramps up, displacement and speed stay ~0."""
    n = int(duration_s * rate_hz)
    t = np.arange(n) / rate_hz
    return (t, rng.normal(0, 2e-4, n), rng.normal(0, 1e-3, n),
            force_rate_n_s * t + rng.normal(0, force_noise_n, n))
