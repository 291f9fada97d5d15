"""`ChunkPolicy`, the base every learned method shares: normalisation, the action head, and `loss` /
`sample` over batches shaped as the input contract says (`tfs_cli.inputs`); and `mlp`."""

from __future__ import annotations

from dataclasses import replace

import torch
from torch import nn

from tfs_cli.errors import TfsError
from tfs_cli.inputs import ACTION_DIM, InputSpec
from tfs_cli.nets.flow import FlowMatching
from tfs_cli.nets.normalize import Normalizer
from tfs_cli.nets.poses import PoseProbe
from tfs_cli.nets.vision import VisionEncoder


def mlp(sizes: list[int]) -> nn.Sequential:
    layers: list[nn.Module] = []
    for i, (a, b) in enumerate(zip(sizes[:-1], sizes[1:], strict=True)):
        layers.append(nn.Linear(a, b))
        if i < len(sizes) - 2:
            layers.append(nn.Mish())
    return nn.Sequential(*layers)


class ChunkPolicy(nn.Module):
    """Base of the learned policies: subclasses set `spec`, `head` and `net` and define
    `condition(batch) -> (B, C)`; actions are normalised inside, so callers pass and get metres."""

    spec: InputSpec
    head: FlowMatching

    def __init__(self, stats: dict[str, list[float]]):
        super().__init__()
        self.normalizer = Normalizer(stats)
        self.pose_probe: PoseProbe | None = None

    def camera_encoder(self) -> VisionEncoder | None:
        """The camera encoder this policy trains (None when it reads cached features)."""
        return next((m for m in self.modules() if isinstance(m, VisionEncoder) and not m.frozen), None)

    def add_pose_probe(self, weight: float) -> None:
        """Train the camera encoder with the auxiliary pose objective (`nets.poses`) at `weight`."""
        encoder = self.camera_encoder()
        if encoder is None:
            raise TfsError("policy.vision.pose_weight trains a camera encoder's features, and this policy reads "
                           "cached ones (a frozen encoder or the true poses): set policy.vision.pose_weight=0")
        encoder.keep = True
        self.pose_probe = PoseProbe(encoder.out_dim, weight)
        self.spec = replace(self.spec, poses=True)

    def training_loss(self, batch: dict[str, torch.Tensor], generator: torch.Generator | None = None,
                      ) -> tuple[torch.Tensor, dict[str, float]]:
        """`loss`, plus the pose probe's weighted loss on the same forward's camera features when there is one."""
        loss, logs = self.loss(batch, generator)
        if self.pose_probe is None:
            return loss, logs
        encoder = self.camera_encoder()
        pose = self.pose_probe.loss(encoder.kept, batch["pose_targets"], batch["pose_present"])
        encoder.kept = None                      # the graph is freed with the step's
        loss = loss + self.pose_probe.weight * pose
        return loss, {**logs, "loss": loss.item(), "pose": pose.item()}

    def condition(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        raise NotImplementedError

    def fit_data(self, sampler) -> None:
        """Fit data-dependent buffers (e.g. a PCA basis) on the training `PolicySampler` before
        training; they are saved with the weights. Most methods have none."""

    def loss(self, batch: dict[str, torch.Tensor], generator: torch.Generator | None = None,
             ) -> tuple[torch.Tensor, dict[str, float]]:
        target = self.normalizer.action(batch["action"])
        loss = self.head.loss(self.net, target, self.condition(batch), generator)
        return loss, {"loss": loss.item()}

    def sample(self, batch: dict[str, torch.Tensor], noise: torch.Tensor | None = None,
               generator: torch.Generator | None = None) -> torch.Tensor:
        """(B, L, 7) actions in metres and radians; `noise` (B, L, 7) fixes the initial sample."""
        cond = self.condition(batch)
        scaled = self.head.sample(self.net, cond, (self.spec.actions, ACTION_DIM), generator=generator, noise=noise)
        return self.normalizer.unaction(scaled)
