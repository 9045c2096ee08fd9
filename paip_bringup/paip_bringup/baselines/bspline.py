"""Clamped cubic B-splines and the random candidate paths of the simulation-based baseline.

A candidate is a clamped (open uniform) cubic B-spline whose control polygon is
start, via points, goal: the knot vector repeats its end knots degree + 1 times, so the curve
starts exactly at the start and ends exactly at the goal, and it stays inside the convex hull of
its control points (clipping the via points to the workspace keeps the curve inside it). The via
points are drawn around the straight line start -> goal, spread sideways, so that the
candidates fan out around the obstacles the rollout will meet. Evaluation is Cox-de Boor in
numpy (scipy is not installed here).
"""
from __future__ import annotations

import numpy as np

DEGREE = 3


def clamped_knots(control_count: int, degree: int = DEGREE) -> np.ndarray:
    """Open uniform knot vector on [0, 1] for ``control_count`` control points."""
    if control_count < degree + 1:
        raise ValueError(f'a degree-{degree} B-spline needs >= {degree + 1} control points')
    inner = np.linspace(0.0, 1.0, control_count - degree + 1)[1:-1]
    return np.concatenate([np.zeros(degree + 1), inner, np.ones(degree + 1)])


def basis_matrix(u: np.ndarray, knots: np.ndarray, degree: int = DEGREE) -> np.ndarray:
    """B-spline basis N[i, j] = N_j,degree(u_i) (Cox-de Boor), with u = 1 in the last span."""
    u = np.clip(np.asarray(u, dtype=float), knots[0], knots[-1])
    n_spans = len(knots) - 1
    left, right = knots[:-1], knots[1:]
    n = ((u[:, None] >= left) & (u[:, None] < right)).astype(float)
    last = np.nonzero(right > left)[0][-1]
    n[u >= knots[-1], :] = 0.0
    n[u >= knots[-1], last] = 1.0
    for p in range(1, degree + 1):
        count = n_spans - p
        out = np.zeros((len(u), count))
        for j in range(count):
            d0 = knots[j + p] - knots[j]
            d1 = knots[j + p + 1] - knots[j + 1]
            if d0 > 0.0:
                out[:, j] += (u - knots[j]) / d0 * n[:, j]
            if d1 > 0.0:
                out[:, j] += (knots[j + p + 1] - u) / d1 * n[:, j + 1]
        n = out
    return n


def evaluate(control: np.ndarray, samples: int) -> np.ndarray:
    """``samples`` points of the clamped cubic B-spline of the control polygon, (samples, 2)."""
    control = np.asarray(control, dtype=float)
    if len(control) < DEGREE + 1:
        control = _densify(control, DEGREE + 1)
    knots = clamped_knots(len(control))
    return basis_matrix(np.linspace(0.0, 1.0, samples), knots) @ control


def _densify(control: np.ndarray, count: int) -> np.ndarray:
    """Points evenly along a short control polygon, so a straight candidate is a B-spline too."""
    t = np.linspace(0.0, 1.0, count)
    seg = np.linspace(0.0, 1.0, len(control))
    return np.stack([np.interp(t, seg, control[:, k]) for k in range(control.shape[1])], axis=1)


def sample_polyline(control: np.ndarray, spacing: float) -> np.ndarray:
    """The spline as a polyline whose points are about ``spacing`` apart (same units)."""
    control = np.asarray(control, dtype=float)
    rough = evaluate(control, 200)
    length = float(np.sum(np.linalg.norm(np.diff(rough, axis=0), axis=1)))
    return evaluate(control, max(2, int(np.ceil(length / max(spacing, 1e-9))) + 1))


def random_candidates(rng: np.random.Generator, start: np.ndarray, goal: np.ndarray,
                      count: int, via_count: int, lateral_spread: float,
                      lo: np.ndarray, hi: np.ndarray) -> list[np.ndarray]:
    """``count`` control polygons start -> goal; the first is the straight line.

    Via points sit at evenly spaced fractions of the line, each offset sideways by
    N(0, lateral_spread) and along it by a little noise, then clipped to [lo, hi].
    """
    start = np.asarray(start, dtype=float)
    goal = np.asarray(goal, dtype=float)
    d = goal - start
    length = float(np.linalg.norm(d))
    along = d / length if length > 1e-12 else np.array([1.0, 0.0])
    normal = np.array([-along[1], along[0]])
    candidates = [np.stack([start, goal])]
    fractions = np.arange(1, via_count + 1) / (via_count + 1)
    for _ in range(max(0, count - 1)):
        side = rng.normal(0.0, lateral_spread, size=via_count)
        jitter = rng.normal(0.0, 0.1 * length / (via_count + 1), size=via_count)
        vias = (start + np.outer(fractions * length + jitter, along) + np.outer(side, normal))
        vias = np.clip(vias, lo, hi)
        candidates.append(np.vstack([start, vias, goal]))
    return candidates
