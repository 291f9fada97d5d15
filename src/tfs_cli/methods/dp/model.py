"""Diffusion Policy (Chi et al. 2023), one of the paper's baselines; DP+Tactile+Force and FoAR extend it.

DP's observation is the wrist image of each of the To = obs_steps frames (the preset's vision
encoder, trained with the policy on raw images, or the cached features of a frozen one) and the
normalised K-state proprio history. The concatenated features go through the same two-layer
condition encoder as TacForeSight's (to cond_dim, so every method's U-Net has the same size); the
FiLM temporal U-Net predicts the DDPM noise or the clean chunk (`baselines.dp.prediction`) and DDIM
samples the chunk (`baselines.dp` in the preset: steps, target and encoder sizes).
"""

from __future__ import annotations

import torch

from tfs_cli.inputs import ACTION_DIM, InputSpec, action_frame
from tfs_cli.nets.chunk import ChunkPolicy, mlp
from tfs_cli.nets.diffusion import Diffusion
from tfs_cli.nets.unet import ConditionalUnet1D
from tfs_cli.nets.vision import make_vision_encoder


class DiffusionPolicy(ChunkPolicy):
    """cfg: the preset's `policy` section; dp: its `baselines.dp`; stats: normaliser statistics;
    vision_key, vision_dim: store key and width of a frozen encoder's cached features ("" = train
    the preset's encoder); extra: width of the features a subclass appends in `features`."""

    def __init__(self, cfg: dict, dp: dict, stats: dict, vision_key: str = "", vision_dim: int = 0,
                 vision_weights: str | None = None, extra: int = 0):
        super().__init__(stats)
        self.vision = make_vision_encoder(cfg["vision"], vision_weights) if not vision_key else None
        self.image_dim = self.vision.out_dim if self.vision is not None else vision_dim
        frames, state = cfg["obs_steps"], cfg["state_history"]
        width = frames * self.image_dim + state * len(stats["state_mean"]) + extra
        self.encoder = mlp([width, cfg["cond_dim"], cfg["cond_dim"]])
        unet = cfg["unet"]
        self.net = ConditionalUnet1D(ACTION_DIM, cfg["cond_dim"], unet["down_dims"], unet["kernel"], unet["step_embed"])
        self.head = Diffusion.from_config(dp, "dp")
        self.spec = InputSpec(state=state, actions=cfg["horizon"], action_frame=action_frame(cfg),
                              rgb=frames if self.vision is not None else 0, vision=vision_key,
                              vision_frames=frames if vision_key else 0)

    def image_features(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        """(B, To, image_dim): the encoder on every observed frame, or the cached features."""
        if self.vision is None:
            return batch["vision"].float()
        rgb = batch["rgb"]
        return self.vision(rgb.flatten(0, 1)).reshape(len(rgb), rgb.shape[1], -1)

    def features(self, batch: dict[str, torch.Tensor]) -> list[torch.Tensor]:
        """The observation features, each (B, ·): images over To frames, then the proprio history."""
        return [self.image_features(batch).flatten(1), self.normalizer.state(batch["state"]).flatten(1)]

    def condition(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        return self.encoder(torch.cat(self.features(batch), dim=-1))
