"""Training windows from the training store: L consecutive frames of one episode per sample."""

from __future__ import annotations

import numpy as np
import torch

from tfs_cli.data.store import TrainingStore
from tfs_cli.train.blocks import BlockSampler, EpisodeBlocks, read_rows


class WindowSampler(BlockSampler):
    """Random windows of `length` frames from one split; batch k is a function of (seed, k) only,
    so a resumed run draws exactly the batches the uninterrupted one would have. The streams are
    read into memory whole, or in blocks of episodes when they exceed `budget_gb`
    (`tfs_cli.train.blocks`; `batch_size` sizes a block's share of batches). `keys` are dataset keys of
    the store or of a file attached to it (`frames/obs/tactile`, `features/wm/<run>/z`); a batch names
    each by its last part (`tactile`, `z`)."""

    def __init__(self, store: TrainingStore, split: str, length: int, keys: list[str], seed: int,
                 budget_gb: float = float("inf"), batch_size: int = 32):
        self.store, self.length, self.seed = store, length, seed
        self.keys = [k for k in keys if k in store]
        episodes = store.split(split)
        episodes = episodes[store.episodes["length"][episodes] >= length]
        if len(episodes) == 0:
            raise ValueError(f"no {split} episode has {length} frames")
        self.data: dict[str, np.ndarray] = {}
        self.blocks = EpisodeBlocks(store, episodes, self.keys, budget_gb, seed,
                                    batch_size * length)
        self.use_block(0)

    def _fill(self, episodes: np.ndarray) -> None:
        """Put the rows of `episodes` (sorted store indices: the split's, or a block's) in memory, and
        nothing else: a split of a few episodes holds its own frames, not the whole stream."""
        starts, lengths = self.store.episodes["start"][episodes], self.store.episodes["length"][episodes]
        self.spans = lengths - self.length + 1
        self.data = {}                                   # free the last block before reading the next
        rows = np.concatenate([np.arange(s, s + n) for s, n in zip(starts, lengths, strict=True)])
        self.starts = np.cumsum(lengths) - lengths
        self.data = {key: read_rows(self.store.dataset(key), rows) for key in self.keys}

    def batch(self, index: int, size: int) -> dict[str, torch.Tensor]:
        self.use_block(index)
        rng = np.random.default_rng([self.seed, index])
        pick = rng.integers(len(self.starts), size=size)
        rows = self.starts[pick] + (rng.random(size) * self.spans[pick]).astype(np.int64)
        out = {}
        for key in self.keys:
            data = self.data[key][rows[:, None] + np.arange(self.length)[None, :]]
            name = key.split("/")[-1]
            if name == "wrench":                          # (B, L, 4, 6) → (B, 4L, 6): the 120 Hz stream
                data = data.reshape(size, -1, 6)
            out[name] = torch.from_numpy(np.ascontiguousarray(data))
        return out
