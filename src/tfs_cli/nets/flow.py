"""Conditional flow matching, the TacForeSight action head.

A^τ = (1 − τ)·A⁰ + τ·A¹ with A⁰ ~ N(0, I) the noise and A¹ the data chunk; the network regresses the velocity
u = A¹ − A⁰ at (A^τ, τ·time_scale, cond). Sampling integrates dA/dτ = v from τ = 0 to 1 with Euler steps.
Time laws: "beta" is pi0's law favouring the noisy end, τ = s·(1 − X), X ~ Beta(1.5, 1), s = 0.999;
"uniform" is τ ~ U(0, 1).
"""

from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

TIME_LAWS = ("beta", "uniform")
BETA_CUTOFF = 0.999
BETA_ALPHA = 1.5


class FlowMatching:
    def __init__(self, steps: int = 10, time_law: str = "beta", time_scale: float = 100.0):
        if time_law not in TIME_LAWS:
            raise ValueError(f"time_law must be one of {TIME_LAWS}")
        self.steps, self.time_law, self.time_scale = steps, time_law, time_scale

    def times(self, batch: int, generator: torch.Generator | None = None, device: torch.device | None = None,
              ) -> torch.Tensor:
        """(batch,) training times τ. Beta(1.5, 1) has CDF x^1.5, so X = U^(1/1.5) with U ~ U(0, 1)."""
        uniform = torch.rand(batch, generator=generator, device=device)
        if self.time_law == "uniform":
            return uniform
        return BETA_CUTOFF * (1 - uniform ** (1 / BETA_ALPHA))

    def loss(self, net: nn.Module, actions: torch.Tensor, cond: torch.Tensor,
             generator: torch.Generator | None = None) -> torch.Tensor:
        """actions (B, L, A) data chunks A¹, cond (B, C) → scalar velocity MSE."""
        tau = self.times(len(actions), generator, actions.device).to(actions.dtype)
        noise = torch.randn(actions.shape, generator=generator, device=actions.device, dtype=actions.dtype)
        t = tau[:, None, None]
        noisy = (1 - t) * noise + t * actions
        return F.mse_loss(net(noisy, tau * self.time_scale, cond), actions - noise)

    @torch.no_grad()
    def sample(self, net: nn.Module, cond: torch.Tensor, shape: tuple[int, int],
               generator: torch.Generator | None = None, noise: torch.Tensor | None = None) -> torch.Tensor:
        """cond (B, C), shape (L, A) → (B, L, A) chunks; each row depends only on its own noise and cond."""
        x = noise if noise is not None else torch.randn(
            (len(cond), *shape), generator=generator, device=cond.device, dtype=cond.dtype)
        dt = 1.0 / self.steps
        for i in range(self.steps):
            tau = torch.full((len(x),), i * dt * self.time_scale, device=x.device, dtype=x.dtype)
            x = x + dt * net(x, tau, cond)
        return x
