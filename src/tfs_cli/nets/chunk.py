"""`ChunkPolicy`, the base every learned method shares: normalisation, the action head, and `loss` /
`sample` over batches shaped as the input contract says (`tfs_cli.inputs`); and `mlp`."""

from __future__ import annotations

import torch
from torch import nn

from tfs_cli.inputs import ACTION_DIM, InputSpec
from tfs_cli.nets.flow import FlowMatching
from tfs_cli.nets.normalize import Normalizer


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
