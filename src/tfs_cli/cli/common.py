"""Options and checks shared by the command groups."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from tfs_cli.errors import TfsError

Preset = Annotated[str, typer.Option("--preset", help="Preset name (test, cpu, paper) or a YAML file.")]
Overrides = Annotated[list[str], typer.Option("--set", help="Override a preset key, e.g. --set sim.camera.width=128 "
                                              "(repeatable).")]
Seed = Annotated[int, typer.Option("--seed", help="Random seed; the same seed gives bit-identical arrays.")]
# the training commands'
TrainingData = Annotated[list[Path], typer.Option("--data", help="A training store (.h5) or dataset folders (default: "
                                                  "data/store.h5 over every dataset under data/).")]
Resume = Annotated[bool, typer.Option("--resume", help="Continue the run in --out from its last checkpoint.")]
Device = Annotated[str, typer.Option("--device", help="auto, cpu, cuda or mps.")]


def store_file(path: Path) -> Path:
    """`path` when it is a training store; else one line saying what it is and how to make one."""
    import h5py

    if not path.is_file():
        raise TfsError(f"{path} does not exist: build it with `tfs convert DATASETS --to store --out {path}`")
    try:
        with h5py.File(path, "r", locking=False) as f:
            store, episode = "episodes" in f and "frames" in f, "time/frame" in f
    except OSError:
        raise TfsError(f"{path} is not an HDF5 file: give a training store built with "
                       "`tfs convert DATASETS --to store --out store.h5`") from None
    if episode:
        dataset = path.parent.parent if path.parent.name == "episodes" else path.parent
        raise TfsError(f"{path} is an episode file, not a training store: build one with "
                       f"`tfs convert {dataset} --to store --out store.h5` and pass --data store.h5, "
                       f"or pass the dataset folder --data {dataset}")
    if not store:
        raise TfsError(f"{path} is not a training store: build one with `tfs convert DATASETS --to store --out {path}`")
    return path
