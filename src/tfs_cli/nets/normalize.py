"""Normalisation kept inside a policy (as buffers, so it travels with the weights): actions
min–max to [−1, 1] (Diffusion Policy's convention), proprio and wrench by mean and std."""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

STAT_KEYS = ("action_min", "action_max", "state_mean", "state_std", "wrench_mean", "wrench_std")


class Normalizer(nn.Module):
    """`stats`: STAT_KEYS → per-channel lists (7 action, 17 state, 6 wrench channels)."""

    def __init__(self, stats: dict[str, list[float]]):
        super().__init__()
        for key in STAT_KEYS:
            self.register_buffer(key, torch.tensor(stats[key], dtype=torch.float32))

    def _span(self) -> tuple[torch.Tensor, torch.Tensor]:
        half = ((self.action_max - self.action_min) / 2).clamp_min(1e-6)
        return (self.action_max + self.action_min) / 2, half

    def action(self, action: torch.Tensor) -> torch.Tensor:
        middle, half = self._span()
        return (action - middle) / half

    def unaction(self, scaled: torch.Tensor) -> torch.Tensor:
        middle, half = self._span()
        return scaled.clamp(-1, 1) * half + middle

    def state(self, state: torch.Tensor) -> torch.Tensor:
        return (state - self.state_mean) / self.state_std.clamp_min(1e-6)

    def wrench(self, wrench: torch.Tensor) -> torch.Tensor:
        return (wrench - self.wrench_mean) / self.wrench_std.clamp_min(1e-6)


def compute_stats(action: np.ndarray, state: np.ndarray, wrench: np.ndarray) -> dict[str, list[float]]:
    """Statistics of the training rows: action (N, 7), state (N, 17), wrench (M, 6)."""
    return {"action_min": action.min(0).tolist(), "action_max": action.max(0).tolist(),
            "state_mean": state.mean(0).tolist(), "state_std": state.std(0).tolist(),
            "wrench_mean": wrench.mean(0).tolist(), "wrench_std": wrench.std(0).tolist()}
