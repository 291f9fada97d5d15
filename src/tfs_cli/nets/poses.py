"""The auxiliary pose objective of a trained camera encoder (`policy.vision.pose_weight`): an MLP head reads the
encoder's features of the current frame and regresses every task object's pose in the TCP's frame (the labels
`tfs_cli.train.features.pose_targets` makes from the simulator's poses, training only). Its masked, standardised
MSE is added to the policy's loss, so the features the policy learns from also have to say where the objects
are. The head and its statistics are saved with the policy and never run when it acts."""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from tfs_cli.inputs import POSE_CHANNELS, POSE_OBJECTS, position_error_mm

HIDDEN = 256


class PoseProbe(nn.Module):
    """(B·T, features) of an encoder → the weighted loss of its pose regression. `weight` multiplies the loss;
    the buffers hold the labels' per-channel mean and std and which channels are learnt (those that vary)."""

    def __init__(self, features: int, weight: float):
        super().__init__()
        width = POSE_CHANNELS * POSE_OBJECTS
        self.weight = weight
        self.head = nn.Sequential(nn.Linear(features, HIDDEN), nn.Mish(), nn.Linear(HIDDEN, width))
        self.register_buffer("mean", torch.zeros(width))
        self.register_buffer("std", torch.ones(width))
        self.register_buffer("learnt", torch.ones(width))

    def fit(self, mean: np.ndarray, std: np.ndarray, learnt: np.ndarray) -> None:
        """Set the label statistics (`tfs_cli.train.features.label_statistics` of the training frames)."""
        for name, value in (("mean", mean), ("std", std), ("learnt", learnt)):
            getattr(self, name).copy_(torch.as_tensor(np.asarray(value, np.float32)))

    def loss(self, features: torch.Tensor, targets: torch.Tensor, present: torch.Tensor) -> torch.Tensor:
        """features (B·T, F) of B samples' T frames, the last of each the current one; targets and present
        (B, 9·POSE_OBJECTS) → the unweighted MSE over the present, learnt channels of standardised targets."""
        current = features.reshape(len(targets), -1, features.shape[-1])[:, -1]
        mask = present.float() * self.learnt
        error = (self.head(current) - (targets.float() - self.mean) / self.std).square() * mask
        return error.sum() / mask.sum().clamp(min=1)

    @torch.no_grad()
    def position_error_mm(self, features: torch.Tensor, targets: torch.Tensor, present: torch.Tensor) -> float:
        """Mean distance (mm) between predicted and true positions of the present objects (learnt channels)."""
        current = features.reshape(len(targets), -1, features.shape[-1])[:, -1]
        guess = self.head(current) * self.std + self.mean
        counted = present.float() * self.learnt
        return position_error_mm(guess.cpu().numpy(), targets.float().cpu().numpy(), counted.cpu().numpy())
