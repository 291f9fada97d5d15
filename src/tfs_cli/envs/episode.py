"""One env episode: the bench's trial simulation (`bench.rollout.Row`) plus what Gymnasium adds —
the reward, the two end flags and the info dict.

The row is built, observed and stepped exactly as a bench row, so its observations, end
conditions and failure reasons are the bench's. Once it has ended it is no longer simulated: a
step returns its last observation again (copied), reward 0 and the same flags, as an ended row
of a bench batch keeps showing the policy its last observation.
"""

from __future__ import annotations

import numpy as np

from tfs_cli.bench.rollout import CameraPool, Row


class EnvEpisode:
    """The episode of `seed` (the bench's seed: task draw, sensor noise, perturbation) at frame 0."""

    def __init__(self, spec: dict, sim_cfg: dict, seed: int, rgb: bool, cameras: CameraPool | None, index: int = 0):
        self.rgb = rgb
        self.row = Row(index, 0, seed, spec, sim_cfg, cameras if rgb else None, keep=False)
        if self.row.observe(rgb):
            raise RuntimeError(f"seed {seed} cannot start: {self.row.outcome.result.failure}")
        self.ended = False
        self.score = float(self.row.task.score)      # the completion score after the last frame, [0, 1]

    @property
    def observation(self) -> dict[str, np.ndarray]:
        """The current observation; a copy once the episode has ended (the caller may keep each one)."""
        observation = self.row.observation
        return {k: v.copy() for k, v in observation.items()} if self.ended else observation

    @property
    def terminated(self) -> bool:
        """Ended by success or by a failure (non-finite action, unstable simulation, simulation error)."""
        return self.ended and self.row.outcome.result.failure != "timeout"

    @property
    def truncated(self) -> bool:
        """Ended at the task's horizon."""
        return self.ended and self.row.outcome.result.failure == "timeout"

    def step(self, action: np.ndarray) -> float:
        """Run one frame with the 7-D `action` and observe the next; the reward is the score's increase."""
        if self.ended:
            return 0.0
        before = self.score
        self.ended = self.row.step(np.asarray(action, np.float64).reshape(7), False) or self.row.observe(self.rgb)
        self.score = float(self.row.task.score)
        return self.score - before

    def info(self) -> dict:
        """score in [0, 1], stage, success, failure ("" while running, else the bench's reason) and, once
        they happen, the perturbation's start and recovery times (s)."""
        task, result = self.row.task, self.row.outcome.result
        info = {"score": self.score, "stage": int(task.stage), "success": result.success,
                "failure": result.failure}
        if task.events:
            info["perturbation_time"] = float(task.events[0].time)
            if task.events[0].recovery_time is not None:
                info["recovery_time"] = float(task.events[0].recovery_time)
        return info
