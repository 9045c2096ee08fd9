"""GridTopoNet: completes a partially observed binary workspace grid (paper section IV-B).

The network follows the paper's text, not the smaller network of the authors' public code:
three encoder blocks (two 3x3 convolutions, each with batch normalisation and ReLU, then 2x2
max pooling), a bottleneck of three dilated 3x3 convolutions (dilation 2, 3, 1), three decoder
blocks (2x2 stride-2 transposed convolution, concatenation with the encoder features of the same
level, two 3x3 convolutions with batch normalisation and ReLU) and a 3x3 convolution with sigmoid.
Channels: C_init, 2 C_init, 4 C_init at the three encoder levels, C_bot in the bottleneck.

Three poolings need a side divisible by 8. A 100 x 100 grid is zero-padded (zero = nothing seen,
so the padding is the same evidence as an unseen border) to the next multiple of 8, 104 x 104, as
symmetrically as possible (2 cells each side), and the output is cropped back to 100 x 100. The
network is fully convolutional, so the same weights run on any grid size.

No rclpy here: the node, the trainer and the benchmarks all import this module.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import torch
from torch import nn
from torch.nn import functional as F  # noqa: N812

DOWNSAMPLING = 8  # three 2x2 max poolings


@dataclass(frozen=True)
class GridTopoNetConfig:
    """The two architectural hyper-parameters of Table I."""

    c_init: int = 8
    c_bot: int = 32

    @property
    def name(self) -> str:
        """Table I's label, e.g. '8-32'."""
        return f'{self.c_init}-{self.c_bot}'

    @classmethod
    def parse(cls, label: str) -> GridTopoNetConfig:
        """Parse '8-32' into GridTopoNetConfig(8, 32)."""
        c_init, c_bot = (int(part) for part in label.split('-'))
        return cls(c_init, c_bot)

    def to_dict(self) -> dict:
        """Plain dict for JSON records."""
        return asdict(self)


def _conv_bn_relu(c_in: int, c_out: int, dilation: int = 1) -> list[nn.Module]:
    """3x3 convolution, batch normalisation, ReLU; padding keeps the spatial size."""
    return [nn.Conv2d(c_in, c_out, 3, padding=dilation, dilation=dilation, bias=False),
            nn.BatchNorm2d(c_out), nn.ReLU(inplace=True)]


def _double_conv(c_in: int, c_out: int) -> nn.Sequential:
    """Two 3x3 convolution + BN + ReLU layers: one encoder or decoder block's body."""
    return nn.Sequential(*_conv_bn_relu(c_in, c_out), *_conv_bn_relu(c_out, c_out))


class GridTopoNet(nn.Module):
    """U-Net-shaped occupancy completion network; input and output are (N, 1, H, W) in [0, 1]."""

    def __init__(self, config: GridTopoNetConfig = GridTopoNetConfig()) -> None:
        super().__init__()
        self.config = config
        c1, c2, c3, cb = config.c_init, 2 * config.c_init, 4 * config.c_init, config.c_bot
        self.enc1 = _double_conv(1, c1)
        self.enc2 = _double_conv(c1, c2)
        self.enc3 = _double_conv(c2, c3)
        self.pool = nn.MaxPool2d(2)
        self.bottleneck = nn.Sequential(
            *_conv_bn_relu(c3, cb, dilation=2), *_conv_bn_relu(cb, cb, dilation=3),
            *_conv_bn_relu(cb, cb, dilation=1))
        self.up3 = nn.ConvTranspose2d(cb, c3, 2, stride=2)
        self.dec3 = _double_conv(2 * c3, c3)
        self.up2 = nn.ConvTranspose2d(c3, c2, 2, stride=2)
        self.dec2 = _double_conv(2 * c2, c2)
        self.up1 = nn.ConvTranspose2d(c2, c1, 2, stride=2)
        self.dec1 = _double_conv(2 * c1, c1)
        self.head = nn.Conv2d(c1, 1, 3, padding=1)

    def forward(self, grid: torch.Tensor) -> torch.Tensor:
        """Occupancy probability per cell, same spatial size as the input (padded and cropped)."""
        height, width = grid.shape[-2:]
        padded, (top, left) = pad_to_multiple(grid)
        e1 = self.enc1(padded)
        e2 = self.enc2(self.pool(e1))
        e3 = self.enc3(self.pool(e2))
        b = self.bottleneck(self.pool(e3))
        d3 = self.dec3(torch.cat([self.up3(b), e3], dim=1))
        d2 = self.dec2(torch.cat([self.up2(d3), e2], dim=1))
        d1 = self.dec1(torch.cat([self.up1(d2), e1], dim=1))
        out = torch.sigmoid(self.head(d1))
        return out[..., top:top + height, left:left + width]


def padding_for(size: int, multiple: int = DOWNSAMPLING) -> tuple[int, int]:
    """(before, after) zero padding that brings size to the next multiple, split evenly."""
    total = (-size) % multiple
    return total // 2, total - total // 2


def pad_to_multiple(grid: torch.Tensor) -> tuple[torch.Tensor, tuple[int, int]]:
    """Zero-pad the last two dimensions to multiples of 8; return the tensor and (top, left)."""
    top, bottom = padding_for(grid.shape[-2])
    left, right = padding_for(grid.shape[-1])
    if top == bottom == left == right == 0:
        return grid, (0, 0)
    return F.pad(grid, (left, right, top, bottom)), (top, left)


def parameter_count(model: nn.Module) -> int:
    """Trainable parameters (BatchNorm running statistics are buffers, not counted)."""
    return sum(p.numel() for p in model.parameters() if p.requires_grad)


PAPER_PARAMETERS = {'4-16': 7397, '8-32': 29321, '16-64': 116753}
PAPER_MSE = {'4-16': 0.0388, '8-32': 0.0284, '16-64': 0.0284}
PAPER_INFERENCE_MS = {'4-16': 0.253, '8-32': 0.261, '16-64': 0.269}
