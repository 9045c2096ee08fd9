"""The learned sampler's network: predicts where a path from start to goal runs on a cost map.

Input: 4 x H x W (cost, a Gaussian blob at the start, one at the goal, a Gaussian ridge along
the straight start-goal segment: the prior a path deviates from, which a small network could not
see across a 100-cell map by itself); output: per-cell logit
that the cell lies on (or next to) a solved path. Small on purpose (about 33 k parameters,
working at half resolution: a few ms on one CPU thread for a 100 x 100 map), since its inference
Trained by ``paip train-sampler`` on maps generated from a seed disjoint from the benchmark's,
labelled with this package's own planner (RRT-Connect, generous time, shortened paths); the
weights ship in paip_planner/weights/learned_sampler.pt.
"""
from __future__ import annotations

import argparse
import pathlib
import time

import numpy as np

WEIGHTS = pathlib.Path(__file__).resolve().parent / 'weights' / 'learned_sampler.pt'
_MODEL_CACHE = {}


def build_model():
    """The network (torch imported lazily: it takes seconds)."""
    import torch
    from torch import nn

    class PathHeatNet(nn.Module):
        """Two-level encoder-decoder with dilated convolutions at the coarse level."""

        def __init__(self):
            super().__init__()
            self.enc = nn.Sequential(nn.AvgPool2d(2), nn.Conv2d(4, 16, 3, padding=1), nn.ReLU(),
                                     nn.Conv2d(16, 16, 3, padding=2, dilation=2), nn.ReLU())
            self.mid = nn.Sequential(
                nn.MaxPool2d(2), nn.Conv2d(16, 32, 3, padding=1), nn.ReLU(),
                nn.Conv2d(32, 32, 3, padding=2, dilation=2), nn.ReLU(),
                nn.Conv2d(32, 32, 3, padding=4, dilation=4), nn.ReLU())
            self.dec = nn.Sequential(nn.Conv2d(48, 16, 3, padding=1), nn.ReLU(),
                                     nn.Conv2d(16, 1, 1))

        def forward(self, x):
            e = self.enc(x)
            m = nn.functional.interpolate(self.mid(e), size=e.shape[-2:], mode='nearest')
            out = self.dec(torch.cat([e, m], dim=1))
            return nn.functional.interpolate(out, size=x.shape[-2:], mode='nearest')[:, 0]
    return PathHeatNet()


def encode(cost: np.ndarray, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """The 4-channel input for one query (float32)."""
    h, w = cost.shape
    rows, cols = np.mgrid[0:h, 0:w] + 0.5
    out = np.empty((4, h, w), dtype=np.float32)
    out[0] = cost
    for k, p in ((1, start), (2, goal)):
        out[k] = np.exp(-((cols - p[0]) ** 2 + (rows - p[1]) ** 2) / (2.0 * 3.0 ** 2))
    d = np.asarray(goal, dtype=float) - np.asarray(start, dtype=float)
    t = np.clip(((cols - start[0]) * d[0] + (rows - start[1]) * d[1]) / max(d @ d, 1e-9), 0, 1)
    dist2 = (cols - start[0] - t * d[0]) ** 2 + (rows - start[1] - t * d[1]) ** 2
    out[3] = np.exp(-dist2 / (2.0 * 8.0 ** 2))
    return out


def load_model(path: pathlib.Path = WEIGHTS):
    """The shipped network, loaded once per process.

    Inference runs on one torch thread: with more, torch's idle OpenMP workers spin and starve
    the planners (and PRM's roadmap thread) of the CPU on this 2-core machine.
    """
    import torch
    torch.set_num_threads(1)
    key = str(path)
    if key not in _MODEL_CACHE:
        model = build_model()
        model.load_state_dict(torch.load(path, map_location='cpu', weights_only=True))
        model.eval()
        _MODEL_CACHE[key] = model
    return _MODEL_CACHE[key]


def predict(model, cost: np.ndarray, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """Path probability per cell (H x W)."""
    import torch
    with torch.no_grad():
        x = torch.from_numpy(encode(cost, start, goal))[None]
        return torch.sigmoid(model(x))[0].numpy()


def path_mask(shape: tuple[int, int], path: np.ndarray, grow: int = 1) -> np.ndarray:
    """Cells the path crosses, grown by ``grow`` cells (the training label)."""
    from paip_planner import grid_geometry as gg
    mask = np.zeros(shape, dtype=bool)
    for a, b in zip(path[:-1], path[1:]):
        cells, _, _ = gg.segment_cells(a, b)
        mask[np.clip(cells[:, 1], 0, shape[0] - 1), np.clip(cells[:, 0], 0, shape[1] - 1)] = True
    for _ in range(grow):
        p = np.pad(mask, 1)
        mask = mask | p[:-2, 1:-1] | p[2:, 1:-1] | p[1:-1, :-2] | p[1:-1, 2:]
    return mask


def make_dataset(seed: int, maps: int) -> tuple[np.ndarray, np.ndarray]:
    """Inputs and labels from solved queries on generated maps."""
    from paip_planner.maps import generate_map_set
    from paip_planner.planning_core import GridPlanner
    cost_maps, queries = generate_map_set(seed, maps)
    planner = GridPlanner(seed=seed)
    xs, ys = [], []
    for grid, qs in zip(cost_maps, queries):
        planner.set_map(grid)
        for q in qs:
            start, goal = q[:2] + 0.5, q[2:] + 0.5
            result = planner.plan(start, goal, 0.1)
            if result.success:
                xs.append(encode(grid, start, goal))
                ys.append(path_mask(grid.shape, result.path))
    return np.stack(xs), np.stack(ys).astype(np.float32)


def train(seed: int, maps: int, epochs: int, out: pathlib.Path, threads: int) -> dict:
    """Train and save; returns the final losses."""
    import torch
    from tqdm import tqdm
    torch.manual_seed(seed)
    torch.set_num_threads(threads)
    t0 = time.perf_counter()
    x, y = make_dataset(seed, maps)
    n_val = max(1, len(x) // 10)
    xt, yt = torch.from_numpy(x[n_val:]), torch.from_numpy(y[n_val:])
    xv, yv = torch.from_numpy(x[:n_val]), torch.from_numpy(y[:n_val])
    model = build_model()
    optimiser = torch.optim.Adam(model.parameters(), lr=3e-3)
    loss_fn = torch.nn.BCEWithLogitsLoss(pos_weight=torch.tensor(5.0))
    generator = torch.Generator().manual_seed(seed)
    for _ in tqdm(range(epochs), desc='train-sampler'):
        model.train()
        for idx in torch.randperm(len(xt), generator=generator).split(32):
            optimiser.zero_grad()
            loss = loss_fn(model(xt[idx]), yt[idx])
            loss.backward()
            optimiser.step()
    model.eval()
    with torch.no_grad():
        val = float(loss_fn(model(xv), yv))
        pred = torch.sigmoid(model(xv)) > 0.5
        iou = float((pred & (yv > 0.5)).sum() / max(1, (pred | (yv > 0.5)).sum()))
    out.parent.mkdir(parents=True, exist_ok=True)
    torch.save(model.state_dict(), out)
    return {'examples': len(x), 'val_loss': val, 'val_iou': iou,
            'parameters': sum(p.numel() for p in model.parameters()),
            'train_s': time.perf_counter() - t0}


def main(argv: list[str] | None = None) -> int:
    """``paip train-sampler``: train the learned sampler and write its weights."""
    parser = argparse.ArgumentParser(prog='train-sampler', description=__doc__.split('\n')[0])
    parser.add_argument('--seed', type=int, default=1000,
                        help='map seed (the benchmark uses 0: keep them apart)')
    parser.add_argument('--maps', type=int, default=300, help='training maps (4 queries each)')
    parser.add_argument('--epochs', type=int, default=12)
    parser.add_argument('--threads', type=int, default=1, help='torch threads (shared machine)')
    parser.add_argument('--out', type=pathlib.Path, default=WEIGHTS, help='weights file')
    args = parser.parse_args(argv)
    report = train(args.seed, args.maps, args.epochs, args.out, args.threads)
    print(f'wrote {args.out}: ' + ', '.join(f'{k} {v:.4g}' if isinstance(v, float) else
                                          f'{k} {v}' for k, v in report.items()))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
