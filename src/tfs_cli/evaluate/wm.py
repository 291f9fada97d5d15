"""`tfs eval wm`: the forecast metrics of a world-model run on one split of a training store."""

from __future__ import annotations

from pathlib import Path

import torch

from tfs_cli.checkpoints import load_wm, read_config
from tfs_cli.data.store import TrainingStore
from tfs_cli.errors import TfsError
from tfs_cli.metrics import forecast_metrics
from tfs_cli.train.windows import WindowSampler
from tfs_cli.train.wm import window_streams

SEED = 12345                # the windows drawn, the same for every run evaluated


def eval_wm(folder: Path, store_path: Path, split: str, batches: int = 32, size: int = 32) -> dict:
    """The metrics (`tfs_cli.metrics.forecast_metrics`, with each window's MSE) over `batches` x `size`
    windows of `split`, with what they were computed on."""
    model = load_wm(folder)
    store = TrainingStore(store_path)
    config = read_config(folder)
    condition = config["condition"]
    length = model.horizon + model.offset
    try:
        sampler = WindowSampler(store, split, length, window_streams(condition), seed=SEED)
    except ValueError:
        raise TfsError(f"{store_path} has no {split} episode of {length} frames: use --split train, or rebuild the "
                       "store with a --valid-ratio above 0") from None
    metrics = forecast_metrics(model, sampler, batches, size, torch.device("cpu"), per_window=True)
    store.close()
    return {"condition": condition, "train_seed": config["train"]["seed"], "split": split, **metrics,
            "episodes": int(len(store.split(split))), "windows": batches * size, "frames_ahead": model.offset,
            "seed": SEED}
