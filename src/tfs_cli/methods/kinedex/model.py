"""KineDex baseline (Zhang et al. 2025): a tactile-aware visuomotor diffusion policy that predicts, with
the action chunk, the contact force it expects along the chunk; at run time a force loop
(`runtime.py`) closes the gap between that forecast and the measured force.

Condition y = MLP([vision features of the To current frames, MLP of the K-state proprio history, tactile
tokenizer of the current frame]); a DP temporal U-Net with DDPM training / DDIM sampling generates the
L-step chunk, and an auxiliary head regresses from y the normal force F_n = −F_z (N, the push of the
surface against the tool axis) at frames t … t+L−1, one per chunk step.
"""

from __future__ import annotations

import torch
from torch.nn import functional as F

from tfs_cli.inputs import ACTION_DIM, InputSpec, action_frame
from tfs_cli.nets.chunk import ChunkPolicy, mlp
from tfs_cli.nets.diffusion import Diffusion
from tfs_cli.nets.observation import ObservationEncoder
from tfs_cli.nets.unet import ConditionalUnet1D

FORCE_AXIS = 2          # the wrench channel along the tool axis (sensor z; pressing reads F_z < 0)


def frame_force(wrench: torch.Tensor) -> torch.Tensor:
    """(B, 4·T, 6) 120 Hz wrench → (B, T) F_z of each frame (N), the mean of its 4 samples."""
    return wrench[..., FORCE_AXIS].reshape(len(wrench), -1, 4).mean(-1)


class KineDex(ChunkPolicy):
    """cfg: the preset's `policy` section; base: `baselines.kinedex`; stats: the normaliser statistics;
    vision_key, vision_dim: the store key and width of a frozen encoder's cached features."""

    def __init__(self, cfg: dict, base: dict, stats: dict, vision_key: str = "", vision_dim: int = 0,
                 vision_weights: str | None = None):
        super().__init__(stats)
        horizon, cond = cfg["horizon"], cfg["cond_dim"]
        self.observe = ObservationEncoder(cfg, len(stats["state_mean"]), base, vision_key, vision_dim, vision_weights)
        unet = cfg["unet"]
        self.net = ConditionalUnet1D(ACTION_DIM, cond, unet["down_dims"], unet["kernel"], unet["step_embed"])
        self.head = Diffusion.from_config(base, "kinedex")
        self.force_head = mlp([cond, cfg["width"], horizon])
        self.force_weight = base["force_weight"]
        self.force_control = {k: base[k] for k in ("force_gain", "force_limit", "stiffness")}
        # the force labels: frame t from the wrench stream, frames t+1 … t+L−1 from future_wrench
        self.spec = InputSpec(**self.observe.spec_fields, actions=horizon, action_frame=action_frame(cfg), wrench=1,
                              future_wrench=horizon - 1)

    def condition(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        return self.observe(batch, self.normalizer)

    def force_scale(self) -> tuple[torch.Tensor, torch.Tensor]:
        """The training F_z mean and std (N) that normalise the force labels."""
        return self.normalizer.wrench_mean[FORCE_AXIS], self.normalizer.wrench_std[FORCE_AXIS].clamp_min(1e-6)

    def force_target(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        """(B, L) normalised F_z of frames t … t+L−1 (the demonstration's)."""
        wrench = torch.cat([batch["wrench"], batch["future_wrench"]], dim=1) if "future_wrench" in batch \
            else batch["wrench"]
        mean, std = self.force_scale()
        return (frame_force(wrench) - mean) / std

    def normal_force(self, cond: torch.Tensor) -> torch.Tensor:
        """(B, C) condition → (B, L) forecast normal force F_n = −F_z (N) at frames t … t+L−1."""
        mean, std = self.force_scale()
        return -(self.force_head(cond) * std + mean)

    def loss(self, batch: dict[str, torch.Tensor], generator: torch.Generator | None = None,
             ) -> tuple[torch.Tensor, dict[str, float]]:
        cond = self.condition(batch)
        action = self.head.loss(self.net, self.normalizer.action(batch["action"]), cond, generator)
        force = F.mse_loss(self.force_head(cond), self.force_target(batch))
        loss = action + self.force_weight * force
        return loss, {"loss": loss.item(), "action_loss": action.item(), "force_loss": force.item()}

    @torch.no_grad()
    def sample_with_force(self, batch: dict[str, torch.Tensor], noise: torch.Tensor | None = None,
                          generator: torch.Generator | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        """(B, L, 7) actions (m, rad) and (B, L) forecast normal force (N) at frames t … t+L−1."""
        cond = self.condition(batch)
        scaled = self.head.sample(self.net, cond, (self.spec.actions, ACTION_DIM), generator=generator, noise=noise)
        return self.normalizer.unaction(scaled), self.normal_force(cond)

    def sample(self, batch: dict[str, torch.Tensor], noise: torch.Tensor | None = None,
               generator: torch.Generator | None = None) -> torch.Tensor:
        return self.sample_with_force(batch, noise, generator)[0]
