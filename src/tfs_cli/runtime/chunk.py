"""The runtime policy every method shares (docs/interfaces.md): `reset(seeds)` and
`act(observation) -> (B, 7)` for B environments stepped together, holding its own histories,
running the frozen world model and vision encoder on each new frame, re-planning a chunk of L
actions every n steps, and returning the next action of the current chunk. A chunk learned in
`action_frame` "chunk" holds targets relative to the TCP measured at its re-planning frame; each is
returned relative to the TCP measured now, the convention the controller and the bench take.

    policy = load_policy(Path("runs/policy/tacforesight/wiping"))       # tfs_cli.methods.load
    policy.reset(seeds=[0])
    action = policy.act({"rgb": rgb[None], "tactile": tactile[None], "wrench": wrench[None], "state": state[None]})
"""

from __future__ import annotations

import time

import numpy as np
import torch

from tfs_cli.inputs import ACTION_DIM
from tfs_cli.nets.chunk import ChunkPolicy
from tfs_cli.runtime.history import History
from tfs_cli.sim.actions import absolute_targets, relative_actions, tcp_pose


class ChunkRuntime:
    """Closed-loop execution of a `ChunkPolicy`. `wm` is a `StreamingWM` when the method reads
    world-model latents; `vision` the frozen encoder whose cached features the model trained on.
    Subclasses (methods with a reactive inner loop) override `plan` or `step_action`."""

    def __init__(self, model: ChunkPolicy, execute: int, wm=None, vision=None, device: str = "cpu"):
        self.model, self.execute, self.wm, self.vision = model.eval(), execute, wm, vision
        self.device = torch.device(device)
        self.spec = model.spec
        self.history = History(self.spec)
        self.needs_rgb = bool(self.spec.rgb or self.spec.vision)
        self.generators: list[torch.Generator] = []
        self.chunk: np.ndarray | None = None
        self.anchor: tuple[np.ndarray, np.ndarray] | None = None   # TCP pose (B, 3), (B, 3, 3) at re-planning
        self.zhat: torch.Tensor | None = None              # the last forecast (B, H, D), made at re-planning
        self.steps = 0
        self.last_latency: tuple[float, bool] = (0.0, False)

    def reset(self, seeds: list[int]) -> None:
        """Start new episodes in len(seeds) environments; row b's sampling noise comes from seeds[b]."""
        self.generators = [torch.Generator().manual_seed(int(seed)) for seed in seeds]
        self.history.reset()
        if self.wm is not None:
            self.wm.reset()
        self.chunk, self.steps = None, 0

    @torch.inference_mode()
    def act(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        """observation: rgb (B, H, W, 3) uint8, tactile (B, 2, 35, 20, 3), wrench (B, 4, 6), state (B, 17)."""
        start = time.perf_counter()
        if len(observation["state"]) != len(self.generators):
            raise ValueError(f"observation holds {len(observation['state'])} rows, reset() was given "
                             f"{len(self.generators)} seeds")
        self.history.push(self.frame_values(observation))
        replan = self.steps % self.execute == 0
        if replan:
            self.anchor = tcp_pose(observation["state"])
            self.chunk = self.plan(self.history.inputs())
        action = self.step_action(self.steps % self.execute, observation)
        self.steps += 1
        self.last_latency = (time.perf_counter() - start, replan)
        return action

    def frame_values(self, observation: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """The newest frame of every stream the model reads, computing latents and features."""
        values = {k: observation[k] for k in ("state", "rgb", "tactile", "wrench") if k in observation}
        if self.wm is not None:
            tactile = torch.from_numpy(np.ascontiguousarray(observation["tactile"], np.float32)).to(self.device)
            wrench = torch.from_numpy(np.ascontiguousarray(observation["wrench"], np.float32)).to(self.device)
            values["z"] = self.wm.observe(tactile, wrench).cpu().numpy()
        if self.spec.vision:
            rgb = torch.from_numpy(np.ascontiguousarray(observation["rgb"])).to(self.device)
            values["vision"] = self.vision(rgb).cpu().numpy()
        return values

    def noise(self) -> torch.Tensor:
        """(B, L, 7) initial samples, row b from its own generator."""
        return torch.stack([torch.randn(self.spec.actions, ACTION_DIM, generator=g) for g in self.generators])

    def plan(self, inputs: dict[str, torch.Tensor]) -> np.ndarray:
        """A new chunk (B, L, 7) from the histories."""
        inputs = {k: v.to(self.device) for k, v in inputs.items()}
        if self.wm is not None:
            self.zhat = inputs["zhat"] = self.wm.predict()
        return self.model.sample(inputs, noise=self.noise().to(self.device)).float().cpu().numpy()

    def step_action(self, k: int, observation: dict[str, np.ndarray]) -> np.ndarray:
        """The action (B, 7) executed k steps after the last re-planning."""
        return self.executed(self.chunk[:, k], observation)

    def executed(self, planned: np.ndarray, observation: dict[str, np.ndarray]) -> np.ndarray:
        """Chunk actions (B, 7) in the model's `action_frame` → actions relative to the TCP of
        `observation["state"]` (B, 17), as executed."""
        if self.spec.action_frame == "step":
            return planned.astype(np.float32)
        pos, rot, width = absolute_targets(planned, *self.anchor)
        return relative_actions(pos, rot, width, *tcp_pose(observation["state"]))
