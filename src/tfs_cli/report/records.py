"""Load benchmark trial records (`results/<name>/trials.jsonl`) from one or more folders and merge them.

Merging: records are keyed by (method, setting, training seed, trial). A later record with the same key replaces
the earlier one — later lines of a file replace earlier lines (a resumed benchmark re-recording a
trial), and later folders on the command line replace earlier folders. No trial is counted twice;
every replacement is reported as a warning.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from tfs_cli.errors import TfsError
from tfs_cli.trials import failure_class, read_records
from tfs_cli.vocabulary import PERTURBED
from tfs_cli.workspace import TRIALS


@dataclass(frozen=True)
class Trial:
    """One finished benchmark trial: the fields the report uses."""

    method: str
    setting: str
    trial: int
    seed: int
    score: float
    success: bool
    recovery_time: float | None = None
    perturbation_time: float | None = None
    episode_frames: int | None = None
    latency_ms: dict = field(default_factory=dict)
    replan_latency_ms: dict = field(default_factory=dict)
    failure_class: str = ""                        # tfs_cli.trials.FAILURE_CLASSES
    timeline: dict | None = field(default=None, compare=False)
    train_seed: int = 0                            # the policy's training seed (0 also: none, or not recorded)

    @property
    def key(self) -> tuple[str, str, int, int]:
        return self.method, self.setting, self.train_seed, self.trial

    @property
    def pair(self) -> tuple[int, int]:
        """What matches two methods' trials in a paired test: the training seed, then the bench seed."""
        return self.train_seed, self.seed


@dataclass
class Records:
    """Merged trials plus the warnings met while reading them."""

    trials: list[Trial]
    warnings: list[str]


def _latency(value: dict | None) -> dict:
    return {k: float(v) for k, v in (value or {}).items() if v is not None}


def as_trial(record: dict) -> Trial:
    """The fields the report uses of a checked record (`tfs_cli.trials.read_records`)."""
    return Trial(method=record["method"], setting=record["setting"], trial=record["trial"], seed=record["seed"],
                 score=float(record["score"]), success=record["success"],
                 recovery_time=None if record.get("recovery_time") is None else float(record["recovery_time"]),
                 perturbation_time=None if record.get("perturbation_time") is None else float(record["perturbation_time"]),
                 episode_frames=record.get("episode_frames"), latency_ms=_latency(record.get("latency_ms")),
                 replan_latency_ms=_latency(record.get("replan_latency_ms")),
                 failure_class=record.get("failure_class") or failure_class(record, 0.0, record["setting"] in PERTURBED),
                 timeline=record.get("timeline"), train_seed=record.get("train_seed") or 0)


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
    merged: dict[tuple[str, str, int, int], Trial] = {}
    warnings: list[str] = []
    replaced = 0
    for path in paths:
        file = trials_file(path)
        records, notes = read_records(file)
        trials = [as_trial(r) for r in records]
        warnings += notes
        if not trials:
            warnings.append(f"{file} holds no trial records yet")
        for trial in trials:
            replaced += trial.key in merged
            merged[trial.key] = trial
    if replaced:
        warnings.append(f"{replaced} records replaced by later ones with the same (method, setting, training seed, trial)")
    return Records(list(merged.values()), warnings)
