"""Random cabinet-clutter maps and proximity-like partial observations, for GridTopoNet.

Self-supervised training (paper IV-B) needs pairs (partial observation, complete map). A complete
map is a 100 x 100 binary grid (row 0 is the cabinet's open side, where the robot is, at -y) with
1 to 15 non-overlapping objects of the shapes a cabinet holds: boxes (rotated rectangles),
cylinders (discs), bottles (small discs standing, capsules lying) and irregular polygons. Sizes
are in cells of 5.5 mm: a box side of 6 to 24 cells is 3.3 to 13 cm.

The observation hides 90 % of each object the way a proximity sweep from the robot sees it: the
cells kept are those nearest the object's face towards row 0 (depth behind the first object cell
of the same column), with a small random tilt of the sweep direction so that a side face is
sometimes seen a little more than the other, and random tie breaks. Uniform random masking would
teach the network a problem the robot never has.

Everything draws from a numpy Generator: seeded and reproducible.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

GRID_SIZE = 100
MASK_RATE = 0.9
SHAPES = ('box', 'cylinder', 'bottle', 'irregular')

# Independent random streams derived from one seed, so training, validation and evaluation
# maps never coincide even when the same seed is given.
STREAM_TRAIN, STREAM_VALIDATION, STREAM_EVAL = 1, 2, 3


def map_rng(seed: int, stream: int) -> np.random.Generator:
    """The Generator of one stream (train / validation / eval) of a seed."""
    return np.random.default_rng([int(seed), int(stream)])


@dataclass
class MapSample:
    """One complete map, its object labels (0 free, k = object k) and its observation."""

    complete: np.ndarray   # (H, W) uint8, 1 occupied
    labels: np.ndarray     # (H, W) int16, 0 free, 1..n object index
    observed: np.ndarray   # (H, W) uint8, 1 seen surface


def polygon_mask(vertices: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """Even-odd point-in-polygon for cell centres; vertices (K, 2) as (row, col)."""
    inside = np.zeros(rows.shape, dtype=bool)
    vr, vc = vertices[:, 0], vertices[:, 1]
    for i in range(len(vertices)):
        r0, c0, r1, c1 = vr[i - 1], vc[i - 1], vr[i], vc[i]
        crosses = (r0 > rows) != (r1 > rows)
        with np.errstate(divide='ignore', invalid='ignore'):
            col_at = c0 + (rows - r0) * (c1 - c0) / (r1 - r0)
        inside ^= crosses & (cols < col_at)
    return inside


def _box(rng: np.random.Generator) -> np.ndarray:
    half = rng.uniform(3.0, 12.0, size=2)
    angle = rng.uniform(0.0, np.pi)
    corners = np.array([[-1, -1], [-1, 1], [1, 1], [1, -1]]) * half
    rot = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    return corners @ rot.T


def _disc(radius: float, n: int = 24) -> np.ndarray:
    a = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    return np.stack([radius * np.sin(a), radius * np.cos(a)], axis=1)


def _bottle(rng: np.random.Generator) -> np.ndarray:
    radius = rng.uniform(3.0, 6.0)
    if rng.random() < 0.6:  # standing bottle: a small disc
        return _disc(radius)
    length = rng.uniform(10.0, 30.0)  # lying bottle: a capsule
    a = np.linspace(-np.pi / 2, np.pi / 2, 9)
    right = np.stack([radius * np.sin(a), length / 2 + radius * np.cos(a)], axis=1)
    left = -right
    capsule = np.concatenate([right, left])
    angle = rng.uniform(0.0, np.pi)
    rot = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    return capsule @ rot.T


def _irregular(rng: np.random.Generator) -> np.ndarray:
    n = int(rng.integers(5, 10))
    angles = np.sort(rng.uniform(0.0, 2 * np.pi, size=n))
    radii = rng.uniform(4.0, 12.0) * rng.uniform(0.55, 1.0, size=n)
    return np.stack([radii * np.sin(angles), radii * np.cos(angles)], axis=1)


def random_outline(rng: np.random.Generator, shape: str) -> np.ndarray:
    """Outline (K, 2) in cells, centred on the origin, of one object of the named shape."""
    if shape == 'box':
        return _box(rng)
    if shape == 'cylinder':
        return _disc(rng.uniform(4.0, 10.0))
    if shape == 'bottle':
        return _bottle(rng)
    return _irregular(rng)


def random_complete_map(rng: np.random.Generator, size: int = GRID_SIZE,
                        objects: tuple[int, int] = (1, 15), gap_cells: int = 1,
                        tries: int = 40) -> np.ndarray:
    """Labels (size, size) int16 of 1..n non-overlapping objects.

    An object that finds no free place in `tries` draws is dropped, so crowded maps may hold
    fewer objects than drawn.
    """
    labels = np.zeros((size, size), dtype=np.int16)
    wanted = int(rng.integers(objects[0], objects[1] + 1))
    placed = 0
    for _ in range(wanted):
        outline = random_outline(rng, SHAPES[int(rng.integers(len(SHAPES)))])
        lo, hi = outline.min(axis=0), outline.max(axis=0)
        if np.any(hi - lo >= size):  # larger than a small grid: drop it
            continue
        for _ in range(tries):
            window = _place(outline, rng.uniform(-lo, size - hi), size, gap_cells)
            if window is None:
                continue
            (r0, c0), mask, grown = window
            region = labels[r0:r0 + grown.shape[0], c0:c0 + grown.shape[1]]
            if not (region[grown] > 0).any():
                placed += 1
                region[mask] = placed
                break
    return labels


def _place(outline: np.ndarray, centre: np.ndarray, size: int, gap_cells: int
           ) -> tuple[tuple[int, int], np.ndarray, np.ndarray] | None:
    """Rasterise an outline at centre inside its bounding window (clipped to the grid).

    Returns the window's corner, the object mask and the mask grown by the gap, or None when the
    object covers no cell centre. Only the window is rasterised: placement stays cheap.
    """
    vertices = outline + centre
    r0 = max(int(np.floor(vertices[:, 0].min())) - gap_cells, 0)
    c0 = max(int(np.floor(vertices[:, 1].min())) - gap_cells, 0)
    r1 = min(int(np.ceil(vertices[:, 0].max())) + gap_cells + 1, size)
    c1 = min(int(np.ceil(vertices[:, 1].max())) + gap_cells + 1, size)
    rows, cols = np.mgrid[r0:r1, c0:c1]
    mask = polygon_mask(vertices, rows + 0.5, cols + 0.5)
    if not mask.any():
        return None
    return (r0, c0), mask, _dilate(mask, gap_cells)


def _dilate(mask: np.ndarray, cells: int) -> np.ndarray:
    """Square (Chebyshev) dilation by `cells`, with numpy shifts only."""
    out = mask.copy()
    for _ in range(cells):
        grown = out.copy()
        grown[1:] |= out[:-1]
        grown[:-1] |= out[1:]
        grown[:, 1:] |= grown[:, :-1].copy()
        grown[:, :-1] |= grown[:, 1:].copy()
        out = grown
    return out


def observe(labels: np.ndarray, rng: np.random.Generator,
            mask_rate: float = MASK_RATE, tilt: float = 0.3) -> np.ndarray:
    """Seen-surface grid (uint8) keeping (1 - mask_rate) of each object's cells, front first."""
    observed = np.zeros(labels.shape, dtype=np.uint8)
    for k in range(1, int(labels.max()) + 1):
        r, c = np.nonzero(labels == k)
        if r.size == 0:
            continue
        front = np.full(labels.shape[1], labels.shape[0], dtype=np.int64)
        np.minimum.at(front, c, r)
        slope = rng.uniform(-tilt, tilt)
        score = (r - front[c]) + slope * (c - c.mean()) + rng.uniform(0.0, 0.5, size=r.size)
        keep = max(1, int(round((1.0 - mask_rate) * r.size)))
        chosen = np.argsort(score, kind='stable')[:keep]
        observed[r[chosen], c[chosen]] = 1
    return observed


def random_sample(rng: np.random.Generator, size: int = GRID_SIZE,
                  mask_rate: float = MASK_RATE) -> MapSample:
    """One (complete map, labels, observation) triple."""
    labels = random_complete_map(rng, size)
    return MapSample(complete=(labels > 0).astype(np.uint8), labels=labels,
                     observed=observe(labels, rng, mask_rate))


def random_batch(rng: np.random.Generator, count: int, size: int = GRID_SIZE,
                 mask_rate: float = MASK_RATE) -> tuple[np.ndarray, np.ndarray]:
    """(observed, complete) float32 arrays of shape (count, 1, size, size)."""
    observed = np.empty((count, 1, size, size), dtype=np.float32)
    complete = np.empty_like(observed)
    for i in range(count):
        sample = random_sample(rng, size, mask_rate)
        observed[i, 0] = sample.observed
        complete[i, 0] = sample.complete
    return observed, complete
