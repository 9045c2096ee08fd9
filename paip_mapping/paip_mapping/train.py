"""Self-supervised GridTopoNet training (paper IV-B): `paip train-gridtoponet`.

Every step draws fresh maps from the training stream of the seed (so there is no fixed data set to
over-fit), hides 90 % of each object front-first, and fits the complete map. To stay within
minutes on a 2-core CPU, most steps train on random 64 x 64 crops of 100 x 100 maps (the network
is fully convolutional and the object density is that of the full maps); the last
`--full-fraction` of the steps train on whole 100 x 100 maps, the production size with its padding.
Adam with a cosine-decayed learning rate. Loss: MSE (eq. 4) by default, BCE as the alternative
(the authors' code uses BCE); see docs/architecture.md for the comparison.
"""
from __future__ import annotations

import argparse
import json
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn
from tqdm import tqdm

from paip_mapping.evaluate import heldout_set, score
from paip_mapping.gridtoponet import GridTopoNet, GridTopoNetConfig, parameter_count
from paip_mapping.inference import save_weights, source_weights_dir
from paip_mapping.map_generator import (GRID_SIZE, MASK_RATE, STREAM_TRAIN, STREAM_VALIDATION,
                                        map_rng, random_batch)


@dataclass
class TrainSettings:
    """Everything that determines a training run (recorded in the weights' JSON)."""

    config: str = '8-32'
    seed: int = 0
    epochs: int = 100
    steps_per_epoch: int = 20
    batch: int = 16
    crop: int = 64
    full_fraction: float = 0.15
    learning_rate: float = 3e-3
    loss: str = 'mse'
    validation_maps: int = 200
    threads: int = 1
    max_minutes: float = 30.0
    mask_rate: float = MASK_RATE


def _crops(observed: np.ndarray, complete: np.ndarray, size: int,
           rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """One random size x size crop of each map (both arrays cropped alike)."""
    n, _, height, width = observed.shape
    rows = rng.integers(0, height - size + 1, size=n)
    cols = rng.integers(0, width - size + 1, size=n)
    xs = np.stack([observed[i, :, r:r + size, c:c + size] for i, (r, c) in
                   enumerate(zip(rows, cols))])
    ys = np.stack([complete[i, :, r:r + size, c:c + size] for i, (r, c) in
                   enumerate(zip(rows, cols))])
    return xs, ys


def make_loss(name: str) -> nn.Module:
    """MSE (the paper's eq. 4) or BCE (the authors' code)."""
    if name == 'mse':
        return nn.MSELoss()
    if name == 'bce':
        return nn.BCELoss()
    raise ValueError(f'unknown loss {name!r}: mse or bce')


def train(settings: TrainSettings, progress: bool = True) -> tuple[GridTopoNet, dict]:
    """Train one network; return it (eval mode) and the record of the run."""
    torch.manual_seed(settings.seed)
    torch.set_num_threads(settings.threads)
    rng = map_rng(settings.seed, STREAM_TRAIN)
    model = GridTopoNet(GridTopoNetConfig.parse(settings.config))
    loss_fn = make_loss(settings.loss)
    optimiser = torch.optim.Adam(model.parameters(), lr=settings.learning_rate)
    total = settings.epochs * settings.steps_per_epoch
    schedule = torch.optim.lr_scheduler.LambdaLR(
        optimiser, lambda step: 0.5 * (1 + math.cos(math.pi * min(step / total, 1.0))))
    full_from = int(round(total * (1.0 - settings.full_fraction)))
    started = time.monotonic()
    losses: list[float] = []
    samples, step = 0, 0
    bar = tqdm(total=total, desc=f'train {settings.config} {settings.loss}', disable=not progress)
    model.train()
    while step < total and time.monotonic() - started < settings.max_minutes * 60:
        observed, complete = random_batch(rng, settings.batch, GRID_SIZE, settings.mask_rate)
        if step < full_from and settings.crop < GRID_SIZE:
            observed, complete = _crops(observed, complete, settings.crop, rng)
        loss = loss_fn(model(torch.from_numpy(observed)), torch.from_numpy(complete))
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        schedule.step()
        losses.append(loss.item())
        samples += settings.batch
        step += 1
        bar.update(1)
        bar.set_postfix(loss=f'{np.mean(losses[-20:]):.4f}')
    bar.close()
    model.eval()
    val_obs, val_true = heldout_set(settings.seed, settings.validation_maps, STREAM_VALIDATION)
    metrics = score(model, val_obs, val_true)
    record = {'settings': asdict(settings), 'parameters': parameter_count(model),
              'steps': step, 'epochs_completed': step / settings.steps_per_epoch,
              'samples': samples, 'minutes': (time.monotonic() - started) / 60,
              'final_train_loss': float(np.mean(losses[-20:])) if losses else None,
              'first_train_loss': float(np.mean(losses[:20])) if losses else None,
              'validation': {'maps': settings.validation_maps, 'grid_size': GRID_SIZE,
                             **metrics},
              'torch': torch.__version__, 'numpy': np.__version__}
    return model, record


def main(argv: list[str] | None = None) -> int:
    """Entry point of `train_gridtoponet` and `paip train-gridtoponet`."""
    defaults = TrainSettings()
    parser = argparse.ArgumentParser(prog='paip train-gridtoponet', description=__doc__.split(
        '\n')[0], formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument('--config', default=defaults.config, help='C_init-C_bot, e.g. 8-32')
    for name in ('seed', 'epochs', 'steps_per_epoch', 'batch', 'crop', 'validation_maps',
                 'threads'):
        parser.add_argument('--' + name.replace('_', '-'), type=int,
                            default=getattr(defaults, name))
    for name in ('full_fraction', 'learning_rate', 'max_minutes', 'mask_rate'):
        parser.add_argument('--' + name.replace('_', '-'), type=float,
                            default=getattr(defaults, name))
    parser.add_argument('--loss', choices=('mse', 'bce'), default=defaults.loss)
    parser.add_argument('--out', type=Path, default=None,
                        help='weights file (default: the package source weights folder, '
                        'whose files '
                        'setup.py installs)')
    args = parser.parse_args(argv)
    settings = TrainSettings(**{k: v for k, v in vars(args).items() if k != 'out'})
    out = args.out or source_weights_dir() / f'gridtoponet_{settings.config}.pt'
    model, record = train(settings)
    save_weights(model, out, record)
    print(json.dumps({'weights': str(out), 'validation': record['validation'],
                      'minutes': round(record['minutes'], 2), 'steps': record['steps']}))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
