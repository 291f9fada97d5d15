"""`tfs train vision`: the in-domain wrist-camera encoder every method can share frozen, the way the paper
freezes DINOv2 (no pretrained weights can be downloaded here, so it is trained once on the store's own frames).

A deep spatial autoencoder (Finn et al. 2016): the keypoint CNN (`nets.vision.keypoint_cnn`: the small
CNN's convolutions and spatial softmax, `policy.vision.keypoints` image positions) encodes a frame, a
linear decoder reconstructs it at `train_vision.decoder_side` px from those positions alone, so the
features say where things are in the image. No action, state or privileged label is read. Training reads
`train_vision.frames` frames spread evenly over the training episodes; validation the reconstruction
MSE on frames of the held-out episodes. The run folder holds the usual checkpoint files and
`encoder.safetensors` (the encoder's weights, what `policy.vision.name: spatial_ae` loads);
`tfs_cli.train.features.cache_vision_features` writes the frozen encoder's features of every store frame
into the store, as it does DINOv2's.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import torch
from safetensors.torch import save_file
from torch import nn
from torch.nn import functional as F

from tfs_cli.atomic import atomic_path
from tfs_cli.checkpoints import Run
from tfs_cli.data.store import TrainingStore
from tfs_cli.errors import TfsError
from tfs_cli.nets.vision import VisionEncoder, make_vision_encoder
from tfs_cli.train.loop import pick_device, train
from tfs_cli.workspace import ENCODER

READ_BLOCK = 4096                # frames decompressed per sequential read of the store's RGB


class SpatialAutoencoder(nn.Module):
    """uint8 (B, H, W, 3) → the reconstruction MSE of the frames at `side` px from their keypoints."""

    def __init__(self, encoder: VisionEncoder, side: int):
        super().__init__()
        self.encoder, self.side = encoder, side
        self.decoder = nn.Linear(encoder.out_dim, 3 * side * side)

    def target(self, rgb: torch.Tensor) -> torch.Tensor:
        """(B, 3, side, side): the normalised frames, area-downsampled."""
        return F.interpolate(self.encoder.pixels(rgb), size=(self.side, self.side), mode="area")

    def loss(self, rgb: torch.Tensor) -> torch.Tensor:
        keypoints = self.encoder(rgb)
        return F.mse_loss(self.decoder(keypoints).view(len(rgb), 3, self.side, self.side), self.target(rgb))


def spread_rows(store: TrainingStore, episodes: np.ndarray, count: int) -> np.ndarray:
    """At most `count` store rows spread evenly over the frames of `episodes` (sorted)."""
    starts, lengths = store.episodes["start"][episodes], store.episodes["length"][episodes]
    rows = np.concatenate([np.arange(s, s + n) for s, n in zip(starts, lengths, strict=True)])
    return rows[np.linspace(0, len(rows) - 1, min(count, len(rows))).round().astype(int)]


def read_frames(store: TrainingStore, rows: np.ndarray, progress=None) -> np.ndarray:
    """(len(rows), H, W, 3) uint8 of sorted store rows, read in sequential blocks (the RGB is chunked and
    compressed: scattered reads would decompress every chunk many times)."""
    rgb = store.dataset("frames/obs/rgb")
    out = np.empty((len(rows), *rgb.shape[1:]), np.uint8)
    done = 0
    for start in range(int(rows[0]), int(rows[-1]) + 1, READ_BLOCK):
        stop = start + READ_BLOCK
        picked = rows[(rows >= start) & (rows < stop)]
        if len(picked):
            block = rgb[start: min(stop, int(picked[-1]) + 1)]
            out[done: done + len(picked)] = block[picked - start]
            done += len(picked)
        if progress is not None:
            progress(done)
    return out


def train_vision(store_path: Path, preset: dict, out: Path, resume: bool = False, device: str = "auto",
                 on_step=None) -> dict:
    """Train the spatial autoencoder on the store's frames; returns the final validation metrics and writes
    out/encoder.safetensors."""
    cfg, vision = preset["train_vision"], {**preset["policy"]["vision"], "name": "spatial_ae"}
    torch.manual_seed(cfg["seed"])
    store = TrainingStore(store_path)
    try:
        if "frames/obs/rgb" not in store:
            raise TfsError(f"{store_path} has no RGB stream: collect the datasets with RGB and rebuild the store")
        train_rows = spread_rows(store, store.split("train"), cfg["frames"])
        valid = store.split("valid")
        valid_rows = spread_rows(store, valid if len(valid) else store.split("train"), cfg["val_frames"])
        train_frames, valid_frames = read_frames(store, train_rows), read_frames(store, valid_rows)
    finally:
        store.close()
    model = SpatialAutoencoder(make_vision_encoder(vision), cfg["decoder_side"])
    dev = pick_device(device)
    config = {"model": "spatial_ae", "preset": {"policy": {"vision": vision}, "train_vision": cfg},
              "meta": {"store": str(store_path), "frames": len(train_frames), "valid_frames": len(valid_frames)}}

    def step_loss(step: int):
        rng = np.random.default_rng([cfg["seed"], step])
        batch = torch.from_numpy(train_frames[rng.integers(len(train_frames), size=cfg["batch"])]).to(dev)
        loss = model.loss(batch)
        return loss, {"loss": loss.item()}

    @torch.no_grad()
    def validate() -> dict:
        model.eval()
        losses = [model.loss(torch.from_numpy(valid_frames[i: i + 256]).to(dev)).item()
                  for i in range(0, len(valid_frames), 256)]
        return {"mse": float(np.mean(losses))}

    train(model, step_loss, validate, cfg, Run(out), config, resume, dev, on_step)
    metrics = validate()
    with atomic_path(out / ENCODER) as tmp:
        save_file({k: v.contiguous().cpu() for k, v in model.encoder.net.state_dict().items()}, str(tmp))
    return metrics


def encoder_name(weights: Path) -> str:
    """The name of a trained encoder's cached features (features/vision/<name>): spatial_ae-<sha256 prefix>, so
    another training of the encoder never reads features of the last one."""
    return f"spatial_ae-{hashlib.sha256(Path(weights).read_bytes()).hexdigest()[:12]}"
