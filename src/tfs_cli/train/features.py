"""Frozen vision features cached in the training store: features/vision/<name> (N, out_dim) float32, one
row per frame of frames/obs/rgb, so policy trainers need not run the encoder each step."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import h5py
import numpy as np
import torch

from tfs_cli.errors import TfsError, file_error
from tfs_cli.nets.vision import VisionEncoder


def _open(store_path: Path, mode: str) -> h5py.File:
    try:
        return h5py.File(store_path, mode)
    except OSError as exc:
        if mode != "r" and (error := file_error(exc, store_path)) is not None:    # a read-only store or folder
            raise error from None
        raise TfsError(f"{store_path} is not a readable training store ({exc.__class__.__name__}): rebuild it "
                       "with `tfs convert ... --to store`") from None


def has_features(store_path: Path, key: str) -> bool:
    """Whether the store holds the complete cached features `features/<key>` (e.g. "vision/dinov2_small")."""
    with _open(store_path, "r") as f:
        return f"features/{key}" in f


@torch.no_grad()
def cache_vision_features(store_path: Path, encoder: VisionEncoder, name: str, batch: int = 64,
                          progress: Callable[[int], None] | None = None) -> None:
    """Write `encoder`'s eval-mode output for every frames/obs/rgb row as features/vision/<name> (N, out_dim)
    float32, with attrs encoder (its name) and out_dim. The dataset is filled under a temporary name and
    renamed when complete, so readers never see half of it. `progress(rows_done)` follows each batch."""
    device = encoder.scale.device
    was_training = encoder.training
    encoder.eval()
    try:
        with _open(store_path, "a") as f:
            if "frames/obs/rgb" not in f:
                raise TfsError(f"{store_path} has no RGB stream: collect the datasets with RGB and rebuild the store")
            rgb = f["frames/obs/rgb"]
            n = rgb.shape[0]
            group = f.require_group("features/vision")
            temporary = f"{name}.tmp"
            if temporary in group:
                del group[temporary]
            staging = group.create_dataset(temporary, shape=(n, encoder.out_dim), dtype=np.float32,
                                           chunks=(min(max(n, 1), 1024), encoder.out_dim), compression="lzf")
            for start in range(0, n, batch):
                images = torch.from_numpy(rgb[start: start + batch]).to(device)
                staging[start: start + len(images)] = encoder(images).float().cpu().numpy()
                if progress is not None:
                    progress(start + len(images))
            staging.attrs.update({"encoder": encoder.name, "out_dim": encoder.out_dim})
            if name in group:
                del group[name]
            group.move(temporary, name)
    finally:
        encoder.train(was_training)
