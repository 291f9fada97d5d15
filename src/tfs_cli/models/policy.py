"""The predictive tactile-conditioned policy (TacForeSight, §III-B) and its Table III ablations.

h_img from the vision encoder on the current RGB (or its cached frozen features); h_s = MLP of
the K-state proprio history; h_tac = tactile interaction of the current latents z_{t−H+1:t} with
the world model's forecast ẑ; h_vt = gated fusion of h_img and h_tac; y = condition encoder of
[h_vt, h_s]; a conditional flow-matching temporal U-Net generates the L-step action chunk.

`ChunkPolicy` is the base every learned method shares: normalisation, the action head, and
`loss` / `sample` over batches shaped as in `tfs_cli.policies.inputs`.
"""

from __future__ import annotations

import torch
from torch import nn

from tfs_cli.models.flow import FlowMatching
from tfs_cli.models.force import ForceEncoder
from tfs_cli.models.fusion import ChannelGate, TactileInteraction
from tfs_cli.models.normalize import Normalizer
from tfs_cli.models.tactile import TactileTokenizer
from tfs_cli.models.unet import ConditionalUnet1D
from tfs_cli.models.vision import make_vision_encoder
from tfs_cli.policies.inputs import InputSpec, action_frame

ACTION_DIM = 7
# variant → (tactile interaction mode, adaptive gate, reads the world model)
VARIANTS = {
    "tacforesight": ("cross", True, True),
    "no_force_condition": ("cross", True, True),     # same network; the world model was trained without wrench
    "no_predicted_tactile": ("self", True, True),
    "no_cross_attention": ("concat", True, True),
    "no_adaptive_gate": ("cross", False, True),
    "parallel_fusion": (None, False, False),
}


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


class TacForeSight(ChunkPolicy):
    """cfg: the preset's `policy` section; stats: the normaliser statistics; latent_dim, latents,
    wm_horizon: the world model's width D, the store key of its cached latents and its H;
    vision_key, vision_dim: the store key and width of a frozen encoder's cached features (the
    encoder then lives in the runtime, not in the model)."""

    def __init__(self, cfg: dict, stats: dict, variant: str = "tacforesight", latent_dim: int = 0,
                 latents: str = "", wm_horizon: int = 0, vision_key: str = "", vision_dim: int = 0,
                 vision_weights: str | None = None):
        super().__init__(stats)
        if variant not in VARIANTS:
            raise ValueError(f"unknown variant {variant!r}")
        mode, adaptive, uses_wm = VARIANTS[variant]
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
            self.tactile = TactileTokenizer(width, 8, 2, 1, cfg["heads"])
            self.force = ForceEncoder(width, width, [1, 2, 4, 8], scale=(1.0, 1.0))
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
