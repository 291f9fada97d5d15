"""The privileged upper bound (a reference row, never a Table I method): DP+Tactile+Force whose camera is
replaced by the task objects' true poses, read from the simulator. Beside DP+Tactile+Force's score it
tells perception from control: a policy that knows where everything is, feels what DP+Tactile+Force
feels, and still fails is limited by its action learning, not by what its camera shows.

Its observation is the cached poses of the current frame (`tfs_cli.inputs.POSES_KEY`, cached by `tfs_cli.train.features`: per object
slot a position in m and a quaternion wxyz, unused slots zero), each position taken relative to the TCP,
standardised by statistics fitted on the training windows, then DP+Tactile+Force's proprio history,
tactile field and wrench history."""

from __future__ import annotations

import numpy as np
import torch

from tfs_cli.inputs import POSE_OBJECTS, POSES_KEY
from tfs_cli.methods.dp_tf.model import TactileForceDP

POSE_DIM = 7 * POSE_OBJECTS


class PrivilegedDP(TactileForceDP):
    """DP+Tactile+Force on (B, To, 7·objects) true object poses instead of images (`batch["vision"]`)."""

    def __init__(self, cfg: dict, dp: dict, stats: dict, wrench_frames: int):
        super().__init__(cfg, dp, stats, wrench_frames, vision_key=POSES_KEY, vision_dim=POSE_DIM)
        self.register_buffer("pose_mean", torch.zeros(POSE_DIM))
        self.register_buffer("pose_std", torch.ones(POSE_DIM))

    def relative_poses(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        """(B, To, 7·objects): each present object's position minus the current TCP position (m), its quaternion."""
        poses = batch["vision"].float().unflatten(-1, (POSE_OBJECTS, 7))
        present = (poses[..., 3:].abs().sum(-1, keepdim=True) > 0).float()
        tcp = batch["state"][:, -1, None, None, :3].float()
        return torch.cat([poses[..., :3] - present * tcp, poses[..., 3:]], dim=-1).flatten(-2)

    @torch.no_grad()
    def fit_data(self, sampler) -> None:
        """Per-channel mean and std of the relative poses over (at most 8192 evenly spaced) training frames of
        the sampler's first block; an unused slot's std is 1."""
        picked = np.arange(0, sampler.frames, max(1, sampler.frames // 8192))
        rows = self.relative_poses(sampler.rows_batch(picked)).flatten(0, 1)
        self.pose_mean.copy_(rows.mean(0))
        std = rows.std(0)
        self.pose_std.copy_(torch.where(std > 1e-6, std, torch.ones_like(std)))

    def image_features(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        return (self.relative_poses(batch) - self.pose_mean) / self.pose_std
