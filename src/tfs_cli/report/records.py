"""Load benchmark trial records (`results/<name>/trials.jsonl`, `tfs_cli.trials.TrialRecord`s, each with
its failure class: `classed`) from one or more folders and merge them.

Merging: records are keyed by (method, setting, training seed, trial). A later record with the same key replaces
the earlier one — later lines of a file replace earlier lines (a resumed benchmark re-recording a
trial), and later folders on the command line replace earlier folders. No trial is counted twice;
every replacement is reported as a warning.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

from tfs_cli.errors import TfsError
from tfs_cli.trials import TrialRecord, failure_class, read_records
from tfs_cli.vocabulary import PERTURBED
from tfs_cli.workspace import TRIALS


@dataclass
class Records:
    """Merged trials plus the warnings met while reading them."""

    trials: list[TrialRecord]
    warnings: list[str]


def classed(record: TrialRecord) -> TrialRecord:
    """`record` with its failure class: one written before the field is classed as far as its fields allow."""
    if record.failure_class:
        return record
    return replace(record, failure_class=failure_class(record, 0.0, record.setting in PERTURBED))


def trials_file(path: Path) -> Path:
    """The trials.jsonl of a results folder (or the file itself)."""
    if not path.exists():
        raise TfsError(f"{path} does not exist: give a results folder the benchmark wrote, e.g. results/latest")
    if path.is_dir():
        file = path / TRIALS
        if not file.is_file():
            raise TfsError(f"{path} holds no trials.jsonl: give a results folder the benchmark wrote (results/<name>/)")
        return file
    if path.suffix == ".json":
        raise TfsError(f"{path} is a JSON file, not a results folder: pass world-model evaluations with "
                       f"--wm-eval {path} (repeat --wm-eval for each file)")
    if path.suffix != ".jsonl":
        raise TfsError(f"{path} is not a results folder: give a folder holding trials.jsonl")
    return path


def load_records(paths: list[Path]) -> Records:
    """Read and merge the trials of several results folders (later ones win, see the module doc)."""
    merged: dict[tuple[str, str, int, int], TrialRecord] = {}
    warnings: list[str] = []
    replaced = 0
    for path in paths:
        file = trials_file(path)
        records, notes = read_records(file)
        trials = [classed(r) for r in records]
        warnings += notes
        if not trials:
            warnings.append(f"{file} holds no trial records yet")
        for trial in trials:
            replaced += trial.key in merged
            merged[trial.key] = trial
    if replaced:
        warnings.append(f"{replaced} records replaced by later ones with the same (method, setting, training seed, trial)")
    return Records(list(merged.values()), warnings)
