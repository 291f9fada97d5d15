"""The input contract every policy shares, assembled the same way from the training store
(`tfs_cli.train.sampler`) and at run time (`tfs_cli.runtime.history`); numpy only.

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
  pose_targets, pose_present     (B, 9·objects) float32 each: frame t's object poses in its TCP's frame and
                                 which channels hold an object (training labels only, `poses`)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tfs_cli.errors import TfsError

ACTION_DIM = 7              # the dataset's action: position delta (3), rotation vector (3), gripper width
POSES_KEY = "features/privileged/poses"   # the privileged row's cached poses (tfs_cli.train.features)
POSE_OBJECTS = 3            # their slots: the most a setting has (Adjustment: rack, tube, fixture; Wiping: vase, tool, strip)
POSE_CHANNELS = 9           # a slot's pose label in the TCP's frame: position (3), the rotation's first two columns (6)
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
    poses: bool = False       # the objects' poses in the TCP's frame at t (training labels only: pose_targets, pose_present)
    action_frame: str = "step"  # the TCP each chunk action is relative to (ACTION_FRAMES)

    def frame_streams(self) -> dict[str, tuple[str, int]]:
        """Batch key → (store key, frames of history) of the streams read frame by frame."""
        pairs = {"state": ("frames/obs/state", self.state), "rgb": ("frames/obs/rgb", self.rgb),
                 "vision": (self.vision, self.vision_frames), "tactile": ("frames/obs/tactile", self.tactile),
                 "wrench": ("frames/obs/wrench", self.wrench), "z": (f"{self.latents}/z", self.horizon)}
        return {k: v for k, v in pairs.items() if v[1] > 0 and v[0] and (k != "z" or self.latents)}


def position_error_mm(guess: np.ndarray, truth: np.ndarray, counted: np.ndarray) -> float:
    """Mean distance (mm) between guessed and true object positions of pose labels (N, 9·POSE_OBJECTS, metres and
    rotation columns, `tfs_cli.train.features.pose_targets`), over the objects with a counted position channel
    (`counted`, same shape: present and learnt); an uncounted channel of a counted object is taken as known."""
    shape = (len(truth), POSE_OBJECTS, POSE_CHANNELS)
    counted = np.asarray(counted, bool).reshape(shape)[..., :3]
    truth = np.asarray(truth).reshape(shape)[..., :3]
    guess = np.where(counted, np.asarray(guess).reshape(shape)[..., :3], truth)
    objects = counted.any(-1)
    return float(1000 * np.linalg.norm(guess - truth, axis=-1)[objects].mean()) if objects.any() else float("nan")


def history_rows(t: np.ndarray, first: np.ndarray, length: int) -> np.ndarray:
    """(B,) frame rows and their episodes' first rows → (B, length) rows t−length+1 … t, clamped."""
    return np.maximum(t[:, None] - np.arange(length - 1, -1, -1)[None, :], first[:, None])


def chunk_rows(t: np.ndarray, last: np.ndarray, length: int) -> np.ndarray:
    """(B,) rows and their episodes' last rows → (B, length) rows t … t+length−1, clamped."""
    return np.minimum(t[:, None] + np.arange(length)[None, :], last[:, None])


def batch_layout(key: str, data: np.ndarray) -> np.ndarray:
    """Stacked frames of batch key `key` → the batch's layout: wrench (B, T, 4, 6) → (B, 4·T, 6)."""
    return data.reshape(len(data), -1, 6) if key in ("wrench", "future_wrench") else data



def causal_wrench(wrench: np.ndarray, first: np.ndarray) -> np.ndarray:
    """Store-layout wrench (N, 4, 6) → (N, 4, 6) windows ending at each frame's own sample:
    row r gets the 120 Hz samples 4r − 3 … 4r of the flat stream, clamped to the first sample of
    its episode (`first` (N,): the row of its episode's first frame), as the runtime pads."""
    flat = wrench.reshape(-1, 6)
    index = 4 * np.arange(len(wrench))[:, None] + np.arange(-3, 1)[None, :]
    return flat[np.maximum(index, 4 * first[:, None])]
