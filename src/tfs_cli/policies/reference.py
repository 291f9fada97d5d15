"""The reference methods: what a benchmark column scores without closed-loop skill
(docs/benchmark.md, "Reference rows"). `zero` holds the pose, `mean` sends the training demos'
mean action every frame, `replay` plays one training demo's actions open-loop. They follow the
runtime protocol (docs/interfaces.md), read no image and need no torch.

`mean` and `replay` are fitted, without gradient steps, from the training episodes a learned
method of the setting reads (`tfs train policy --method mean|replay --task S`) into a run folder:
`config.yaml` (method, tasks, store, the episodes' seeds) and `model.safetensors` — mean: `mean`
(7,) float32; replay: `actions` (N, T, 7) float32 zero-padded, `lengths` (N,) int64, one row per
training episode in the store's order. `zero` has no run folder.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import yaml
from safetensors.numpy import load_file, save_file

from tfs_cli.atomic import atomic_path
from tfs_cli.errors import TfsError
from tfs_cli.vocabulary import MEAN, REPLAY, ZERO

ACTION_DIM = 7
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


def fit_reference(method: str, store_path: Path, tasks: list[str] | None) -> tuple[dict[str, np.ndarray], dict]:
    """(tensors, meta) of `mean` or `replay` over the store's training episodes of `tasks` (all
    when None), selected as `tfs train policy` selects them; the validation split is not read."""
    from tfs_cli.data.store import TrainingStore
    from tfs_cli.train.policy import episode_split

    store = TrainingStore(store_path)
    try:
        episodes = episode_split(store, tasks)[0]
        demos = [store.episode("action", int(i)).astype(np.float32) for i in episodes]
        seeds = store.episodes["seed"][episodes]
    finally:
        store.close()
    if method == MEAN:
        tensors = {"mean": np.concatenate(demos).mean(0, dtype=np.float64).astype(np.float32)}
    else:
        lengths = np.array([len(d) for d in demos], np.int64)
        actions = np.zeros((len(demos), int(lengths.max()), ACTION_DIM), np.float32)
        for row, demo in zip(actions, demos, strict=True):
            row[: len(demo)] = demo
        tensors = {"actions": actions, "lengths": lengths}
    meta = {"tasks": tasks, "store": str(store_path), "episodes": {"train": len(demos), "valid": 0},
            "frames": int(sum(len(d) for d in demos)), "seeds": [int(s) for s in seeds]}
    return tensors, meta


def write_reference(method: str, store_path: Path, out: Path, tasks: list[str] | None) -> dict:
    """Fit `mean` or `replay` and write its run folder (config.yaml, then model.safetensors,
    each atomically); returns the config's meta."""
    tensors, meta = fit_reference(method, store_path, tasks)
    with atomic_path(out / "config.yaml") as tmp:
        tmp.write_text(yaml.safe_dump({"model": method, "meta": meta}, sort_keys=False))
    with atomic_path(out / "model.safetensors") as tmp:
        save_file(tensors, str(tmp))
    return meta


def load_reference(method: str, folder: Path) -> ReferencePolicy:
    """The runtime policy of a reference method: `zero` at once, `mean` or `replay` from its run folder."""
    if method == ZERO:
        return ZeroPolicy()
    folder = Path(folder)
    config = folder / "config.yaml"
    if not (folder / "model.safetensors").is_file() or not config.is_file():
        raise TfsError(f"{folder} holds no {method} run: make it with `tfs train policy --method {method} "
                       f"--task {folder.name} --out {folder}`")
    found = (yaml.safe_load(config.read_text()) or {}).get("model")
    if found != method:
        raise TfsError(f"{folder} holds a {found} run, not {method}: pass the {method} run folder")
    tensors = load_file(str(folder / "model.safetensors"))
    if method == MEAN:
        return MeanPolicy(tensors["mean"])
    if method == REPLAY:
        return ReplayPolicy(tensors["actions"], tensors["lengths"])
    raise TfsError(f"{method!r} is not a reference method: use {ZERO}, {MEAN} or {REPLAY}")
