"""The reference methods at run time: what a benchmark column scores without closed-loop skill
(docs/benchmark.md, "Reference rows"). `zero` holds the pose, `mean` sends the training demos'
mean action every frame, `replay` plays one training demo's actions open-loop. They follow the
runtime protocol (docs/interfaces.md), read no image and need no torch.

`mean` and `replay` read the run folder `tfs_cli.train.reference` fits: `model.safetensors` holds
mean: `mean` (7,) float32; replay: `actions` (N, T, 7) float32 zero-padded, `lengths` (N,) int64, one
row per training episode in the store's order. `zero` has no run folder.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import yaml
from safetensors.numpy import load_file

from tfs_cli.errors import TfsError
from tfs_cli.inputs import ACTION_DIM
from tfs_cli.vocabulary import MEAN, REPLAY, ZERO
from tfs_cli.workspace import CONFIG, MODEL

WIDTH = 6           # the gripper channel of an action (absolute width, m)


class ReferencePolicy:
    """The runtime protocol around a subclass's `actions()` (B, 7); `steps` counts the calls since `reset`."""

    needs_rgb = False

    def __init__(self):
        self.seeds: list[int] = []
        self.steps = 0
        self.last_latency: tuple[float, bool] = (0.0, False)

    def reset(self, seeds: list[int]) -> None:
        self.seeds, self.steps = [int(s) for s in seeds], 0

    def act(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        """(B, 7) float32 actions; only the batch size of `observation` is read."""
        start = time.perf_counter()
        rows = len(observation["state"])
        if rows != len(self.seeds):
            raise ValueError(f"observation holds {rows} rows, reset() was given {len(self.seeds)} seeds")
        actions = self.actions()
        self.steps += 1
        self.last_latency = (time.perf_counter() - start, False)
        return actions


class ZeroPolicy(ReferencePolicy):
    """Hold still: no change of the TCP pose and gripper width 0, the command every task starts
    under (the gripper closed on the tool, its force limited) and the experts hold with."""

    def actions(self) -> np.ndarray:
        return np.zeros((len(self.seeds), ACTION_DIM), np.float32)


class MeanPolicy(ReferencePolicy):
    """The training demos' mean action `mean` (7,) on every row and frame."""

    def __init__(self, mean: np.ndarray):
        super().__init__()
        self.mean = np.asarray(mean, np.float32).reshape(ACTION_DIM)

    def actions(self) -> np.ndarray:
        return np.tile(self.mean, (len(self.seeds), 1))


class ReplayPolicy(ReferencePolicy):
    """Row b replays demo `seeds[b] mod N` of `actions` (N, T, 7) frame by frame, whatever it
    observes; after the demo's `lengths` (N,) frames it holds the pose at the demo's last width."""

    def __init__(self, actions: np.ndarray, lengths: np.ndarray):
        super().__init__()
        self.demo_actions = np.asarray(actions, np.float32)
        self.lengths = np.asarray(lengths, np.int64)
        self.demos = np.zeros(0, np.int64)

    def reset(self, seeds: list[int]) -> None:
        super().reset(seeds)
        self.demos = np.asarray(self.seeds, np.int64) % len(self.lengths)

    def actions(self) -> np.ndarray:
        lengths = self.lengths[self.demos]
        actions = self.demo_actions[self.demos, np.minimum(self.steps, lengths - 1)].copy()
        actions[self.steps >= lengths, :WIDTH] = 0.0
        return actions


def load_reference(method: str, folder: Path) -> ReferencePolicy:
    """The runtime policy of a reference method: `zero` at once, `mean` or `replay` from its run folder."""
    if method == ZERO:
        return ZeroPolicy()
    folder = Path(folder)
    config = folder / CONFIG
    if not (folder / MODEL).is_file() or not config.is_file():
        raise TfsError(f"{folder} holds no {method} run: make it with `tfs train policy --method {method} "
                       f"--task {folder.name} --out {folder}`")
    found = (yaml.safe_load(config.read_text()) or {}).get("model")
    if found != method:
        raise TfsError(f"{folder} holds a {found} run, not {method}: pass the {method} run folder")
    tensors = load_file(str(folder / MODEL))
    if method == MEAN:
        return MeanPolicy(tensors["mean"])
    if method == REPLAY:
        return ReplayPolicy(tensors["actions"], tensors["lengths"])
    raise TfsError(f"{method!r} is not a reference method: use {ZERO}, {MEAN} or {REPLAY}")
