"""Held-out accuracy and one-thread inference time of GridTopoNet weights.

`paip eval-gridtoponet --seed S --maps N --out DIR` scores the shipped 8-32 weights (or any
--weights file) on N fresh maps of the evaluation stream of seed S and writes DIR/metrics.json.
MSE is the paper's eq. 4 over every cell of every map; IoU is |pred & true| / |pred | true| of the
occupied cells over the whole set, with the prediction thresholded at 0.5.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from paip_mapping.gridtoponet import GridTopoNet, parameter_count
from paip_mapping.inference import Predictor, default_weights, load_model
from paip_mapping.map_generator import (GRID_SIZE, MASK_RATE, STREAM_EVAL, map_rng,
                                        random_batch)


def heldout_set(seed: int, maps: int, stream: int = STREAM_EVAL, size: int = GRID_SIZE,
                mask_rate: float = MASK_RATE) -> tuple[np.ndarray, np.ndarray]:
    """(observed, complete) float32 arrays (maps, 1, size, size) of one seeded stream."""
    return random_batch(map_rng(seed, stream), maps, size, mask_rate)


def score(model: GridTopoNet, observed: np.ndarray, complete: np.ndarray,
          batch: int = 32, progress: bool = False) -> dict[str, float]:
    """MSE and IoU (threshold 0.5) of the model's predictions over a whole held-out set."""
    model.eval()
    squared, intersection, union = 0.0, 0, 0
    starts = range(0, len(observed), batch)
    with torch.inference_mode():
        for start in tqdm(starts, desc='scoring', disable=not progress, unit='batch'):
            x = torch.from_numpy(observed[start:start + batch])
            y = torch.from_numpy(complete[start:start + batch])
            p = model(x)
            squared += float(((p - y) ** 2).sum())
            hit, truth = p >= 0.5, y >= 0.5
            intersection += int((hit & truth).sum())
            union += int((hit | truth).sum())
    return {'mse': squared / complete.size, 'iou': intersection / max(union, 1)}


def inference_times_ms(model: GridTopoNet, size: int = GRID_SIZE, runs: int = 200,
                       seed: int = 0) -> np.ndarray:
    """Per-call times (ms) of the production Predictor (one thread) on random observations."""
    predictor = Predictor(model, threads=1)
    rng = np.random.default_rng(seed)
    grids = np.where(rng.random((8, size, size)) < 0.02, 100, -1).astype(np.int8)
    for grid in grids:  # warm-up: tracing, freezing and the first optimised calls
        predictor.predict(grid)
    times = np.empty(runs)
    for i in range(runs):
        start = time.perf_counter()
        predictor.predict(grids[i % len(grids)])
        times[i] = (time.perf_counter() - start) * 1e3
    return times


def timing_summary(times_ms: np.ndarray) -> dict[str, float]:
    """Median and p99 of a set of timings, in ms."""
    return {'inference_ms': float(np.median(times_ms)),
            'inference_p99_ms': float(np.percentile(times_ms, 99))}


def main(argv: list[str] | None = None) -> int:
    """Entry point of `paip eval-gridtoponet`."""
    parser = argparse.ArgumentParser(
        prog='paip eval-gridtoponet',
        description='Held-out MSE / IoU and one-thread inference time of GridTopoNet weights.')
    parser.add_argument('--seed', type=int, default=7, help='seed of the held-out maps')
    parser.add_argument('--maps', type=int, default=500, help='number of held-out maps')
    parser.add_argument('--out', type=Path, required=True, help='output folder')
    parser.add_argument('--weights', type=Path, default=None,
                        help='state_dict file (default: the shipped 8-32 weights)')
    parser.add_argument('--runs', type=int, default=300, help='timed inference calls')
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    path = args.weights or default_weights('8-32')
    model = load_model(path)
    observed, complete = heldout_set(args.seed, args.maps)
    metrics = score(model, observed, complete, progress=True)
    times = inference_times_ms(model, runs=args.runs)
    result = {'weights': str(path), 'config': model.config.name,
              'parameters': parameter_count(model), 'seed': args.seed, 'maps': args.maps,
              'mask_rate': MASK_RATE, 'grid_size': GRID_SIZE, **metrics,
              **timing_summary(times), 'threads': 1, 'torch': torch.__version__,
              'paper_mse_8_32': 0.0284}
    write_report(args.out / 'metrics.json', result)
    return 0


def write_report(path: Path, result: dict) -> None:
    """Write a command's JSON result (closed at once, so nothing stays buffered) and show it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, 'w', encoding='utf-8') as stream:
        json.dump(result, stream, indent=2)
        stream.write('\n')
    print(json.dumps(result, indent=2))


if __name__ == '__main__':
    raise SystemExit(main())
