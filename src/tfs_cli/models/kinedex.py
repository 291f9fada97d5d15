"""KineDex baseline (Zhang et al. 2025): a tactile-aware visuomotor diffusion policy that predicts, with
the action chunk, the contact force it expects along the chunk; at run time a force loop
(`tfs_cli.policies.kinedex`) closes the gap between that forecast and the measured force.

Condition y = MLP([vision features of the To current frames, MLP of the K-state proprio history, tactile
tokenizer of the current frame]); a DP temporal U-Net with DDPM training / DDIM sampling generates the
L-step chunk, and an auxiliary head regresses from y the normal force F_n = −F_z (N, the push of the
surface against the tool axis) at frames t … t+L−1, one per chunk step.

`ObservationEncoder` is the observation side RDP's slow policy shares.
"""

from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

from tfs_cli.models.diffusion import Diffusion
from tfs_cli.models.policy import ACTION_DIM, ChunkPolicy, mlp
from tfs_cli.models.tactile import TactileTokenizer
from tfs_cli.models.unet import ConditionalUnet1D
from tfs_cli.models.vision import make_vision_encoder
from tfs_cli.policies.inputs import InputSpec, action_frame

FORCE_AXIS = 2          # the wrench channel along the tool axis (sensor z; pressing reads F_z < 0)


class ObservationEncoder(nn.Module):
    """batch → (B, cond_dim): the vision encoder on the To RGB frames (or the cached features of a frozen
    one), an MLP of the normalised K-state history and, with `tactile` = (channels, levels, layers), a
    tactile tokenizer on the current frame, concatenated and mapped by an MLP. cfg: the preset's `policy`
    section."""

    def __init__(self, cfg: dict, state_dim: int, tactile: tuple[int, int, int] | None = None, vision_key: str = "",
                 vision_dim: int = 0, vision_weights: str | None = None):
        super().__init__()
        width, self.frames, self.vision_key = cfg["width"], cfg["obs_steps"], vision_key
        self.vision = make_vision_encoder(cfg["vision"], vision_weights) if not vision_key else None
        image_dim = self.vision.out_dim if self.vision is not None else vision_dim
        self.state_mlp = mlp([cfg["state_history"] * state_dim, width, width])
        self.tactile = TactileTokenizer(width, *tactile, cfg["heads"]) if tactile else None
        fused = self.frames * image_dim + width * (2 if tactile else 1)
        self.encoder = mlp([fused, cfg["cond_dim"], cfg["cond_dim"]])
        self.spec_fields = {"state": cfg["state_history"], "rgb": self.frames if self.vision is not None else 0,
                            "vision": vision_key, "vision_frames": self.frames if vision_key else 0,
                            "tactile": 1 if tactile else 0}

    def forward(self, batch: dict[str, torch.Tensor], normalizer) -> torch.Tensor:
        if self.vision is not None:
            rgb = batch["rgb"]
            image = self.vision(rgb.flatten(0, 1)).reshape(len(rgb), -1)
        else:
            image = batch["vision"].float().flatten(1)
        parts = [image, self.state_mlp(normalizer.state(batch["state"]).flatten(1))]
        if self.tactile is not None:
            parts.append(self.tactile(batch["tactile"][:, -1]))
        return self.encoder(torch.cat(parts, dim=-1))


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
        tactile = (base["tactile_channels"], base["tactile_levels"], base["tactile_layers"])
        self.observe = ObservationEncoder(cfg, len(stats["state_mean"]), tactile, vision_key, vision_dim, vision_weights)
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
