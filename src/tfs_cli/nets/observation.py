"""The observation side KineDex's and RDP's policies share: vision, proprio and (optionally) tactile
features of the current frames, fused into one condition vector."""

from __future__ import annotations

import torch
from torch import nn

from tfs_cli.nets.chunk import mlp
from tfs_cli.nets.tactile import TactileTokenizer
from tfs_cli.nets.vision import make_vision_encoder


class ObservationEncoder(nn.Module):
    """batch → (B, cond_dim): the vision encoder on the To RGB frames (or the cached features of a frozen
    one), an MLP of the normalised K-state history and, with `tactile` (a preset section with the tactile_*
    sizes), a tactile tokenizer on the current frame, concatenated and mapped by an MLP. cfg: the preset's `policy`
    section."""

    def __init__(self, cfg: dict, state_dim: int, tactile: dict | None = None, vision_key: str = "",
                 vision_dim: int = 0, vision_weights: str | None = None):
        super().__init__()
        width, self.frames, self.vision_key = cfg["width"], cfg["obs_steps"], vision_key
        self.vision = make_vision_encoder(cfg["vision"], vision_weights) if not vision_key else None
        image_dim = self.vision.out_dim if self.vision is not None else vision_dim
        self.state_mlp = mlp([cfg["state_history"] * state_dim, width, width])
        self.tactile = TactileTokenizer.from_section(tactile, width, cfg["heads"]) if tactile else None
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
