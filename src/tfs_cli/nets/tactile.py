"""Tactile tokenizer: both fingers' 35 x 20 x 3 fields → one frame latent z_t (the [CLS] output)."""

from __future__ import annotations

import torch
from torch import nn


class ResidualBlock(nn.Module):
    """Conv-GroupNorm-SiLU twice with a skip; `stride` 2 halves the grid (ceil)."""

    def __init__(self, channels_in: int, channels_out: int, stride: int = 1):
        super().__init__()
        self.conv1 = nn.Conv2d(channels_in, channels_out, 3, stride=stride, padding=1)
        self.norm1 = nn.GroupNorm(min(8, channels_out), channels_out)
        self.conv2 = nn.Conv2d(channels_out, channels_out, 3, padding=1)
        self.norm2 = nn.GroupNorm(min(8, channels_out), channels_out)
        self.skip = (nn.Identity() if stride == 1 and channels_in == channels_out
                     else nn.Conv2d(channels_in, channels_out, 1, stride=stride))
        self.act = nn.SiLU()

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        y = self.act(self.norm1(self.conv1(x)))
        return self.act(self.norm2(self.conv2(y)) + self.skip(x))


class TactileTokenizer(nn.Module):
    """(..., 2, 35, 20, 3) mm → (..., dim). A shared residual CNN per finger with `levels` stride-2
    stages gives H' x W' patch tokens; spatial and finger-identity embeddings are added; a [CLS]
    token is prepended to both fingers' tokens and a Transformer encoder of width `width` (default
    `dim`) mixes them; its [CLS] output, normalised (and mapped to `dim` when the widths differ)."""

    def __init__(self, dim: int, channels: int, levels: int, layers: int, heads: int, scale_mm: float = 1.0,
                 width: int | None = None):
        super().__init__()
        out_dim, dim = dim, width or dim
        self.scale = scale_mm
        blocks, width = [ResidualBlock(3, channels)], channels
        for _ in range(levels):
            blocks.append(ResidualBlock(width, width * 2, stride=2))
            width *= 2
        self.cnn = nn.Sequential(*blocks)
        rows, cols = 35, 20
        for _ in range(levels):
            rows, cols = (rows + 1) // 2, (cols + 1) // 2
        self.tokens = rows * cols
        self.project = nn.Linear(width, dim)
        self.position = nn.Parameter(torch.zeros(1, self.tokens, dim))
        self.finger = nn.Parameter(torch.zeros(2, 1, dim))
        self.cls = nn.Parameter(torch.zeros(1, 1, dim))
        nn.init.trunc_normal_(self.position, std=0.02)
        nn.init.trunc_normal_(self.finger, std=0.02)
        nn.init.trunc_normal_(self.cls, std=0.02)
        layer = nn.TransformerEncoderLayer(dim, heads, 4 * dim, dropout=0.0, activation="gelu", batch_first=True,
                                           norm_first=True)
        self.encoder = nn.TransformerEncoder(layer, layers, enable_nested_tensor=False)
        self.norm = nn.LayerNorm(dim)
        self.out = nn.Identity() if out_dim == dim else nn.Linear(dim, out_dim)

    @classmethod
    def from_section(cls, section: dict, dim: int, heads: int) -> TactileTokenizer:
        """The baselines' tactile encoder from a preset section's tactile_channels, _levels, _layers and _width."""
        return cls(dim, section["tactile_channels"], section["tactile_levels"], section["tactile_layers"], heads,
                   width=section["tactile_width"])

    def forward(self, tactile: torch.Tensor) -> torch.Tensor:
        lead = tactile.shape[:-4]
        x = tactile.reshape(-1, 35, 20, 3).permute(0, 3, 1, 2) / self.scale        # (N·2, 3, 35, 20)
        features = self.cnn(x).flatten(2).transpose(1, 2)                          # (N·2, tokens, width)
        tokens = self.project(features) + self.position
        tokens = tokens.reshape(-1, 2, self.tokens, tokens.shape[-1]) + self.finger.unsqueeze(0)
        tokens = tokens.flatten(1, 2)                                              # (N, 2·tokens, dim)
        tokens = torch.cat([self.cls.expand(len(tokens), -1, -1), tokens], dim=1)
        z = self.out(self.norm(self.encoder(tokens)[:, 0]))
        return z.reshape(*lead, -1)
