"""Policy training samples from the training store, shaped as the input contract (`tfs_cli.inputs`)
says: histories, world-model latents, the action chunk to predict (anchored at its first frame with
`action_frame` "chunk"), future wrench labels and the objects' poses in the TCP's frame."""

from __future__ import annotations

import numpy as np
import torch

from tfs_cli.data.store import TrainingStore
from tfs_cli.inputs import POSES_KEY, InputSpec, batch_layout, causal_wrench, chunk_rows, history_rows
from tfs_cli.sim.actions import relative_actions, rotation_from_6d, tcp_pose
from tfs_cli.train.blocks import BlockSampler, EpisodeBlocks, read_rows
from tfs_cli.train.features import pose_targets


class PolicySampler(BlockSampler):
    """Random training samples (frame t of a random episode, uniform over frames) from `episodes`
    of a store; the episodes' rows are copied into memory — all at once, or in blocks of episodes
    when they exceed `budget_gb` (`tfs_cli.train.blocks`; `batch_size` sizes a block's share of
    batches). Batch k is a function of (seed, k) only, so a resumed run draws the batches the
    uninterrupted one would have."""

    def __init__(self, store: TrainingStore, episodes: np.ndarray, spec: InputSpec, seed: int,
                 budget_gb: float = float("inf"), batch_size: int = 64):
        if len(episodes) == 0:
            raise ValueError("no episodes to sample from")
        self.store, self.spec, self.seed = store, spec, seed
        self.keys = {k: v[0] for k, v in spec.frame_streams().items()}
        if spec.latents:
            self.keys["zhat"] = f"{spec.latents}/zhat"
        if spec.actions and spec.action_frame == "chunk":
            self.keys.update(targets="frames/action_abs", tcp="frames/obs/state")
        elif spec.actions:
            self.keys["action"] = "frames/action"
        if spec.future_wrench:
            self.keys["future_wrench"] = "frames/obs/wrench"
        if spec.poses:
            self.keys["poses"] = POSES_KEY
        for key in self.keys.values():
            if key not in store:
                raise KeyError(key)
        self.data: dict[str, np.ndarray] = {}
        self.blocks = EpisodeBlocks(store, np.asarray(episodes), list(dict.fromkeys(self.keys.values())), budget_gb,
                                    seed, batch_size)
        self.use_block(0)

    def _fill(self, episodes: np.ndarray) -> None:
        """Copy the rows of `episodes` (sorted store indices) into memory."""
        store = self.store
        lengths = store.episodes["length"][episodes]
        rows = episode_rows(store, episodes)
        self.first = np.repeat(np.cumsum(lengths) - lengths, lengths)         # per local row
        self.last = self.first + np.repeat(lengths, lengths) - 1
        self.frames = len(rows)
        self.data = {}                                   # free the last block before reading the next
        for name, key in self.keys.items():
            self.data[name] = read_rows(store.dataset(key), rows)
            if key == "frames/obs/wrench":
                self.data[name] = causal_wrench(self.data[name], self.first)
        if "poses" in self.data:                         # labels in the frame of each row's own TCP
            state = self.data["state"] if "state" in self.data else read_rows(store.dataset("frames/obs/state"), rows)
            self.data["pose_targets"], self.data["pose_present"] = pose_targets(self.data.pop("poses"), state)

    def frame_sample(self, name: str, frames: int) -> np.ndarray:
        """Stream `name`'s frames over every training episode, at most `frames` of them evenly spaced:
        what a method fits data-dependent buffers on (RDP's tactile PCA). With the episodes in one
        block, the block in memory (every frame); above the budget, each block read in turn and thinned,
        so the fit sees every block, not only the first."""
        if not self.blocks.blocked:
            return self.data[name]
        rows = episode_rows(self.store, np.sort(self.blocks.episodes))
        keep = np.unique(np.linspace(0, len(rows) - 1, min(frames, len(rows))).round().astype(np.int64))
        parts = []
        for episodes in self.blocks.blocks(0):
            block_rows = episode_rows(self.store, episodes)
            chosen = np.isin(block_rows, rows[keep])
            parts.append(read_rows(self.store.dataset(self.keys[name]), block_rows)[chosen])
        return np.concatenate(parts)

    def rows_batch(self, rows: np.ndarray) -> dict[str, torch.Tensor]:
        """The samples at local frame `rows` (B,)."""
        out = {}
        for name, (_, length) in self.spec.frame_streams().items():
            out[name] = self.data[name][history_rows(rows, self.first[rows], length)]
        if "zhat" in self.data:
            out["zhat"] = self.data["zhat"][rows].astype(np.float32)
        if self.spec.actions:
            chunk = chunk_rows(rows, self.last[rows], self.spec.actions)
            out["action"] = (anchored_chunks(self.data["targets"], self.data["tcp"], rows, chunk)
                             if "targets" in self.data else self.data["action"][chunk])
        if "future_wrench" in self.data:
            ahead = chunk_rows(rows + 1, self.last[rows], self.spec.future_wrench)
            out["future_wrench"] = self.data["future_wrench"][ahead]
        if "pose_targets" in self.data:
            out["pose_targets"] = self.data["pose_targets"][rows]
            out["pose_present"] = self.data["pose_present"][rows].astype(np.float32)
        return {k: torch.from_numpy(np.ascontiguousarray(batch_layout(k, v))) for k, v in out.items()}

    def batch(self, index: int, size: int) -> dict[str, torch.Tensor]:
        self.use_block(index)
        rng = np.random.default_rng([self.seed, index])
        return self.rows_batch(rng.integers(self.frames, size=size))


def anchored_chunks(targets: np.ndarray, states: np.ndarray, rows: np.ndarray, chunk: np.ndarray) -> np.ndarray:
    """Absolute targets (N, 10) (`action_abs`) of the `chunk` rows (B, L) as 7-D actions relative to
    the TCP of `rows` (B,) (from `states` (N, 17)) → (B, L, 7)."""
    target = targets[chunk]
    ref_pos, ref_rot = tcp_pose(states[rows][:, None])
    return relative_actions(target[..., :3], rotation_from_6d(target[..., 3:9]), target[..., 9], ref_pos, ref_rot)


def chunk_action_range(targets: np.ndarray, states: np.ndarray, lengths: np.ndarray, horizon: int,
                       block: int = 8192) -> tuple[np.ndarray, np.ndarray]:
    """Per-channel (min, max) (7,) of the anchored chunks of every frame of consecutive episodes of
    `lengths` frames: the normaliser range of `action_frame` "chunk"."""
    first = np.repeat(np.cumsum(lengths) - lengths, lengths)
    last = first + np.repeat(lengths, lengths) - 1
    low, high = np.full(7, np.inf), np.full(7, -np.inf)
    for start in range(0, len(first), block):
        rows = np.arange(start, min(start + block, len(first)))
        actions = anchored_chunks(targets, states, rows, chunk_rows(rows, last[rows], horizon)).reshape(-1, 7)
        low, high = np.minimum(low, actions.min(0)), np.maximum(high, actions.max(0))
    return low, high


def episode_rows(store: TrainingStore, episodes: np.ndarray) -> np.ndarray:
    """The store rows of `episodes` (sorted indices), concatenated."""
    starts, lengths = store.episodes["start"][episodes], store.episodes["length"][episodes]
    return np.concatenate([np.arange(s, s + n) for s, n in zip(starts, lengths, strict=True)])
