"""DDPM training and DDIM sampling, the Diffusion-Policy baselines' action head (diffusers schedulers).

Training: squared-cosine DDPM schedule over `train_steps`, MSE on the network's prediction of the noise
(`epsilon`, Diffusion Policy's default) or of the clean chunk (`sample`, its other option). Sampling: DDIM with the
same betas in `inference_steps` steps, eta 0 (deterministic given the initial noise), "trailing" spacing so that
the first step starts from the pure-noise end (t = train_steps − 1) rather than mid-schedule. The schedulers'
step() takes one scalar timestep for the whole batch and acts elementwise, so rows do not interact.
"""

from __future__ import annotations

import torch
from diffusers import DDIMScheduler, DDPMScheduler
from torch import nn
from torch.nn import functional as F

from tfs_cli.errors import TfsError

PREDICTIONS = ("epsilon", "sample")


class Diffusion:
    def __init__(self, train_steps: int = 100, inference_steps: int = 8, clip_sample: bool = True,
                 prediction: str = "epsilon"):
        schedule = {"num_train_timesteps": train_steps, "beta_schedule": "squaredcos_cap_v2",
                    "prediction_type": prediction, "clip_sample": clip_sample}
        self.train_scheduler = DDPMScheduler(**schedule)
        self.sample_scheduler = DDIMScheduler(**schedule, timestep_spacing="trailing")
        self.sample_scheduler.set_timesteps(inference_steps)
        self.train_steps, self.prediction = train_steps, prediction

    @classmethod
    def from_config(cls, section: dict, name: str) -> Diffusion:
        """The head of a `baselines.<name>` preset section: train_steps, inference_steps and
        prediction (a run recorded before that key existed used epsilon)."""
        prediction = section.get("prediction", "epsilon")
        if prediction not in PREDICTIONS:
            raise TfsError(f"baselines.{name}.prediction must be one of {', '.join(PREDICTIONS)}, not {prediction!r}: "
                           f"fix the preset or --set baselines.{name}.prediction=sample")
        return cls(section["train_steps"], section["inference_steps"], prediction=prediction)

    def corrupt(self, actions: torch.Tensor, generator: torch.Generator | None = None,
                ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """actions (B, L, A) → (noisy x_t (B, L, A), timesteps t (B,) long, epsilon (B, L, A))."""
        timesteps = torch.randint(0, self.train_steps, (len(actions),), generator=generator, device=actions.device)
        epsilon = torch.randn(actions.shape, generator=generator, device=actions.device, dtype=actions.dtype)
        return self.train_scheduler.add_noise(actions, epsilon, timesteps), timesteps, epsilon

    def loss(self, net: nn.Module, actions: torch.Tensor, cond: torch.Tensor,
             generator: torch.Generator | None = None) -> torch.Tensor:
        """actions (B, L, A), cond (B, C) → scalar MSE of the predicted noise or clean chunk."""
        noisy, timesteps, epsilon = self.corrupt(actions, generator)
        target = epsilon if self.prediction == "epsilon" else actions
        return F.mse_loss(net(noisy, timesteps.to(actions.dtype), cond), target)

    @torch.no_grad()
    def sample(self, net: nn.Module, cond: torch.Tensor, shape: tuple[int, int],
               generator: torch.Generator | None = None, noise: torch.Tensor | None = None) -> torch.Tensor:
        """cond (B, C), shape (L, A) → (B, L, A) chunks; each row depends only on its own noise and cond."""
        x = noise if noise is not None else torch.randn(
            (len(cond), *shape), generator=generator, device=cond.device, dtype=cond.dtype)
        for t in self.sample_scheduler.timesteps.tolist():
            predicted = net(x, torch.full((len(x),), float(t), device=x.device, dtype=x.dtype), cond)
            x = self.sample_scheduler.step(predicted, t, x).prev_sample
        return x
