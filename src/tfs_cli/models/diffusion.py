"""DDPM training and DDIM sampling, the Diffusion-Policy baselines' action head (diffusers schedulers).

Training: squared-cosine DDPM schedule over `train_steps`, epsilon prediction, MSE. Sampling: DDIM with the
same betas in `inference_steps` steps, eta 0 (deterministic given the initial noise), "trailing" spacing so that
the first step starts from the pure-noise end (t = train_steps − 1) rather than mid-schedule. The schedulers'
step() takes one scalar timestep for the whole batch and acts elementwise, so rows do not interact.
"""

from __future__ import annotations

import torch
from diffusers import DDIMScheduler, DDPMScheduler
from torch import nn
from torch.nn import functional as F


class Diffusion:
    def __init__(self, train_steps: int = 100, inference_steps: int = 8, clip_sample: bool = True):
        schedule = {"num_train_timesteps": train_steps, "beta_schedule": "squaredcos_cap_v2",
                    "prediction_type": "epsilon", "clip_sample": clip_sample}
        self.train_scheduler = DDPMScheduler(**schedule)
        self.sample_scheduler = DDIMScheduler(**schedule, timestep_spacing="trailing")
        self.sample_scheduler.set_timesteps(inference_steps)
        self.train_steps = train_steps

    def corrupt(self, actions: torch.Tensor, generator: torch.Generator | None = None,
                ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """actions (B, L, A) → (noisy x_t (B, L, A), timesteps t (B,) long, epsilon (B, L, A))."""
        timesteps = torch.randint(0, self.train_steps, (len(actions),), generator=generator, device=actions.device)
        epsilon = torch.randn(actions.shape, generator=generator, device=actions.device, dtype=actions.dtype)
        return self.train_scheduler.add_noise(actions, epsilon, timesteps), timesteps, epsilon

    def loss(self, net: nn.Module, actions: torch.Tensor, cond: torch.Tensor,
             generator: torch.Generator | None = None) -> torch.Tensor:
        """actions (B, L, A), cond (B, C) → scalar epsilon MSE."""
        noisy, timesteps, epsilon = self.corrupt(actions, generator)
        return F.mse_loss(net(noisy, timesteps.to(actions.dtype), cond), epsilon)

    @torch.no_grad()
    def sample(self, net: nn.Module, cond: torch.Tensor, shape: tuple[int, int],
               generator: torch.Generator | None = None, noise: torch.Tensor | None = None) -> torch.Tensor:
        """cond (B, C), shape (L, A) → (B, L, A) chunks; each row depends only on its own noise and cond."""
        x = noise if noise is not None else torch.randn(
            (len(cond), *shape), generator=generator, device=cond.device, dtype=cond.dtype)
        for t in self.sample_scheduler.timesteps.tolist():
            epsilon = net(x, torch.full((len(x),), float(t), device=x.device, dtype=x.dtype), cond)
            x = self.sample_scheduler.step(epsilon, t, x).prev_sample
        return x
