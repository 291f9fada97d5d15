"""Options shared by the command groups."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

Preset = Annotated[str, typer.Option("--preset", help="Preset name (test, cpu, paper) or a YAML file.")]
Overrides = Annotated[list[str], typer.Option("--set", help="Override a preset key, e.g. --set sim.camera.width=128 "
                                              "(repeatable).")]
Log = Annotated[str, typer.Option("--log", help="Also send the metrics to an experiment tracker: tensorboard "
                                  "(<out>/tensorboard) or wandb (<out>/wandb, offline unless WANDB_MODE is set); "
                                  "metrics.jsonl is written either way (default: the preset's train_*.log).")]


def with_log(overrides: list[str] | None, section: str, log: str | None) -> list[str]:
    """The --set overrides with `--log` as the training section's `log` key (the preset validates it)."""
    return [*(overrides or []), *([f"{section}.log={log}"] if log else [])]


Seed = Annotated[int, typer.Option("--seed", help="Random seed; the same seed gives bit-identical arrays.")]
# the training commands'
TrainingData = Annotated[list[Path], typer.Option("--data", help="A training store (.h5) or dataset folders (default: "
                                                  "data/store.h5 over every dataset under data/).")]
Resume = Annotated[bool, typer.Option("--resume", help="Continue the run in --out from its last checkpoint.")]
Device = Annotated[str, typer.Option("--device", help="auto, cpu, cuda or mps.")]
