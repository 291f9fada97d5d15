"""Training windows from the training store: L consecutive frames of one episode per sample."""

from __future__ import annotations

import numpy as np
import torch

from tfs_cli.data.store import TrainingStore


class WindowSampler:
    """Random windows of `length` frames from one split; batch k is a function of (seed, k) only,
    so a resumed run draws exactly the batches the uninterrupted one would have."""

    def __init__(self, store: TrainingStore, split: str, length: int, keys: list[str], seed: int):
        self.store, self.length, self.seed = store, length, seed
        self.keys = [k for k in keys if k in store.streams]
        episodes = store.split(split)
        episodes = episodes[store.episodes["length"][episodes] >= length]
        if len(episodes) == 0:
            raise ValueError(f"no {split} episode has {length} frames")
        self.starts = store.episodes["start"][episodes]
        self.spans = store.episodes["length"][episodes] - length + 1
        for key in self.keys:
            store.load(key)

    def batch(self, index: int, size: int) -> dict[str, torch.Tensor]:
        rng = np.random.default_rng([self.seed, index])
        pick = rng.integers(len(self.starts), size=size)
        rows = self.starts[pick] + (rng.random(size) * self.spans[pick]).astype(np.int64)
        out = {}
        for key in self.keys:
            data = self.store.windows(key, rows, self.length)
            name = key.split("/")[-1]
            if name == "wrench":                          # (B, L, 4, 6) → (B, 4L, 6): the 120 Hz stream
                data = data.reshape(size, -1, 6)
            out[name] = torch.from_numpy(np.ascontiguousarray(data))
        return out
