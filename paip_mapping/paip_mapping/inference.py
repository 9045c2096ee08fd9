"""Loading GridTopoNet weights and running them fast on one CPU thread.

The node, the evaluation and the benchmarks share this path, so the numbers they report are the
numbers of the code that runs. Speed-ups, measured on the 2-core development machine at 100 x 100
(8-32, one thread): eager 6.5 ms median, traced and frozen (BatchNorm folded into the
convolutions) 4.8 ms, channels_last + frozen 3.7 ms. The frozen module is specialised to one grid
size; a Predictor re-traces when the size changes.
"""
from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import torch

from paip_mapping.gridtoponet import GridTopoNet, GridTopoNetConfig

OBSERVED_SURFACE = 100  # value of a seen surface cell in /paip/observed_grid


def weights_dir() -> Path:
    """Shipped weights: the installed share folder if the package is installed, else the source."""
    try:
        from ament_index_python.packages import get_package_share_directory
        shared = Path(get_package_share_directory('paip_mapping')) / 'weights'
        if shared.is_dir():
            return shared
    except (ImportError, LookupError, ValueError):
        pass
    return Path(__file__).resolve().parent / 'weights'


def source_weights_dir() -> Path:
    """The package's source weights folder: where the trainer writes weights to be shipped."""
    return Path(__file__).resolve().parent / 'weights'


def default_weights(config: str = '8-32', ablation: bool = False) -> Path:
    """Path of a shipped state_dict for a configuration label ('8-32').

    The production weights (only 8-32 ships them), or with ablation=True, or where no production
    weights exist, the weights of the Table I ablation (all three configurations trained with
    one smaller, equal budget).
    """
    name = f'gridtoponet_{config}.pt'
    production = weights_dir() / name
    if not ablation and production.is_file():
        return production
    return weights_dir() / 'ablation' / name


def save_weights(model: GridTopoNet, path: Path, record: dict) -> None:
    """Write the state_dict and, beside it (same name, .json), the record of how it was made.

    Floats are stored as float16: half the size, no measurable loss.
    """
    state = {k: (v.half() if v.is_floating_point() else v) for k, v in model.state_dict().items()}
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save({'config': model.config.to_dict(), 'state_dict': state}, path)
    with open(path.with_suffix('.json'), 'w', encoding='utf-8') as stream:
        json.dump(record, stream, indent=2)
        stream.write('\n')


def load_model(path: Path | str) -> GridTopoNet:
    """GridTopoNet in eval mode, float32, from a file written by save_weights."""
    blob = torch.load(Path(path), map_location='cpu', weights_only=True)
    model = GridTopoNet(GridTopoNetConfig(**blob['config']))
    model.load_state_dict({k: v.float() if v.is_floating_point() else v
                           for k, v in blob['state_dict'].items()})
    return model.eval()


class Predictor:
    """Occupancy completion of observed grids with a frozen, channels_last GridTopoNet."""

    def __init__(self, model: GridTopoNet, threads: int | None = 1) -> None:
        if threads is not None:
            torch.set_num_threads(threads)
        self.model = model.eval().to(memory_format=torch.channels_last)
        self.parameters = sum(p.numel() for p in model.parameters())
        self._frozen: torch.jit.ScriptModule | None = None
        self._shape: tuple[int, int] | None = None

    def _compiled(self, shape: tuple[int, int]) -> torch.jit.ScriptModule:
        if self._frozen is None or self._shape != shape:
            example = torch.zeros((1, 1) + shape).to(memory_format=torch.channels_last)
            with torch.inference_mode(), warnings.catch_warnings():
                # the padding is computed from the (fixed) traced shape: that is intended
                warnings.simplefilter('ignore', torch.jit.TracerWarning)
                # torch 2.13 marks jit deprecated; it is still the fastest CPU path measured
                # here (torch.compile needs a compiler and seconds of start-up)
                warnings.simplefilter('ignore', DeprecationWarning)
                traced = torch.jit.trace(self.model, example, check_trace=False)
                self._frozen = torch.jit.freeze(traced)
                self._frozen(example)  # first calls run the optimisation passes
                self._frozen(example)
            self._shape = shape
        return self._frozen

    def predict_tensor(self, grid: torch.Tensor) -> torch.Tensor:
        """(H, W) float32 binary input -> (H, W) occupancy probability."""
        frozen = self._compiled(tuple(grid.shape))
        with torch.inference_mode():
            x = grid.reshape((1, 1) + tuple(grid.shape)).contiguous(
                memory_format=torch.channels_last)
            return frozen(x)[0, 0]

    def predict(self, observed: np.ndarray) -> np.ndarray:
        """Observed grid (H, W) in OccupancyGrid values (-1, 0, 100) -> float32 probabilities."""
        binary = torch.from_numpy((np.asarray(observed) == OBSERVED_SURFACE).astype(np.float32))
        return self.predict_tensor(binary).numpy().copy()
