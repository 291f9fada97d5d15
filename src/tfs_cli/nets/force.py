"""Force encoder: 120 Hz wrench samples → one condition per 30 Hz frame, strictly causal."""

from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F


class CausalConvBlock(nn.Module):
    """Dilated causal 1-D conv (left padding only), LayerNorm over channels per sample (a norm over
    time would leak the future), GELU, residual."""

    def __init__(self, channels: int, dilation: int, kernel: int = 3):
        super().__init__()
        self.pad = (kernel - 1) * dilation
        self.conv = nn.Conv1d(channels, channels, kernel, dilation=dilation)
        self.norm = nn.LayerNorm(channels)

    def forward(self, x: torch.Tensor) -> torch.Tensor:          # (B, C, S)
        y = self.conv(F.pad(x, (self.pad, 0)))
        return x + F.gelu(self.norm(y.transpose(1, 2))).transpose(1, 2)


class ForceEncoder(nn.Module):
    """(B, S, 6) wrench, S = 4·T → (B, T, dim). The condition of frame k is the network output at
    sample 4k — the sample taken with frame k — so it depends on samples ≤ 4k only (usable at run
    time, when the frame's later samples do not exist yet). `scale` divides the raw wrench."""

    def __init__(self, dim: int, channels: int, dilations: list[int], per_frame: int = 4,
                 scale: tuple[float, float] = (10.0, 1.0)):
        super().__init__()
        self.per_frame = per_frame
        self.register_buffer("scale", torch.tensor([scale[0]] * 3 + [scale[1]] * 3))
        self.input = nn.Linear(6, channels)
        self.blocks = nn.Sequential(*[CausalConvBlock(channels, d) for d in dilations])
        self.output = nn.Linear(channels, dim)

    @classmethod
    def from_section(cls, section: dict, dim: int) -> ForceEncoder:
        """The baselines' wrench encoder (on normalised wrench) from a section's force_channels and force_dilations."""
        return cls(dim, section["force_channels"], section["force_dilations"], scale=(1.0, 1.0))

    def forward(self, wrench: torch.Tensor, causal_windows: bool = False) -> torch.Tensor:
        """`causal_windows`: the stream is made of per-frame windows that END at each frame's own
        sample (the run-time layout) rather than start at it (the store's): read the last sample."""
        x = self.input(wrench / self.scale).transpose(1, 2)
        y = self.blocks(x).transpose(1, 2)                          # (B, S, C)
        return self.output(y[:, self.per_frame - 1 if causal_windows else 0:: self.per_frame])
