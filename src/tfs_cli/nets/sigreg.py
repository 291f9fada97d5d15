"""SIGReg (LeJEPA): push latents toward an isotropic standard normal, one random slice at a time.

For M random unit directions (fresh each call), each 1-D projection of the batch is compared
with N(0, 1) by the Epps–Pulley statistic N·∫ w(t) |φ̂(t) − e^{−t²/2}|² dt, with φ̂ the empirical
characteristic function, integrated by the trapezoid rule on 17 knots over t ∈ [0, 3] (weights
doubled for the symmetric half) under the window w(t) = e^{−t²/2}; the slices are averaged.
"""

from __future__ import annotations

import torch


def epps_pulley(projections: torch.Tensor, knots: int = 17, t_max: float = 3.0) -> torch.Tensor:
    """Statistic per column of `projections` (N, M) → (M,)."""
    n = projections.shape[0]
    t = torch.linspace(0.0, t_max, knots, device=projections.device, dtype=projections.dtype)
    weights = torch.full_like(t, t_max / (knots - 1))
    weights[0] = weights[-1] = weights[0] / 2
    weights = 2 * weights * torch.exp(-t**2 / 2)
    tx = projections.unsqueeze(-1) * t                               # (N, M, K)
    real = torch.cos(tx).mean(0) - torch.exp(-t**2 / 2)
    imag = torch.sin(tx).mean(0)
    return n * ((real**2 + imag**2) * weights).sum(-1)


def sigreg(latents: torch.Tensor, slices: int, generator: torch.Generator | None = None) -> torch.Tensor:
    """Mean Epps–Pulley statistic of (N, D) latents over `slices` random unit directions."""
    directions = torch.randn(latents.shape[-1], slices, generator=generator, device="cpu", dtype=torch.float32)
    directions = (directions / directions.norm(dim=0, keepdim=True)).to(latents)
    return epps_pulley(latents @ directions).mean()
