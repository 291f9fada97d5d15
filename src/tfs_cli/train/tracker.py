"""Experiment trackers beside metrics.jsonl (which stays the record): TensorBoard event files or a
Weights & Biases run, chosen by a training section's `log` key (`none`, `tensorboard`, `wandb`;
`tfs train ... --log`). Each logged record — step, losses, learning rate, validation figures —
goes to the tracker as scalars at its step. TensorBoard writes `<run>/tensorboard/`; W&B runs
offline unless `WANDB_MODE` says otherwise (no account, no network: `wandb sync <run>/wandb/...`
uploads it later), in `<run>/wandb/`, under one id per run folder so a resumed run continues it."""

from __future__ import annotations

import hashlib
import math
import os
from pathlib import Path
from typing import Protocol

from tfs_cli.config import TRACKERS
from tfs_cli.errors import TfsError


class Tracker(Protocol):
    def log(self, record: dict) -> None: ...
    def close(self) -> None: ...


def _scalars(record: dict) -> dict[str, float]:
    """The record's finite numbers but its step."""
    return {key: float(value) for key, value in record.items()
            if key != "step" and isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(value)}


class TensorBoard:
    """Event files in `folder/tensorboard`; a resumed run drops the events after its start step (a killed
    run may have written some that metrics.jsonl, cut back to its checkpoint, no longer holds)."""

    def __init__(self, folder: Path, start: int):
        from torch.utils.tensorboard import SummaryWriter

        self.writer = SummaryWriter(str(folder / "tensorboard"), purge_step=start + 1 if start else None)

    def log(self, record: dict) -> None:
        for key, value in _scalars(record).items():
            self.writer.add_scalar(key, value, record["step"])

    def close(self) -> None:
        self.writer.close()


class Wandb:
    """A W&B run in `folder/wandb`, offline unless WANDB_MODE is set, its id fixed by the folder."""

    def __init__(self, folder: Path, config: dict):
        import wandb

        run_id = hashlib.sha1(str(folder.resolve()).encode()).hexdigest()[:16]
        self.run = wandb.init(project=os.environ.get("WANDB_PROJECT", "tfs"), name=folder.name, id=run_id,
                              dir=str(folder), config=config, resume="allow",
                              mode=os.environ.get("WANDB_MODE", "offline"))

    def log(self, record: dict) -> None:
        self.run.log(_scalars(record), step=record["step"])

    def close(self) -> None:
        self.run.finish()


def open_tracker(name: str, folder: Path, config: dict, start: int) -> Tracker | None:
    """The tracker called `name` for the run in `folder` resumed at step `start` (None for `none`);
    a tracker whose package is missing is one error line naming the extra to install (the extra, the
    package and the tracker share the name)."""
    if name not in TRACKERS:
        raise TfsError(f"unknown tracker {name!r}: use one of {', '.join(TRACKERS)}")
    if name == "none":
        return None
    try:
        return TensorBoard(folder, start) if name == "tensorboard" else Wandb(folder, config)
    except ImportError:
        raise TfsError(f"--log {name} needs the {name} package: pip install 'tfs-cli[{name}]'") from None
