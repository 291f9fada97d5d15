"""What the pipeline's outputs in its working folder show: how far a run folder trained, whether it
is complete or continues, how many successful episodes a dataset and how many trials a results
folder hold."""

from __future__ import annotations

import json
from pathlib import Path

from tfs_cli.data.manifest import MANIFEST, Manifest
from tfs_cli.workspace import METRICS, MODEL, STATE, TRIALS, Workspace

WORKSPACE = Workspace()              # relative: the pipeline runs in its working folder


def successes(folder: Path) -> int:
    """The successful episodes a dataset folder holds (0 without a manifest)."""
    if not (folder / MANIFEST).exists():
        return 0
    return sum(e.success for e in Manifest.load(folder).episodes)


def done_steps(folder: Path | None) -> int:
    """The last step a run folder's metrics.jsonl logged (0 without one); reads only the file's tail."""
    metrics = folder / METRICS if folder is not None else None
    if metrics is None or not metrics.exists():
        return 0
    try:
        with metrics.open("rb") as f:
            f.seek(max(0, metrics.stat().st_size - 4096))
            lines = [line for line in f.read().decode(errors="replace").splitlines() if line.strip()]
        return int(json.loads(lines[-1])["step"]) if lines else 0
    except (OSError, ValueError, KeyError):
        return 0


def resumable_steps(folder: Path | None) -> int:
    """The steps a run would not train again: its logged steps where it holds weights or a training
    state to continue from, else 0 (a folder restored with only its records trains from the start)."""
    if folder is None or not ((folder / STATE).exists() or (folder / MODEL).exists()):
        return 0
    return done_steps(folder)


def run_complete(folder: Path, steps: int) -> bool:
    """Whether the run folder holds its weights after `steps` training steps."""
    return (folder / MODEL).exists() and done_steps(folder) >= steps


def resumes(folder: Path, steps: int) -> bool:
    """Whether a training of `steps` steps continues the run in `folder` (a training state, not complete)."""
    return (folder / STATE).exists() and not run_complete(folder, steps)


def trials_recorded(folder: Path) -> int:
    """The trial records a results folder holds."""
    trials = folder / TRIALS
    return sum(1 for line in trials.read_text().splitlines() if line.strip()) if trials.exists() else 0
