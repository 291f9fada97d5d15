"""The TacForeSight fusion blocks (§III-B): current–future tactile interaction and the
tactile-guided channel gate."""

from __future__ import annotations

import torch
from torch import nn


class TactileInteraction(nn.Module):
    """Current latents z (B, H, D) and predicted latents ẑ (B, H, D) → h_tac (B, d).

    Both are projected to width d and given learnable temporal embeddings (one table each);
    cross-attention with Q = current, K = V = predicted; residual and LayerNorm; mean over time.
    `mode` selects the ablations: "cross" (the paper), "self" (w/o predicted tactile: K = V =
    current), "concat" (w/o cross-attention: [z_t, ẑ_t] projected per step, no attention).
    """

    def __init__(self, latent_dim: int, width: int, heads: int, horizon: int, mode: str = "cross"):
        super().__init__()
        if mode not in ("cross", "self", "concat"):
            raise ValueError("mode must be cross, self or concat")
        self.mode = mode
        self.current = nn.Linear(latent_dim, width)
        self.predicted = nn.Linear(latent_dim, width)
        self.time_current = nn.Parameter(torch.zeros(1, horizon, width))
        self.time_predicted = nn.Parameter(torch.zeros(1, horizon, width))
        nn.init.trunc_normal_(self.time_current, std=0.02)
        nn.init.trunc_normal_(self.time_predicted, std=0.02)
        if mode == "concat":
            self.mix = nn.Sequential(nn.Linear(2 * width, width), nn.GELU(), nn.Linear(width, width))
        else:
            self.attention = nn.MultiheadAttention(width, heads, batch_first=True)
        self.norm = nn.LayerNorm(width)

    def forward(self, z: torch.Tensor, zhat: torch.Tensor | None = None) -> torch.Tensor:
        query = self.current(z) + self.time_current
        if self.mode == "self":
            mixed = self.attention(query, query, query, need_weights=False)[0]
        else:
            future = self.predicted(zhat) + self.time_predicted
            if self.mode == "concat":
                mixed = self.mix(torch.cat([query, future], dim=-1))
            else:
                mixed = self.attention(query, future, future, need_weights=False)[0]
        return self.norm(query + mixed).mean(dim=1)


class ChannelGate(nn.Module):
    """h_vt = (1 − α) ⊙ P_img(h_img) + α ⊙ P_tac(h_tac), α = σ(MLP(h_tac)) ∈ (0, 1)^d.

    With `adaptive=False` (the w/o adaptive gate ablation) the two projections are concatenated
    and mapped back to width d instead. `forward` returns (h_vt (B, d), α (B, d) or None)."""

    def __init__(self, image_dim: int, tactile_dim: int, width: int, adaptive: bool = True):
        super().__init__()
        self.adaptive = adaptive
        self.image = nn.Linear(image_dim, width)
        self.tactile = nn.Linear(tactile_dim, width)
        if adaptive:
            self.gate = nn.Sequential(nn.Linear(tactile_dim, width), nn.GELU(), nn.Linear(width, width))
        else:
            self.merge = nn.Linear(2 * width, width)

    def forward(self, h_img: torch.Tensor, h_tac: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor | None]:
        image, tactile = self.image(h_img), self.tactile(h_tac)
        if not self.adaptive:
            return self.merge(torch.cat([image, tactile], dim=-1)), None
        alpha = torch.sigmoid(self.gate(h_tac))
        return (1 - alpha) * image + alpha * tactile, alpha
