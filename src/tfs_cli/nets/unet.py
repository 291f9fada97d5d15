"""Diffusion Policy's conditional temporal U-Net (Chi et al. 2023): convolution over the time axis of an
action chunk (channels = action dims), FiLM-conditioned residual blocks, stride-2 down and transposed-conv
up with skip concatenation. The global condition is the sinusoidal step embedding (→ Linear–Mish–Linear)
concatenated with the observation features; every residual block turns it into a per-channel scale and bias.
As in DP, the finest level's skip is not consumed by the decoder (it has one level fewer than the encoder).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import torch
from torch import nn


class SinusoidalEmbedding(nn.Module):
    """(B,) float steps → (B, dim) [sin, cos] features at geometric frequencies."""

    def __init__(self, dim: int):
        super().__init__()
        half = dim // 2
        self.register_buffer("frequencies", torch.exp(-math.log(10000.0) * torch.arange(half) / (half - 1)),
                             persistent=False)

    def forward(self, step: torch.Tensor) -> torch.Tensor:
        angles = step[:, None].float() * self.frequencies[None]
        return torch.cat([angles.sin(), angles.cos()], dim=-1)


def conv_block(in_channels: int, out_channels: int, kernel: int, groups: int) -> nn.Sequential:
    """Conv1d–GroupNorm–Mish over (B, C, L), length preserved."""
    return nn.Sequential(nn.Conv1d(in_channels, out_channels, kernel, padding=kernel // 2),
                         nn.GroupNorm(groups, out_channels), nn.Mish())


class ConditionalResidualBlock(nn.Module):
    """(B, C_in, L), (B, cond_dim) → (B, C_out, L): conv block, FiLM (scale·x + bias), conv block, residual."""

    def __init__(self, in_channels: int, out_channels: int, cond_dim: int, kernel: int, groups: int):
        super().__init__()
        self.first = conv_block(in_channels, out_channels, kernel, groups)
        self.second = conv_block(out_channels, out_channels, kernel, groups)
        self.film = nn.Sequential(nn.Mish(), nn.Linear(cond_dim, 2 * out_channels))
        self.residual = nn.Conv1d(in_channels, out_channels, 1) if in_channels != out_channels else nn.Identity()

    def forward(self, x: torch.Tensor, cond: torch.Tensor) -> torch.Tensor:
        scale, bias = self.film(cond)[:, :, None].chunk(2, dim=1)
        h = self.first(x) * scale + bias
        return self.second(h) + self.residual(x)


class ConditionalUnet1D(nn.Module):
    """sample (B, L, A), timestep (B,) float (diffusion step or scaled flow time), cond (B, cond_dim) → (B, L, A).

    L must be divisible by 2 ** (len(down_dims) − 1)."""

    def __init__(self, action_dim: int, cond_dim: int, down_dims: Sequence[int] = (64, 128, 256), kernel: int = 5,
                 step_embed: int = 64, groups: int = 8):
        super().__init__()
        self.factor = 2 ** (len(down_dims) - 1)
        self.step_encoder = nn.Sequential(SinusoidalEmbedding(step_embed), nn.Linear(step_embed, 4 * step_embed),
                                          nn.Mish(), nn.Linear(4 * step_embed, step_embed))
        global_dim = step_embed + cond_dim

        def block(c_in: int, c_out: int) -> ConditionalResidualBlock:
            return ConditionalResidualBlock(c_in, c_out, global_dim, kernel, groups)

        dims = [action_dim, *down_dims]
        self.down = nn.ModuleList()
        for level, (c_in, c_out) in enumerate(zip(dims[:-1], dims[1:], strict=True)):
            last = level == len(down_dims) - 1
            sample = nn.Identity() if last else nn.Conv1d(c_out, c_out, 3, stride=2, padding=1)
            self.down.append(nn.ModuleList([block(c_in, c_out), block(c_out, c_out), sample]))
        self.mid = nn.ModuleList([block(down_dims[-1], down_dims[-1]), block(down_dims[-1], down_dims[-1])])
        self.up = nn.ModuleList()
        for c_out, c_in in reversed(list(zip(down_dims[:-1], down_dims[1:], strict=True))):
            upsample = nn.ConvTranspose1d(c_out, c_out, 4, stride=2, padding=1)
            self.up.append(nn.ModuleList([block(2 * c_in, c_out), block(c_out, c_out), upsample]))
        self.final = nn.Sequential(conv_block(down_dims[0], down_dims[0], kernel, groups),
                                   nn.Conv1d(down_dims[0], action_dim, 1))

    def forward(self, sample: torch.Tensor, timestep: torch.Tensor, cond: torch.Tensor) -> torch.Tensor:
        if sample.shape[1] % self.factor:
            raise ValueError(f"chunk length {sample.shape[1]} must be divisible by {self.factor}")
        x = sample.transpose(1, 2)
        condition = torch.cat([self.step_encoder(timestep.expand(len(sample))), cond], dim=-1)
        skips = []
        for first, second, downsample in self.down:
            x = second(first(x, condition), condition)
            skips.append(x)
            x = downsample(x)
        for block in self.mid:
            x = block(x, condition)
        for first, second, upsample in self.up:
            x = torch.cat([x, skips.pop()], dim=1)
            x = upsample(second(first(x, condition), condition))
        return self.final(x).transpose(1, 2)
