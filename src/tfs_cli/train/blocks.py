"""The training samplers' episodes in memory, whole or in blocks under a memory budget.

When the streams a sampler reads fit in `budget_gb`, every episode is in memory at once (one block)
and batch k is drawn from all of them. Above it, the episodes are dealt into blocks of at most half
the budget (the other half is left for the model, the trainer and the next block): block j holds
the episodes of a fixed permutation (a function of the seed), read from the store's chunks in
contiguous runs, and serves `batches_per_block` consecutive batches — enough to draw about every
frame once — before the next block replaces it; after the last block the episodes are dealt again
in a new permutation. Batch k is still a function of (seed, k) only, so
a resumed run draws the batches the uninterrupted one would have. The cost of reading a block is
spread over its batches (docs/performance.md measures the loader against the trainer).
"""

from __future__ import annotations

import numpy as np

from tfs_cli.data.store import TrainingStore

GB = 1024**3


def stream_bytes_per_frame(store: TrainingStore, keys: list[str]) -> int:
    """Bytes one frame of the store datasets `keys` takes in memory."""
    total = 0
    for key in keys:
        dataset = store.dataset(key)
        total += int(np.prod(dataset.shape[1:], dtype=np.int64)) * dataset.dtype.itemsize
    return total


def read_rows(dataset, rows: np.ndarray) -> np.ndarray:
    """dataset[rows] for sorted rows made of contiguous runs, read run by run into one array."""
    out = np.empty((len(rows), *dataset.shape[1:]), dataset.dtype)
    breaks = np.flatnonzero(np.diff(rows) != 1) + 1
    at = 0
    for run in np.split(rows, breaks):
        if len(run):
            dataset.read_direct(out, np.s_[run[0]: run[-1] + 1], np.s_[at: at + len(run)])
            at += len(run)
    return out


class EpisodeBlocks:
    """The blocks of `episodes` (store indices) whose `keys` streams fit the budget; `block(k)` names
    the block batch k is drawn from and its episodes, for the sampler to put in memory when the name
    changes."""

    def __init__(self, store: TrainingStore, episodes: np.ndarray, keys: list[str], budget_gb: float, seed: int,
                 frames_per_batch: int):
        self.episodes = np.asarray(episodes)
        self.lengths = store.episodes["length"][self.episodes].astype(np.int64)
        self.per_frame = max(1, stream_bytes_per_frame(store, keys))
        self.seed = seed
        self.blocked = bool(self.lengths.sum() * self.per_frame > budget_gb * GB)
        half = int(budget_gb * GB / 2 // self.per_frame) if self.blocked else int(self.lengths.sum())
        self.capacity = max(int(self.lengths.max()), half)                        # frames per block
        self.batches_per_block = max(1, self.capacity // max(1, frames_per_batch))
        self._cycles: dict[int, list[np.ndarray]] = {}

    @property
    def count(self) -> int:
        """Blocks per dealing: enough that a block of average episodes holds at most `capacity` frames
        (one more than the even split, for the spread of episode lengths)."""
        return 1 if not self.blocked else min(len(self.episodes), -(-int(self.lengths.sum()) // self.capacity) + 1)

    def blocks(self, cycle: int) -> list[np.ndarray]:
        """The episodes of each block of dealing `cycle`, sorted within a block."""
        if cycle not in self._cycles:
            order = np.random.default_rng([self.seed, 1_000_003, cycle]).permutation(len(self.episodes))
            if not self.blocked:
                order = np.arange(len(self.episodes))
            self._cycles = {cycle: [np.sort(self.episodes[part]) for part in np.array_split(order, self.count)]}
        return self._cycles[cycle]

    def block(self, batch: int) -> tuple[tuple[int, int], np.ndarray]:
        """((dealing, block), sorted episodes) of the block batch `batch` is drawn from."""
        cycle, j = divmod(batch // self.batches_per_block, self.count) if self.blocked else (0, 0)
        return (cycle, j), self.blocks(cycle)[j]


class BlockSampler:
    """What both samplers share: the block of episodes a batch is drawn from, held in memory by the
    subclass's `_fill(episodes)`."""

    blocks: EpisodeBlocks
    current: tuple[int, int] | None = None

    def use_block(self, index: int) -> None:
        """Hold the block batch `index` is drawn from in memory."""
        key, episodes = self.blocks.block(index)
        if key != self.current:
            self._fill(episodes)
            self.current = key

    def _fill(self, episodes: np.ndarray) -> None:
        raise NotImplementedError
