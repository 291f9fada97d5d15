"""What of a policy's recipe depends on its setting (docs/benchmark.md#the-cpu-protocol): how long it trains — the
preset's `train_policy.steps`, raised where that many steps would pass over the setting's training frames fewer
than `train_policy.min_epochs` times — and whether its camera trains with the pose probe (`pose_weight`).

An epoch is one pass over the training frames (a sample starts at every frame), so `frames / batch` steps; a fixed
step budget gives a setting with twice the frames (a perturbation setting trains on its recovery demos and its
nominal task's demos) half the passes."""

from __future__ import annotations

import math

from tfs_cli.errors import TfsError
from tfs_cli.vocabulary import SETTINGS

TRAINED_CAMERAS = ("small_cnn", "resnet18")      # the encoders a policy trains with itself (nets/vision.py)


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


def pose_weight(vision: dict, tasks: list[str] | None) -> float:
    """The pose probe's weight for a policy of `tasks` (its setting first, `training_tasks`; None: every task):
    `policy.vision.pose_weight` where `policy.vision.pose_settings` names the setting or is empty (every setting)
    and the camera is one the policy trains, else 0. `vision`: the preset's `policy.vision`; a run recorded before either key existed has no probe."""
    settings = vision.get("pose_settings", [])
    unknown = sorted(set(settings) - set(SETTINGS))
    if unknown:
        raise TfsError(f"policy.vision.pose_settings names no setting {', '.join(unknown)}: use some of "
                       f"{', '.join(SETTINGS)}, or [] for every setting")
    applies = not settings or (tasks is not None and tasks[0] in settings)
    trained = vision.get("name", "small_cnn") in TRAINED_CAMERAS       # a frozen camera has no weights to teach
    return vision.get("pose_weight", 0.0) if applies and trained else 0.0
