"""`--methods expert`: the scripted demonstrators as a batched policy.

It follows the runtime policy protocol (docs/interfaces.md) with two additions the rollout
reads: `privileged` (reset also receives each row's task, which the demonstrators observe
directly) and `done` (rows whose demonstrator has finished; their trials end there, as a
`tfs collect` episode does). Each row's demonstrator sees what `Recorder` gives it: the
wrench sample taken at the frame's instant (the last of the observation's four).
"""

from __future__ import annotations

import time

import numpy as np

from tfs_cli.sim.actions import action_from_command
from tfs_cli.sim.loop import Frame
from tfs_cli.sim.registry import make_expert


class ExpertPolicy:
    needs_rgb = False
    privileged = True

    def __init__(self, frame_hz: int):
        self.frame_hz = frame_hz
        self.experts: list = []
        self.done = np.zeros(0, bool)
        self.last_latency = (0.0, False)

    def reset(self, seeds: list[int], tasks: list) -> None:
        """One demonstrator per row, for the row's task (after its reset)."""
        self.experts = [make_expert(task, self.frame_hz) for task in tasks]
        self.done = np.zeros(len(tasks), bool)

    def act(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        """(B, 7) float32 actions; updates `done`."""
        start = time.perf_counter()
        actions = np.empty((len(self.experts), 7), np.float32)
        for b, expert in enumerate(self.experts):
            state = observation["state"][b]
            frame = Frame(time=0.0, rgb=None, tactile=observation["tactile"][b], state=state,
                          wrench=observation["wrench"][b, -1:], wrench_time=np.zeros(1))
            pos, rot, width = expert.act(frame)
            actions[b] = action_from_command(pos, rot, width, state)
            self.done[b] = expert.done
        self.last_latency = (time.perf_counter() - start, False)
        return actions
