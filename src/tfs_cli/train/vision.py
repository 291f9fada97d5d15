"""`tfs train vision`: the in-domain wrist-camera encoder every method can share frozen, the way the paper
freezes DINOv2 (no pretrained weights can be downloaded here, so it is trained once on the store's own frames).

The keypoint CNN (`nets.vision.keypoint_cnn`: the small CNN's convolutions and spatial softmax,
`policy.vision.keypoints` image positions) encodes a frame; two objectives, weighted by the preset:
- reconstruction (`train_vision.reconstruction_weight`): a deep spatial autoencoder (Finn et al. 2016), a
  linear decoder reconstructs the frame at `train_vision.decoder_side` px from the positions alone, so the
  features say where things are in the image; no action, state or label is read;
- poses (`train_vision.pose_weight`): an MLP head regresses, from the same positions, each task object's
  position (m) and rotation (its first two columns) in the TCP's frame — what the privileged row reads
  (`tfs_cli.train.features.object_poses`), labels from the simulator, standardised per channel — so the
  features locate what the task needs (the strip, the slot, the hole), not only what dominates the pixels.
Training reads `train_vision.frames` frames spread evenly over the training episodes; validation the
reconstruction MSE and the mean position error (mm) on frames of the held-out episodes. The run folder holds
the usual checkpoint files and `encoder.safetensors` (the encoder's weights, what
`policy.vision.name: spatial_ae` loads); `tfs_cli.train.features.cache_vision_features` writes the frozen
encoder's features of every store frame into the store, as it does DINOv2's.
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
from tfs_cli.inputs import position_error_mm
from tfs_cli.nets.vision import VisionEncoder, make_vision_encoder
from tfs_cli.train.loop import pick_device, train
from tfs_cli.workspace import ENCODER

READ_BLOCK = 4096                # frames decompressed per sequential read of the store's RGB


class SpatialAutoencoder(nn.Module):
    """uint8 (B, H, W, 3) → the weighted objectives of the keypoint encoder: the reconstruction MSE of the frames
    at `side` px from their keypoints, and (with `pose_dim`) the masked MSE of the standardised pose targets."""

    def __init__(self, encoder: VisionEncoder, side: int, pose_dim: int = 0):
        super().__init__()
        self.encoder, self.side = encoder, side
        self.decoder = nn.Linear(encoder.out_dim, 3 * side * side)
        self.poses = nn.Sequential(nn.Linear(encoder.out_dim, 256), nn.Mish(), nn.Linear(256, pose_dim)) if pose_dim else None

    def target(self, rgb: torch.Tensor) -> torch.Tensor:
        """(B, 3, side, side): the normalised frames, area-downsampled."""
        return F.interpolate(self.encoder.pixels(rgb), size=(self.side, self.side), mode="area")

    def losses(self, rgb: torch.Tensor, poses: torch.Tensor | None = None, present: torch.Tensor | None = None
               ) -> tuple[torch.Tensor, torch.Tensor | None, torch.Tensor | None]:
        """(reconstruction MSE, pose MSE over the present channels or None, predicted poses or None)."""
        keypoints = self.encoder(rgb)
        image = F.mse_loss(self.decoder(keypoints).view(len(rgb), 3, self.side, self.side), self.target(rgb))
        if self.poses is None or poses is None:
            return image, None, None
        predicted = self.poses(keypoints)
        error = (predicted - poses).square() * present
        return image, error.sum() / present.sum().clamp(min=1), predicted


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
    """Train the keypoint encoder on the store's frames; returns the final validation metrics (`mse`, and with
    poses `pose_mm`) and writes out/encoder.safetensors."""
    cfg, vision = preset["train_vision"], {**preset["policy"]["vision"], "name": "spatial_ae"}
    weights = {"image": cfg["reconstruction_weight"], "poses": cfg["pose_weight"]}
    if not any(weights.values()):
        raise TfsError("train_vision.reconstruction_weight and train_vision.pose_weight are both 0: set one above 0")
    torch.manual_seed(cfg["seed"])
    store = TrainingStore(store_path)
    try:
        if "frames/obs/rgb" not in store:
            raise TfsError(f"{store_path} has no RGB stream: collect the datasets with RGB and rebuild the store")
        train_rows = spread_rows(store, store.split("train"), cfg["frames"])
        valid = store.split("valid")
        valid_rows = spread_rows(store, valid if len(valid) else store.split("train"), cfg["val_frames"])
        train_frames, valid_frames = read_frames(store, train_rows), read_frames(store, valid_rows)
        states = store.dataset("frames/obs/state")
        train_states, valid_states = states[train_rows], states[valid_rows]
    finally:
        store.close()
    labels = _pose_labels(store_path, train_rows, valid_rows, train_states, valid_states) if weights["poses"] else None
    model = SpatialAutoencoder(make_vision_encoder(vision), cfg["decoder_side"],
                               0 if labels is None else labels["train"][0].shape[1])
    dev = pick_device(device)
    config = {"model": "spatial_ae", "preset": {"policy": {"vision": vision}, "train_vision": cfg},
              "meta": {"store": str(store_path), "frames": len(train_frames), "valid_frames": len(valid_frames)}}

    def tensors(split: str, rows) -> tuple[torch.Tensor | None, torch.Tensor | None]:
        if labels is None:
            return None, None
        targets, present = labels[split]
        return torch.from_numpy(targets[rows]).to(dev), torch.from_numpy(present[rows]).to(dev)

    def step_loss(step: int):
        rng = np.random.default_rng([cfg["seed"], step])
        rows = rng.integers(len(train_frames), size=cfg["batch"])
        image, poses, _ = model.losses(torch.from_numpy(train_frames[rows]).to(dev), *tensors("train", rows))
        loss = weights["image"] * image + (0.0 if poses is None else weights["poses"] * poses)
        return loss, {"loss": loss.item(), "mse": image.item(), **({} if poses is None else {"pose": poses.item()})}

    @torch.no_grad()
    def validate() -> dict:
        model.eval()
        images, millimetres = [], []
        for i in range(0, len(valid_frames), 256):
            rows = np.arange(i, min(i + 256, len(valid_frames)))
            image, _, predicted = model.losses(torch.from_numpy(valid_frames[rows]).to(dev), *tensors("valid", rows))
            images.append(image.item())
            if predicted is not None:
                millimetres.append(_position_error_mm(predicted.cpu().numpy(), labels, rows))
        return {"mse": float(np.mean(images)), **({"pose_mm": float(np.nanmean(millimetres))} if millimetres else {})}

    train(model, step_loss, validate, cfg, Run(out), config, resume, dev, on_step)
    metrics = validate()
    with atomic_path(out / ENCODER) as tmp:
        save_file({k: v.contiguous().cpu() for k, v in model.encoder.net.state_dict().items()}, str(tmp))
    return metrics


def _pose_labels(store_path: Path, train_rows: np.ndarray, valid_rows: np.ndarray, train_states: np.ndarray,
                 valid_states: np.ndarray) -> dict:
    """{"train"/"valid": (standardised targets, present mask), "mean", "std"}: the pose targets of the picked
    rows, standardised by the training rows' statistics (`label_statistics`: a channel that does not vary is
    masked out)."""
    from tfs_cli.train.features import label_statistics, object_poses, pose_targets

    poses = object_poses(store_path)
    raw = {"train": pose_targets(poses[train_rows], train_states), "valid": pose_targets(poses[valid_rows], valid_states)}
    mean, std, learnt = label_statistics(*raw["train"])
    labels = {split: (((t - mean) / std).astype(np.float32), (p * learnt).astype(np.float32))
              for split, (t, p) in raw.items()}
    return {**labels, "mean": mean, "std": std, "raw_valid": raw["valid"][0]}


def _position_error_mm(predicted: np.ndarray, labels: dict, rows: np.ndarray) -> float:
    """Mean distance (mm) between predicted (standardised) and true positions over the present, learnt slots of
    the validation rows."""
    return position_error_mm(predicted * labels["std"] + labels["mean"], labels["raw_valid"][rows],
                             labels["valid"][1][rows])


def encoder_name(weights: Path) -> str:
    """The name of a trained encoder's cached features (features/vision/<name>): spatial_ae-<sha256 prefix>, so
    another training of the encoder never reads features of the last one."""
    return f"spatial_ae-{hashlib.sha256(Path(weights).read_bytes()).hexdigest()[:12]}"
