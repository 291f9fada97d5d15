"""Latent predictor: a Transformer over the chunk of H latents, every block AdaLN-Zero modulated
by the aligned condition (DiT): LayerNorm without affine, x·(1 + scale) + shift, gated residuals,
modulation layers initialised to zero so that each block starts as the identity."""

from __future__ import annotations

import torch
from torch import nn


class AdaLNZeroBlock(nn.Module):
    def __init__(self, dim: int, heads: int):
        super().__init__()
        self.norm1 = nn.LayerNorm(dim, elementwise_affine=False)
        self.attention = nn.MultiheadAttention(dim, heads, batch_first=True)
        self.norm2 = nn.LayerNorm(dim, elementwise_affine=False)
        self.mlp = nn.Sequential(nn.Linear(dim, 4 * dim), nn.GELU(), nn.Linear(4 * dim, dim))
        self.modulation = nn.Sequential(nn.SiLU(), nn.Linear(dim, 6 * dim))
        nn.init.zeros_(self.modulation[1].weight)
        nn.init.zeros_(self.modulation[1].bias)

    def forward(self, x: torch.Tensor, condition: torch.Tensor) -> torch.Tensor:
        shift1, scale1, gate1, shift2, scale2, gate2 = self.modulation(condition).chunk(6, dim=-1)
        h = self.norm1(x) * (1 + scale1) + shift1
        x = x + gate1 * self.attention(h, h, h, need_weights=False)[0]
        h = self.norm2(x) * (1 + scale2) + shift2
        return x + gate2 * self.mlp(h)


class LatentPredictor(nn.Module):
    """(B, H, dim) latents z_{t−H:t} and (B, H, dim) conditions → ẑ_{t−H+Δ:t+Δ} (B, H, dim)."""

    def __init__(self, dim: int, layers: int, heads: int, horizon: int):
        super().__init__()
        self.time = nn.Parameter(torch.zeros(1, horizon, dim))
        nn.init.trunc_normal_(self.time, std=0.02)
        self.blocks = nn.ModuleList(AdaLNZeroBlock(dim, heads) for _ in range(layers))
        self.norm = nn.LayerNorm(dim)
        self.head = nn.Linear(dim, dim)

    def forward(self, z: torch.Tensor, condition: torch.Tensor) -> torch.Tensor:
        x = z + self.time[:, : z.shape[1]]
        for block in self.blocks:
            x = block(x, condition)
        return self.head(self.norm(x))
