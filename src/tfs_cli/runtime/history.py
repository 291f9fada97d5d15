"""Run-time histories: the frames a policy reads, kept per environment and padded at an episode's start by
repeating its first frame, exactly as training windows are (`tfs_cli.inputs`)."""

from __future__ import annotations

import numpy as np
import torch

from tfs_cli.inputs import InputSpec, batch_layout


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
        return {name: torch.from_numpy(np.ascontiguousarray(batch_layout(name, np.stack(frames, axis=1))))
                for name, frames in self.frames.items()}
