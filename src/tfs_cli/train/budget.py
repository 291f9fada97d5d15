"""How long a policy trains: the preset's `train_policy.steps`, raised where that many steps would pass over the
setting's training frames fewer than `train_policy.min_epochs` times (docs/benchmark.md#the-cpu-protocol).

An epoch is one pass over the training frames (a sample starts at every frame), so `frames / batch` steps; a fixed
step budget gives a setting with twice the frames (a perturbation setting trains on its recovery demos and its
nominal task's demos) half the passes."""

from __future__ import annotations

import math


def training_tasks(setting: str) -> list[str]:
    """The task settings a policy for `setting` trains on: perturbation settings add their
    nominal task (nominal plus recovery demonstrations, as in the paper)."""
    return [setting, setting.removesuffix("_p")] if setting.endswith("_p") else [setting]


def policy_steps(cfg: dict, frames: int) -> int:
    """Training steps for `frames` training frames; `cfg`: the preset's `train_policy` section."""
    return max(cfg["steps"], math.ceil(cfg["min_epochs"] * frames / cfg["batch"]))


def expected_frames(settings: list[str], pipe: dict, rates: dict) -> int:
    """The training frames a pipeline will hold for a policy of these task settings before its store exists: each
    setting's `pipeline.episodes` at the calibration's episode length, less the held-out share."""
    return round(sum(pipe["episodes"] * rates["episode"][s]["frames"] for s in settings) * (1 - pipe["valid_ratio"]))
