"""FoAR's reactive run-time rule.

Every control step the runtime evaluates φ on the current histories (at a re-planning step, the φ
the new chunk was conditioned on). The rule: when φ > 0.5 (contact predicted within the next F
frames) while the newest frame's wrench shows none (every sample below both `baselines.foar`
thresholds), the executed action's position delta moves `baselines.foar.shift` metres along d,
the unit direction of the chunk's planned translation (the mean of its L position deltas), so the
tool goes to meet the contact it expects; a chunk whose mean delta is under STILL plans no motion
and is never shifted. `last_contact` (B,) holds φ and `last_shift` (B,) whether the rule fired, per step.
"""

from __future__ import annotations

import numpy as np
import torch

from tfs_cli.methods.foar.model import FoAR, in_contact
from tfs_cli.runtime.chunk import ChunkRuntime

STILL = 1e-4        # m, a chunk's mean position delta below which it has no motion direction
PREDICTED = 0.5     # φ above which contact is predicted


def motion_direction(chunk: np.ndarray) -> np.ndarray:
    """(B, L, 7) chunk → (B, 3) unit direction of its mean position delta; zeros where that is under STILL."""
    mean = chunk[:, :, :3].mean(axis=1)
    norm = np.linalg.norm(mean, axis=1, keepdims=True)
    return np.where(norm > STILL, mean / np.maximum(norm, STILL), 0.0)


def reactive_shift(action: np.ndarray, phi: np.ndarray, felt: np.ndarray, direction: np.ndarray,
                   shift: float) -> tuple[np.ndarray, np.ndarray]:
    """action (B, 7), φ (B,), felt (B,) bool (contact measured), direction (B, 3) unit or zero, shift (m)
    → (the action with shift·direction added to its position delta where the rule fires, fired (B,) bool)."""
    fired = (phi > PREDICTED) & ~felt & direction.any(axis=1)
    out = action.copy()
    out[:, :3] += shift * fired[:, None] * direction
    return out, fired


class FoarRuntime(ChunkRuntime):
    """`ChunkRuntime` with FoAR's reactive rule applied to every executed action."""

    model: FoAR

    def reset(self, seeds: list[int]) -> None:
        super().reset(seeds)
        self.direction: np.ndarray | None = None
        self.last_contact: np.ndarray | None = None
        self.last_shift: np.ndarray | None = None

    def plan(self, inputs: dict[str, torch.Tensor]) -> np.ndarray:
        chunk = super().plan(inputs)
        self.direction = motion_direction(chunk)
        return chunk

    def step_action(self, k: int, observation: dict[str, np.ndarray]) -> np.ndarray:
        model = self.model
        if k == 0:
            phi = model.last_contact
        else:
            phi = model.contact({name: v.to(self.device) for name, v in self.history.inputs().items()})
        self.last_contact = phi.float().cpu().numpy()
        wrench = torch.from_numpy(np.ascontiguousarray(observation["wrench"], np.float32))
        felt = in_contact(wrench, model.force_threshold, model.torque_threshold).numpy()
        action, self.last_shift = reactive_shift(super().step_action(k, observation), self.last_contact, felt,
                                                 self.direction, model.shift)
        return action
