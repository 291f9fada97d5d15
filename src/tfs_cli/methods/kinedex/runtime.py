"""KineDex at run time: the chunk of the diffusion policy plus a force loop along the tool axis.

At control step k of a chunk planned at frame t, with F̂ the forecast normal force of frame t+k and F
the measured one (−F_z, the mean of the frame's four 120 Hz samples), an integral admittance law moves
the commanded position along the TCP z axis (the tool axis, positive toward the contact):

    o_k = clip(o_{k−1} + g·(F̂ − F)/K, −o_max, o_max),    position action += o_k·z_tcp

K is the impedance controller's translational stiffness (a target d metres into a surface presses with
≈ K·d), so g is the fraction of the force gap closed per control step; o persists across chunks and
restarts at zero with every episode.
"""

from __future__ import annotations

import numpy as np
import torch

from tfs_cli.methods.kinedex.model import FORCE_AXIS, KineDex
from tfs_cli.runtime.chunk import ChunkRuntime
from tfs_cli.sim.actions import rotation_from_6d


def tool_axis(state: np.ndarray) -> np.ndarray:
    """(B, 17) states → (B, 3) TCP z axes: the third column of the rotation whose first two columns
    are state[:, 3:9]."""
    return rotation_from_6d(state[:, 3:9])[..., 2]


class ForceLoop:
    """The integral admittance law above for B rows: gain g (per step), stiffness K (N/m), limit o_max (m)."""

    def __init__(self, gain: float, stiffness: float, limit: float):
        self.gain, self.stiffness, self.limit = gain, stiffness, limit
        self.offset = np.zeros(0)

    def reset(self, rows: int) -> None:
        self.offset = np.zeros(rows)

    def update(self, predicted: np.ndarray, measured: np.ndarray) -> np.ndarray:
        """(B,) forecast and measured normal force (N) → (B,) offset along the tool axis (m)."""
        step = self.gain * (np.asarray(predicted, float) - np.asarray(measured, float)) / self.stiffness
        self.offset = np.clip(self.offset + step, -self.limit, self.limit)
        return self.offset


class KineDexRuntime(ChunkRuntime):
    """`ChunkRuntime` whose executed actions carry the force loop's offset; `forces` (B, L) holds the
    current chunk's forecast normal force (N)."""

    def __init__(self, model: KineDex, execute: int, wm=None, vision=None, device: str = "cpu"):
        super().__init__(model, execute, wm, vision, device)
        control = model.force_control
        self.loop = ForceLoop(control["force_gain"], control["stiffness"], control["force_limit"])
        self.forces: np.ndarray | None = None

    def reset(self, seeds: list[int]) -> None:
        super().reset(seeds)
        self.loop.reset(len(seeds))
        self.forces = None

    def plan(self, inputs: dict[str, torch.Tensor]) -> np.ndarray:
        inputs = {k: v.to(self.device) for k, v in inputs.items()}
        actions, forces = self.model.sample_with_force(inputs, noise=self.noise().to(self.device))
        self.forces = forces.float().cpu().numpy()
        return actions.float().cpu().numpy()

    def step_action(self, k: int, observation: dict[str, np.ndarray]) -> np.ndarray:
        measured = -np.asarray(observation["wrench"], float)[:, :, FORCE_AXIS].mean(1)
        offset = self.loop.update(self.forces[:, k], measured)
        action = self.executed(self.chunk[:, k], observation)
        action[:, :3] += (offset[:, None] * tool_axis(np.asarray(observation["state"], float))).astype(np.float32)
        return action
