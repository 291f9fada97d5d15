"""Reactive Diffusion Policy (Xue et al. 2025), slow–fast.

Asymmetric tokenizer: an action-only 1-D conv encoder compresses a normalised chunk (L, 7) to a Gaussian
latent (L/r, C) (mean squashed by tanh into [−1, 1], the range DP's sample clipping assumes); a causal GRU
decoder rebuilds the chunk step by step from [the latent step covering step k, the fast feedback of step
k] — the frame's normalised 6-D wrench or the PCA embedding of its tactile field. Loss: L1 reconstruction
plus a small KL to N(0, I). The slow policy is a latent diffusion policy: a DP U-Net over the latent,
conditioned on vision and proprio, trained (in the same run, our change) on the encoder's latent mean with
the gradient stopped. At run time the latent is sampled every n steps and the GRU re-decodes the chunk at
every step with the feedback seen so far (`runtime.py`).
"""

from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

from tfs_cli.inputs import ACTION_DIM, InputSpec, action_frame
from tfs_cli.nets.chunk import ChunkPolicy
from tfs_cli.nets.diffusion import Diffusion
from tfs_cli.nets.observation import ObservationEncoder
from tfs_cli.nets.unet import ConditionalUnet1D

FEEDBACKS = ("wrench", "tactile")
TACTILE_DIM = 2 * 35 * 20 * 3
LOGVAR_RANGE = (-10.0, 2.0)


class ActionEncoder(nn.Module):
    """(B, L, 7) normalised chunk → latent mean in [−1, 1] and log-variance, each (B, L/r, C); r = 2^levels."""

    def __init__(self, channels: int, latent: int, levels: int):
        super().__init__()
        layers: list[nn.Module] = [nn.Conv1d(ACTION_DIM, channels, 5, padding=2), nn.GroupNorm(8, channels), nn.Mish()]
        for _ in range(levels):
            layers += [nn.Conv1d(channels, channels, 4, stride=2, padding=1), nn.GroupNorm(8, channels), nn.Mish()]
        self.net = nn.Sequential(*layers, nn.Conv1d(channels, 2 * latent, 1))

    def forward(self, chunk: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        mean, logvar = self.net(chunk.transpose(1, 2)).transpose(1, 2).chunk(2, dim=-1)
        return torch.tanh(mean), logvar.clamp(*LOGVAR_RANGE)


class FeedbackDecoder(nn.Module):
    """latent (B, L/r, C) and feedback (B, T, D) of steps 0 … T−1 (T ≤ L) → (B, T, 7) normalised actions.

    GRU state h₀ = tanh(Linear(flattened latent)); input at step k = Linear([latent step ⌊k/r⌋, feedback k])
    plus a learned step embedding. Causal in the feedback: output k depends on feedback 0 … k only."""

    def __init__(self, latent: int, latent_steps: int, feedback: int, hidden: int, horizon: int):
        super().__init__()
        self.every = horizon // latent_steps
        self.start = nn.Linear(latent * latent_steps, hidden)
        self.input = nn.Linear(latent + feedback, hidden)
        self.position = nn.Parameter(torch.zeros(horizon, hidden))
        nn.init.trunc_normal_(self.position, std=0.02)
        self.gru = nn.GRU(hidden, hidden, batch_first=True)
        self.output = nn.Linear(hidden, ACTION_DIM)

    def forward(self, latent: torch.Tensor, feedback: torch.Tensor) -> torch.Tensor:
        steps = feedback.shape[1]
        held = latent.repeat_interleave(self.every, dim=1)[:, :steps]
        x = self.input(torch.cat([held, feedback], dim=-1)) + self.position[:steps]
        h0 = torch.tanh(self.start(latent.flatten(1)))[None]
        return self.output(self.gru(x, h0)[0])


class TactilePCA(nn.Module):
    """(..., 2, 35, 20, 3) mm → (..., q) principal-component scores divided by their std (unit scale).
    The mean, basis and scale are buffers, fitted once by `fit` on training frames."""

    def __init__(self, dims: int):
        super().__init__()
        self.register_buffer("mean", torch.zeros(TACTILE_DIM))
        self.register_buffer("basis", torch.zeros(TACTILE_DIM, dims))
        self.register_buffer("scale", torch.ones(dims))

    @torch.no_grad()
    def fit(self, frames: torch.Tensor) -> None:
        """frames (N, 2, 35, 20, 3) → fill the buffers (randomised PCA, torch.pca_lowrank)."""
        x = frames.reshape(len(frames), -1).float()
        mean = x.mean(0)
        _, singular, basis = torch.pca_lowrank(x - mean, q=self.basis.shape[1], center=False)
        self.mean.copy_(mean)
        self.basis.copy_(basis)
        self.scale.copy_((singular / max(len(x) - 1, 1) ** 0.5).clamp_min(1e-6))

    def forward(self, tactile: torch.Tensor) -> torch.Tensor:
        x = tactile.reshape(*tactile.shape[:-4], TACTILE_DIM).float()
        return (x - self.mean) @ self.basis / self.scale


class RDP(ChunkPolicy):
    """cfg: the preset's `policy` section; base: `baselines.rdp`; stats: the normaliser statistics;
    vision_key, vision_dim: the store key and width of a frozen encoder's cached features."""

    def __init__(self, cfg: dict, base: dict, stats: dict, vision_key: str = "", vision_dim: int = 0,
                 vision_weights: str | None = None):
        super().__init__(stats)
        horizon, every, latent = cfg["horizon"], base["downsample"], base["latent_channels"]
        levels = every.bit_length() - 1
        if every != 2 ** levels or horizon % every:
            raise ValueError(f"baselines.rdp.downsample must be a power of two dividing policy.horizon {horizon}")
        if latent > ACTION_DIM:
            raise ValueError(f"baselines.rdp.latent_channels must be at most {ACTION_DIM} (the latent's initial "
                             "noise is a block of the chunk's)")
        if base["feedback"] not in FEEDBACKS:
            raise ValueError(f"baselines.rdp.feedback must be one of {FEEDBACKS}, not {base['feedback']!r}")
        self.feedback, self.latent_shape = base["feedback"], (horizon // every, latent)
        self.kl_weight, self.latent_weight = base["kl_weight"], base["latent_weight"]
        self.pca = TactilePCA(base["pca_dims"]) if self.feedback == "tactile" else None
        self.pca_frames = base.get("pca_frames")    # only training reads it (runs recorded before it lack it)
        feedback_dim = base["pca_dims"] if self.pca is not None else 6
        self.encoder = ActionEncoder(base["encoder_channels"], latent, levels)
        self.decoder = FeedbackDecoder(latent, horizon // every, feedback_dim, base["decoder_hidden"], horizon)
        self.observe = ObservationEncoder(cfg, len(stats["state_mean"]), None, vision_key, vision_dim, vision_weights)
        unet = cfg["unet"]
        self.net = ConditionalUnet1D(latent, cfg["cond_dim"], unet["down_dims"], unet["kernel"], unet["step_embed"])
        if self.latent_shape[0] % self.net.factor:
            raise ValueError(f"the latent's {self.latent_shape[0]} steps (policy.horizon / baselines.rdp.downsample) "
                             f"must be divisible by {self.net.factor}, the U-Net's downsampling")
        self.head = Diffusion.from_config(base, "rdp")
        streams = ({"wrench": 1, "future_wrench": horizon - 1} if self.pca is None else {"tactile": 1})
        self.spec = InputSpec(**{**self.observe.spec_fields, **streams}, actions=horizon,
                              action_frame=action_frame(cfg))

    def fit_data(self, sampler) -> None:
        if self.pca is not None:
            self.pca.fit(torch.from_numpy(sampler.frame_sample("tactile", self.pca_frames)))

    def condition(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        return self.observe(batch, self.normalizer)

    def frame_feedback(self, frame: torch.Tensor) -> torch.Tensor:
        """One frame's `feedback` stream → (B, D) fast feedback: the normalised mean of its (B, 4, 6) wrench
        samples, or the PCA embedding of its (B, 2, 35, 20, 3) tactile field."""
        if self.pca is not None:
            return self.pca(frame)
        return self.normalizer.wrench(frame.float()).mean(1)

    def chunk_feedback(self, batch: dict[str, torch.Tensor]) -> torch.Tensor:
        """(B, L, D) feedback of chunk steps 0 … L−1: frame t's, then frames t+1 … from `future_wrench`
        when the batch has them (wrench training batches); otherwise frame t's held."""
        stream = batch[self.feedback]
        now = self.frame_feedback(stream[:, -1] if self.pca is not None else stream)
        if "future_wrench" not in batch:
            return now[:, None].expand(-1, self.spec.actions, -1)
        ahead = self.normalizer.wrench(batch["future_wrench"].float()).unflatten(1, (-1, 4)).mean(2)
        return torch.cat([now[:, None], ahead], dim=1)

    def tokenizer_loss(self, batch: dict[str, torch.Tensor], generator: torch.Generator | None = None,
                       ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """(L1 reconstruction of the normalised chunk from a sampled latent, mean per-element KL to N(0, I),
        the latent mean (B, L/r, C))."""
        target = self.normalizer.action(batch["action"])
        mean, logvar = self.encoder(target)
        noise = torch.randn(mean.shape, generator=generator, device=mean.device, dtype=mean.dtype)
        rebuilt = self.decoder(mean + (0.5 * logvar).exp() * noise, self.chunk_feedback(batch))
        kl = 0.5 * (mean.square() + logvar.exp() - 1 - logvar).mean()
        return F.l1_loss(rebuilt, target), kl, mean

    def loss(self, batch: dict[str, torch.Tensor], generator: torch.Generator | None = None,
             ) -> tuple[torch.Tensor, dict[str, float]]:
        reconstruction, kl, mean = self.tokenizer_loss(batch, generator)
        latent = self.head.loss(self.net, mean.detach(), self.condition(batch), generator)
        loss = reconstruction + self.kl_weight * kl + self.latent_weight * latent
        return loss, {"loss": loss.item(), "reconstruction": reconstruction.item(), "kl": kl.item(),
                      "latent_loss": latent.item()}

    @torch.no_grad()
    def sample_latent(self, batch: dict[str, torch.Tensor], noise: torch.Tensor | None = None,
                      generator: torch.Generator | None = None) -> torch.Tensor:
        """(B, L/r, C) latent from the slow policy; its initial sample is the leading (L/r, C) block of the
        (B, L, 7) chunk noise, so one noise stream serves both."""
        steps, channels = self.latent_shape
        start = noise[:, :steps, :channels] if noise is not None else None
        return self.head.sample(self.net, self.condition(batch), self.latent_shape, generator=generator, noise=start)

    def decode(self, latent: torch.Tensor, feedback: torch.Tensor) -> torch.Tensor:
        """latent (B, L/r, C), feedback (B, T, D) of steps 0 … T−1 → (B, T, 7) actions (m, rad)."""
        return self.normalizer.unaction(self.decoder(latent, feedback))

    def sample(self, batch: dict[str, torch.Tensor], noise: torch.Tensor | None = None,
               generator: torch.Generator | None = None) -> torch.Tensor:
        """(B, L, 7): the sampled latent decoded with the batch's feedback (the demonstration's along the
        chunk in training and validation batches; the current frame's held at run time)."""
        return self.decode(self.sample_latent(batch, noise, generator), self.chunk_feedback(batch))
