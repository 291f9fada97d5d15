"""What a policy observes, assembled the same way from the training store and at run time.

An `InputSpec` names the history length of every stream a method reads. For frame t of an
episode the history rows are t−k+1 … t, each clamped to the episode's first frame (the start of
an episode repeats its first frame), and the action chunk is rows t … t+L−1 clamped to the last
frame (the end repeats the last action). Batch keys and shapes:

  state   (B, K, 17)             proprio history
  rgb     (B, To, H, W, 3) uint8 images for a trained vision encoder
  vision  (B, To, F)             cached features of a frozen vision encoder
  tactile (B, Tt, 2, 35, 20, 3)  raw marker fields, mm
  wrench  (B, 4·Tw, 6)           the 120 Hz wrench of the last Tw frames, causal: frame k's four
                                 samples are the ones up to its own observation, t_k − 3/120 s … t_k
                                 (the store's frame k holds t_k … t_k + 3/120 s, which a live
                                 controller does not have yet; `causal_wrench` converts)
  z, zhat (B, H, D)              world-model latents of the last H frames, and the chunk forecast at t
  action  (B, L, 7)              the chunk to predict (training only), each action relative to the
                                 TCP of its own frame (`action_frame` "step": the store's `action`)
                                 or of frame t, the chunk's first (“chunk”: targets anchored where
                                 the policy observed, so a chunk executes as a trajectory)
  future_wrench (B, 4·F, 6)      the wrench of frames t+1 … t+F, clamped (training labels only)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from tfs_cli.data.store import TrainingStore
from tfs_cli.errors import TfsError
from tfs_cli.sim.actions import relative_actions, rotation_from_6d, tcp_pose

ACTION_FRAMES = ("step", "chunk")


def action_frame(policy_cfg: dict) -> str:
    """`policy.action_frame` (ACTION_FRAMES); a run recorded before the key existed used "step"."""
    frame = policy_cfg.get("action_frame", "step")
    if frame not in ACTION_FRAMES:
        raise TfsError(f"policy.action_frame must be one of {', '.join(ACTION_FRAMES)}, not {frame!r}: "
                       "fix the preset or --set policy.action_frame=chunk")
    return frame


@dataclass(frozen=True)
class InputSpec:
    state: int = 0            # K frames of proprio
    rgb: int = 0              # frames of RGB for a trained encoder
    vision: str = ""          # store key of a frozen encoder's cached features ("" = none)
    vision_frames: int = 0    # frames of those features
    tactile: int = 0          # frames of raw tactile fields
    wrench: int = 0           # frames of 120 Hz wrench
    latents: str = ""         # store key of world-model latents ("" = none)
    horizon: int = 0          # H, latent history length (with `latents`)
    actions: int = 0          # L, chunk length
    future_wrench: int = 0    # frames t+1 … of 120 Hz wrench after t (training labels only)
    action_frame: str = "step"  # the TCP each chunk action is relative to (ACTION_FRAMES)

    def frame_streams(self) -> dict[str, tuple[str, int]]:
        """Batch key → (store key, frames of history) of the streams read frame by frame."""
        pairs = {"state": ("frames/obs/state", self.state), "rgb": ("frames/obs/rgb", self.rgb),
                 "vision": (self.vision, self.vision_frames), "tactile": ("frames/obs/tactile", self.tactile),
                 "wrench": ("frames/obs/wrench", self.wrench), "z": (f"{self.latents}/z", self.horizon)}
        return {k: v for k, v in pairs.items() if v[1] > 0 and v[0] and (k != "z" or self.latents)}


def history_rows(t: np.ndarray, first: np.ndarray, length: int) -> np.ndarray:
    """(B,) frame rows and their episodes' first rows → (B, length) rows t−length+1 … t, clamped."""
    return np.maximum(t[:, None] - np.arange(length - 1, -1, -1)[None, :], first[:, None])


def chunk_rows(t: np.ndarray, last: np.ndarray, length: int) -> np.ndarray:
    """(B,) rows and their episodes' last rows → (B, length) rows t … t+length−1, clamped."""
    return np.minimum(t[:, None] + np.arange(length)[None, :], last[:, None])


def _reshape(key: str, data: np.ndarray) -> np.ndarray:
    return data.reshape(len(data), -1, 6) if key in ("wrench", "future_wrench") else data


class PolicySampler:
    """Random training samples (frame t of a random episode, uniform over frames) from `episodes`
    of a store; the episodes' rows are copied into memory once. Batch k is a function of
    (seed, k) only, so a resumed run draws the batches the uninterrupted one would have."""

    def __init__(self, store: TrainingStore, episodes: np.ndarray, spec: InputSpec, seed: int):
        if len(episodes) == 0:
            raise ValueError("no episodes to sample from")
        self.spec, self.seed = spec, seed
        lengths = store.episodes["length"][episodes]
        rows = episode_rows(store, episodes)
        self.first = np.repeat(np.cumsum(lengths) - lengths, lengths)         # per local row
        self.last = self.first + np.repeat(lengths, lengths) - 1
        self.frames = len(rows)
        self.data: dict[str, np.ndarray] = {}
        keys = {k: v[0] for k, v in spec.frame_streams().items()}
        if spec.latents:
            keys["zhat"] = f"{spec.latents}/zhat"
        if spec.actions and spec.action_frame == "chunk":
            keys.update(targets="frames/action_abs", tcp="frames/obs/state")
        elif spec.actions:
            keys["action"] = "frames/action"
        if spec.future_wrench:
            keys["future_wrench"] = "frames/obs/wrench"
        for name, key in keys.items():
            if key not in store.file:
                raise KeyError(key)
            self.data[name] = gather_rows(store.file[key], rows)
            if key == "frames/obs/wrench":
                self.data[name] = causal_wrench(self.data[name], self.first)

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
        return {k: torch.from_numpy(np.ascontiguousarray(_reshape(k, v))) for k, v in out.items()}

    def batch(self, index: int, size: int) -> dict[str, torch.Tensor]:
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


def causal_wrench(wrench: np.ndarray, first: np.ndarray) -> np.ndarray:
    """Store-layout wrench (N, 4, 6) → (N, 4, 6) windows ending at each frame's own sample:
    row r gets the 120 Hz samples 4r − 3 … 4r of the flat stream, clamped to the first sample of
    its episode (`first` (N,): the row of its episode's first frame), as the runtime pads."""
    flat = wrench.reshape(-1, 6)
    index = 4 * np.arange(len(wrench))[:, None] + np.arange(-3, 1)[None, :]
    return flat[np.maximum(index, 4 * first[:, None])]


def gather_rows(dataset, rows: np.ndarray) -> np.ndarray:
    """dataset[rows] for sorted rows made of contiguous runs, read run by run (fast in h5py)."""
    breaks = np.flatnonzero(np.diff(rows) != 1) + 1
    return np.concatenate([dataset[run[0]: run[-1] + 1] for run in np.split(rows, breaks)])


class History:
    """Run-time histories of B environments, fed one observation (a dict of (B, ...) arrays)
    per control step; `inputs()` gives the batch the policy model reads, shaped as in training."""

    def __init__(self, spec: InputSpec):
        self.spec = spec
        self.frames: dict[str, list[np.ndarray]] = {}

    def reset(self) -> None:
        self.frames = {}

    def push(self, values: dict[str, np.ndarray]) -> None:
        """values: batch key → the newest frame (B, ...) of each stream in `spec.frame_streams()`."""
        for name, (_, length) in self.spec.frame_streams().items():
            kept = self.frames.get(name) or [values[name]] * length       # the first frame repeats
            self.frames[name] = (kept + [values[name]])[-length:]

    def inputs(self) -> dict[str, torch.Tensor]:
        return {name: torch.from_numpy(np.ascontiguousarray(_reshape(name, np.stack(frames, axis=1))))
                for name, frames in self.frames.items()}
