"""FoAR (He et al. 2025), the force-aware reactive baseline, with the paper's 2-D RGB encoder in
place of FoAR's point-cloud one.

h_img = the vision encoder on the To observed frames (as in DP); h_f = MLP of the flattened,
normalised wrench of the last H frames (4·H samples × 6). A future-contact predictor
φ = sigmoid(MLP([h_img of the current frame, h_f])) is trained with BCE on the label "a wrench
sample of frames t+1 … t+F exceeds the force or the torque threshold". The force feature enters
the DP condition as φ·h_f + (1 − φ)·h*, h* a learned neutral embedding; φ is detached there, so
the BCE alone trains the predictor and φ stays a contact probability. The run-time reactive rule
lives in `runtime.py`.
"""

from __future__ import annotations

from dataclasses import replace

import torch
from torch import nn
from torch.nn import functional as F

from tfs_cli.methods.dp.model import DiffusionPolicy
from tfs_cli.nets.chunk import mlp


def in_contact(wrench: torch.Tensor, force_threshold: float, torque_threshold: float) -> torch.Tensor:
    """wrench (B, S, 6) N and N·m → (B,) bool: some sample has |F| > force_threshold or |τ| > torque_threshold."""
    force, torque = wrench[..., :3].norm(dim=-1), wrench[..., 3:].norm(dim=-1)
    return ((force > force_threshold) | (torque > torque_threshold)).any(dim=-1)


class ContactGate(nn.Module):
    """h_f (B, W), φ (B,) in [0, 1] → φ·h_f + (1 − φ)·h*, h* (W,) learned."""

    def __init__(self, width: int):
        super().__init__()
        self.neutral = nn.Parameter(torch.randn(width) * 0.02)

    def forward(self, h_f: torch.Tensor, phi: torch.Tensor) -> torch.Tensor:
        phi = phi[:, None]
        return phi * h_f + (1 - phi) * self.neutral


class FoAR(DiffusionPolicy):
    """cfg, dp, stats, vision: as `DiffusionPolicy`; foar: the preset's `baselines.foar`;
    wrench_frames: H, frames of wrench history. `last_contact` holds φ (B,) of the last condition."""

    def __init__(self, cfg: dict, dp: dict, foar: dict, stats: dict, wrench_frames: int, **vision):
        width = cfg["width"]
        super().__init__(cfg, dp, stats, extra=width, **vision)
        self.wrench_mlp = mlp([4 * wrench_frames * 6, width, width])
        self.predictor = mlp([self.image_dim + width, width, 1])
        self.gate = ContactGate(width)
        self.force_threshold, self.torque_threshold = foar["force_threshold"], foar["torque_threshold"]
        self.bce_weight, self.shift = foar["bce_weight"], foar["shift"]
        self.spec = replace(self.spec, wrench=wrench_frames, future_wrench=foar["future_frames"])
        self.last_contact: torch.Tensor | None = None

    def encode(self, batch: dict[str, torch.Tensor]) -> tuple[list[torch.Tensor], torch.Tensor]:
        """(the features, the contact logit (B,))."""
        h_img = self.image_features(batch)
        h_f = self.wrench_mlp(self.normalizer.wrench(batch["wrench"]).flatten(1))
        logit = self.predictor(torch.cat([h_img[:, -1], h_f], dim=-1))[:, 0]
        phi = torch.sigmoid(logit)
        self.last_contact = phi.detach()
        state = self.normalizer.state(batch["state"]).flatten(1)
        return [h_img.flatten(1), state, self.gate(h_f, phi.detach())], logit

    def features(self, batch: dict[str, torch.Tensor]) -> list[torch.Tensor]:
        return self.encode(batch)[0]

    def contact(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        """φ (B,): the predicted probability of contact within the next F frames."""
        return self.encode(batch)[1].sigmoid()

    def labels(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        """(B,) float: 1 when the future window's wrench shows contact."""
        return in_contact(batch["future_wrench"], self.force_threshold, self.torque_threshold).float()

    def loss(self, batch: dict[str, torch.Tensor], generator: torch.Generator | None = None,
             ) -> tuple[torch.Tensor, dict[str, float]]:
        features, logit = self.encode(batch)
        target = self.normalizer.action(batch["action"])
        diffusion = self.head.loss(self.net, target, self.encoder(torch.cat(features, dim=-1)), generator)
        labels = self.labels(batch)
        bce = F.binary_cross_entropy_with_logits(logit, labels)
        loss = diffusion + self.bce_weight * bce
        accuracy = ((logit > 0).float() == labels).float().mean()
        return loss, {"loss": loss.item(), "diffusion": diffusion.item(), "bce": bce.item(),
                      "contact_accuracy": accuracy.item()}
