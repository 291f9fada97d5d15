"""The predictive tactile-conditioned policy (TacForeSight, §III-B) and its Table III ablations.

h_img from the vision encoder on the current RGB (or its cached frozen features); h_s = MLP of
the K-state proprio history; h_tac = tactile interaction of the current latents z_{t−H+1:t} with
the world model's forecast ẑ; h_vt = gated fusion of h_img and h_tac; y = condition encoder of
[h_vt, h_s]; a conditional flow-matching temporal U-Net generates the L-step action chunk.
"""

from __future__ import annotations

import torch
from torch import nn

from tfs_cli.inputs import ACTION_DIM, InputSpec, action_frame
from tfs_cli.nets.chunk import ChunkPolicy, mlp
from tfs_cli.nets.flow import FlowMatching
from tfs_cli.nets.force import ForceEncoder
from tfs_cli.nets.fusion import ChannelGate, TactileInteraction
from tfs_cli.nets.tactile import TactileTokenizer
from tfs_cli.nets.unet import ConditionalUnet1D
from tfs_cli.nets.vision import make_vision_encoder
from tfs_cli.vocabulary import OURS, WRENCH

# variant → (tactile interaction mode, adaptive gate, the condition of the world model it reads, "" for none)
VARIANTS = {
    OURS: ("cross", True, WRENCH),
    "no_force_condition": ("cross", True, "none"),     # same network; the world model was trained without wrench
    "no_predicted_tactile": ("self", True, WRENCH),
    "no_cross_attention": ("concat", True, WRENCH),
    "no_adaptive_gate": ("cross", False, WRENCH),
    "parallel_fusion": (None, False, ""),
}


class TacForeSight(ChunkPolicy):
    """cfg: the preset's `policy` section; encoders: the sizes of the tactile and wrench encoders
    `parallel_fusion` reads the raw streams with (`baselines.dp`, DP+Tactile+Force's); stats: the
    normaliser statistics; latent_dim, latents, wm_horizon: the world model's width D, the store key
    of its cached latents and its H; vision_key, vision_dim: the store key and width of a frozen
    encoder's cached features (the encoder then lives in the runtime, not in the model)."""

    def __init__(self, cfg: dict, encoders: dict, stats: dict, variant: str = OURS, latent_dim: int = 0,
                 latents: str = "", wm_horizon: int = 0, vision_key: str = "", vision_dim: int = 0,
                 vision_weights: str | None = None):
        super().__init__(stats)
        if variant not in VARIANTS:
            raise ValueError(f"unknown variant {variant!r}")
        mode, adaptive, condition = VARIANTS[variant]
        uses_wm = bool(condition)
        self.variant, width = variant, cfg["width"]
        state_dim = len(stats["state_mean"])
        vision = make_vision_encoder(cfg["vision"], vision_weights) if not vision_key else None
        self.vision = vision
        image_dim = vision.out_dim if vision is not None else vision_dim
        self.state_mlp = mlp([cfg["state_history"] * state_dim, width, width])
        if uses_wm:
            self.interaction = TactileInteraction(latent_dim, width, cfg["heads"], wm_horizon, mode)
            self.gate = ChannelGate(image_dim, width, width, adaptive)
            fused = 2 * width
        else:
            self.tactile = TactileTokenizer.from_section(encoders, width, cfg["heads"])
            self.force = ForceEncoder.from_section(encoders, width)
            self.image = nn.Linear(image_dim, width)
            fused = 4 * width
        self.encoder = mlp([fused, cfg["cond_dim"], cfg["cond_dim"]])
        unet = cfg["unet"]
        self.net = ConditionalUnet1D(ACTION_DIM, cfg["cond_dim"], unet["down_dims"], unet["kernel"], unet["step_embed"])
        self.head = FlowMatching(cfg["flow_steps"], cfg["time_law"])
        frames = cfg["obs_steps"]
        self.spec = InputSpec(
            state=cfg["state_history"], actions=cfg["horizon"], action_frame=action_frame(cfg),
            rgb=frames if vision is not None else 0, vision=vision_key, vision_frames=frames if vision_key else 0,
            latents=latents if uses_wm else "", horizon=wm_horizon if uses_wm else 0,
            tactile=0 if uses_wm else 1, wrench=0 if uses_wm else wm_horizon)
        self.last_gate: torch.Tensor | None = None

    def image_features(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        if self.vision is not None:
            return self.vision(batch["rgb"][:, -1])
        return batch["vision"][:, -1].float()

    def condition(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        h_img = self.image_features(batch)
        h_s = self.state_mlp(self.normalizer.state(batch["state"]).flatten(1))
        if self.variant == "parallel_fusion":
            h_tactile = self.tactile(batch["tactile"][:, -1])
            h_force = self.force(self.normalizer.wrench(batch["wrench"]), causal_windows=True)[:, -1]
            return self.encoder(torch.cat([self.image(h_img), h_tactile, h_force, h_s], dim=-1))
        h_tac = self.interaction(batch["z"].float(), batch.get("zhat"))
        h_vt, alpha = self.gate(h_img, h_tac)
        self.last_gate = alpha.detach() if alpha is not None else None
        return self.encoder(torch.cat([h_vt, h_s], dim=-1))
