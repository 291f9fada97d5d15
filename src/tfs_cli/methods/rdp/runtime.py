"""RDP at run time, slow–fast: the latent diffusion policy samples a chunk latent every n steps (the
base class's re-planning); at every control step the GRU decoder re-decodes the chunk with the fast
feedback of the frames seen since (the current one included) and the step's action is executed.
The decoder is causal, so re-decoding from the chunk start equals decoding the new step alone."""

from __future__ import annotations

import numpy as np
import torch

from tfs_cli.methods.rdp.model import RDP
from tfs_cli.runtime.chunk import ChunkRuntime


class RDPRuntime(ChunkRuntime):
    """`chunk` (B, L, 7) holds, in the model's action frame, the executed actions up to the current
    step and the plan decoded with the re-planning frame's feedback held after it."""

    def __init__(self, model: RDP, execute: int, wm=None, vision=None, device: str = "cpu"):
        super().__init__(model, execute, wm, vision, device)
        self.latent: torch.Tensor | None = None
        self.feedback: list[torch.Tensor] = []

    def plan(self, inputs: dict[str, torch.Tensor]) -> np.ndarray:
        inputs = {k: v.to(self.device) for k, v in inputs.items()}
        self.latent = self.model.sample_latent(inputs, noise=self.noise().to(self.device))
        self.feedback = []
        return self.model.decode(self.latent, self.model.chunk_feedback(inputs)).float().cpu().numpy()

    def step_action(self, k: int, observation: dict[str, np.ndarray]) -> np.ndarray:
        frame = torch.from_numpy(np.ascontiguousarray(observation[self.model.feedback], np.float32))
        self.feedback.append(self.model.frame_feedback(frame.to(self.device)))
        action = self.model.decode(self.latent, torch.stack(self.feedback, dim=1))[:, -1].float().cpu().numpy()
        self.chunk[:, k] = action
        return self.executed(action, observation)
