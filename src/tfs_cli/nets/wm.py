"""TacForceWM: tactile tokenizer → z_t; condition encoder → c_t; AdaLN-Zero predictor → ẑ.

Conditions (the paper's ablation): `wrench` (the force encoder over the chunk's 120 Hz wrench),
`state` (a linear map of the proprioceptive state), `rgb` (a small CNN on the wrist image), and
`none` (a learned constant). Loss = MSE(ẑ, z⁺) + λ_dyn·MSE(Δẑ, Δz⁺) + λ_sig·SIGReg(z), with z⁺ the
latents Δ frames ahead, Δ the first difference along the chunk; no stop-gradient, no EMA target
(SIGReg keeps the latents from collapsing).

A model may take its tokenizer from another run, frozen (`freeze_tokenizer`): it then trains on the
latents z that tokenizer wrote (batch["z"]), and its loss has no SIGReg term (nothing it trains
shapes z). The Table II conditions share the wrench model's tokenizer this way on the `cpu`
preset, so their forecasts are scored in one latent space (docs/models.md).
"""

from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

from tfs_cli.nets.force import ForceEncoder
from tfs_cli.nets.predictor import LatentPredictor
from tfs_cli.nets.sigreg import sigreg
from tfs_cli.nets.tactile import TactileTokenizer
from tfs_cli.vocabulary import STREAMED_CONDITIONS, WM_CONDITIONS


class ImageCondition(nn.Module):
    """(B, T, H, W, 3) uint8 → (B, T, dim): a small strided CNN with global pooling."""

    def __init__(self, dim: int):
        super().__init__()
        self.net = nn.Sequential(nn.Conv2d(3, 32, 5, stride=2, padding=2), nn.GELU(),
                                 nn.Conv2d(32, 64, 3, stride=2, padding=1), nn.GELU(),
                                 nn.Conv2d(64, 64, 3, stride=2, padding=1), nn.GELU(),
                                 nn.AdaptiveAvgPool2d(1), nn.Flatten(), nn.Linear(64, dim))

    def forward(self, rgb: torch.Tensor) -> torch.Tensor:
        lead = rgb.shape[:2]
        x = rgb.reshape(-1, *rgb.shape[2:]).permute(0, 3, 1, 2).float() / 255.0
        return self.net(x).reshape(*lead, -1)


class TacForceWM(nn.Module):
    def __init__(self, cfg: dict, condition: str = "wrench", state_dim: int = 17):
        super().__init__()
        if condition not in WM_CONDITIONS:
            raise ValueError(f"condition must be one of {tuple(WM_CONDITIONS)}")
        dim, self.horizon, self.offset, self.condition = cfg["dim"], cfg["horizon"], cfg["offset"], condition
        tok, force, pred = cfg["tokenizer"], cfg["force"], cfg["predictor"]
        self.tokenizer = TactileTokenizer(dim, tok["channels"], tok["levels"], tok["layers"], tok["heads"])
        if condition == "wrench":
            self.encoder = ForceEncoder(dim, force["channels"], force["dilations"])
        elif condition == "state":
            self.encoder = nn.Sequential(nn.Linear(state_dim, dim), nn.GELU(), nn.Linear(dim, dim))
        elif condition == "rgb":
            self.encoder = ImageCondition(dim)
        else:
            self.constant = nn.Parameter(torch.zeros(1, 1, dim))
        self.predictor = LatentPredictor(dim, pred["layers"], pred["heads"], self.horizon)

    def freeze_tokenizer(self, tokenizer: TactileTokenizer) -> None:
        """Take `tokenizer`'s weights (another run's, of the same sizes) and stop training them."""
        self.tokenizer.load_state_dict(tokenizer.state_dict())
        self.tokenizer.requires_grad_(False)

    @property
    def tokenizer_frozen(self) -> bool:
        return not any(p.requires_grad for p in self.tokenizer.parameters())

    def encode_condition(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        """(B, H, dim) conditions for the chunk's frames."""
        h = self.horizon
        if self.condition == "wrench":
            return self.encoder(batch["wrench"][:, : 4 * h])
        if self.condition == "state":
            return self.encoder(batch["state"][:, :h])
        if self.condition == "rgb":
            return self.encoder(batch["rgb"][:, :h])
        return self.constant.expand(len(batch["z"] if "z" in batch else batch["tactile"]), h, -1)

    def chunk_forecast(self, chunk: torch.Tensor, wrench: torch.Tensor | None = None) -> torch.Tensor:
        """ẑ (B, H, D) at run time: the forecast from the last H latents `chunk` (B, H, D) and, for the
        wrench condition, their causal wrench windows (B, 4H, 6) (`tfs_cli.inputs.causal_wrench`, frame
        after frame); the none condition reads the chunk alone."""
        if self.condition == "wrench":
            condition = self.encoder(wrench, causal_windows=True)           # (B, 4H, 6) → (B, H, D)
        elif self.condition == "none":
            condition = self.constant.expand(len(chunk), self.horizon, -1)
        else:
            raise ValueError("a run-time forecast supports the wrench and none conditions")
        return self.predictor(chunk, condition)

    def forward(self, batch: dict[str, torch.Tensor]) -> tuple[torch.Tensor, torch.Tensor]:
        """batch["tactile"] (B, H + Δ, 2, 35, 20, 3), or the tokenizer's latents batch["z"] (B, H + Δ, D)
        → (predicted ẑ (B, H, D), all latents z (B, H + Δ, D))."""
        z = batch["z"] if "z" in batch else self.tokenizer(batch["tactile"])
        predicted = self.predictor(z[:, : self.horizon], self.encode_condition(batch))
        return predicted, z

    def loss(self, batch: dict[str, torch.Tensor], lambda_dyn: float, lambda_sig: float, slices: int,
             generator: torch.Generator | None = None) -> tuple[torch.Tensor, dict[str, float]]:
        predicted, z = self(batch)
        target = z[:, self.offset: self.offset + self.horizon]
        mse = F.mse_loss(predicted, target)
        dyn = F.mse_loss(predicted.diff(dim=1), target.diff(dim=1))
        total = mse + lambda_dyn * dyn
        if self.tokenizer_frozen:
            return total, {"loss": total.item(), "mse": mse.item(), "dyn": dyn.item(), "sigreg": 0.0}
        sig = torch.stack([sigreg(z[:, t], slices, generator) for t in range(z.shape[1])]).mean()
        total = total + lambda_sig * sig
        return total, {"loss": total.item(), "mse": mse.item(), "dyn": dyn.item(), "sigreg": sig.item()}


class StreamingWM:
    """Run time use of a trained world model, one control step at a time, for B environments:
    `observe` tokenizes only the newest tactile frames and keeps the latents and wrench of the
    last H frames (before H frames, the first repeats); `predict` encodes the condition and
    forecasts the chunk ẑ — the latents Δ frames ahead. A policy observes every frame and
    predicts only when it re-plans."""

    def __init__(self, model: TacForceWM):
        if model.condition not in STREAMED_CONDITIONS:
            raise ValueError("streaming supports the wrench and none conditions")
        self.model = model.eval()
        self.latents: list[torch.Tensor] = []
        self.wrench: list[torch.Tensor] = []

    def reset(self) -> None:
        self.latents, self.wrench = [], []

    @torch.inference_mode()
    def observe(self, tactile: torch.Tensor, wrench: torch.Tensor) -> torch.Tensor:
        """Take in the newest frames — tactile (B, 2, 35, 20, 3) mm, wrench (B, 4, 6) the four
        120 Hz samples up to each frame's observation (`tfs_cli.inputs.causal_wrench`) — and return
        their latents z_t (B, D)."""
        h = self.model.horizon
        z = self.model.tokenizer(tactile)
        self.latents = (self.latents or [z] * h)[1:] + [z]
        self.wrench = (self.wrench or [wrench] * h)[1:] + [wrench]
        return z

    @torch.inference_mode()
    def predict(self) -> torch.Tensor:
        """ẑ (B, H, D): the chunk forecast from the last H observed frames."""
        return self.model.chunk_forecast(torch.stack(self.latents, dim=1), torch.cat(self.wrench, dim=1))

    def step(self, tactile: torch.Tensor, wrench: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """observe + predict: (ẑ (B, H, D), z_t (B, D)); unbatched inputs give unbatched outputs."""
        single = tactile.ndim == 4
        if single:
            tactile, wrench = tactile[None], wrench[None]
        z = self.observe(tactile, wrench)
        predicted = self.predict()
        return (predicted[0], z[0]) if single else (predicted, z)
