"""Load benchmark trial records (`results/<name>/trials.jsonl`) from one or more folders and merge them.

Merging: records are keyed by (method, setting, trial). A later record with the same key replaces
the earlier one — later lines of a file replace earlier lines (a resumed benchmark re-recording a
trial), and later folders on the command line replace earlier folders. No trial is counted twice;
every replacement is reported as a warning.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from tfs_cli.errors import TfsError

SCHEMA = "docs/interfaces.md"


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
    episode_frames: int | None = None
    latency_ms: dict = field(default_factory=dict)
    replan_latency_ms: dict = field(default_factory=dict)

    @property
    def key(self) -> tuple[str, str, int]:
        return self.method, self.setting, self.trial


@dataclass
class Records:
    """Merged trials plus the warnings met while reading them."""

    trials: list[Trial]
    warnings: list[str]


def _fail(where: str, problem: str) -> TfsError:
    return TfsError(f"{where}: {problem}: fix or delete that line (one JSON trial record per line, see {SCHEMA})")


def _number(obj: dict, name: str, where: str, optional: bool = False) -> float | None:
    value = obj.get(name)
    if value is None and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise _fail(where, f"'{name}' must be a finite number, got {value!r}")
    return float(value)


def _integer(obj: dict, name: str, where: str, optional: bool = False) -> int | None:
    value = obj.get(name)
    if value is None and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, int):
        raise _fail(where, f"'{name}' must be an integer, got {value!r}")
    return value


def _latency(obj: dict, name: str, where: str) -> dict:
    value = obj.get(name) or {}
    if not isinstance(value, dict):
        raise _fail(where, f"'{name}' must be an object of milliseconds such as {{\"p50\": 1.1}}, got {value!r}")
    return {k: _number(value, k, where) for k in value if value[k] is not None}


def parse_trial(obj: object, where: str) -> Trial:
    """Check one decoded record against the schema and keep the fields the report uses."""
    if not isinstance(obj, dict):
        raise _fail(where, f"expected a JSON object, got {type(obj).__name__}")
    for name in ("method", "setting"):
        if not isinstance(obj.get(name), str) or not obj[name]:
            raise _fail(where, f"'{name}' must be a non-empty string, got {obj.get(name)!r}")
    score = _number(obj, "score", where)
    if not 0.0 <= score <= 1.0:
        raise _fail(where, f"'score' must lie in [0, 1], got {score}")
    if not isinstance(obj.get("success"), bool):
        raise _fail(where, f"'success' must be true or false, got {obj.get('success')!r}")
    return Trial(method=obj["method"], setting=obj["setting"], trial=_integer(obj, "trial", where),
                 seed=_integer(obj, "seed", where), score=score, success=obj["success"],
                 recovery_time=_number(obj, "recovery_time", where, optional=True),
                 episode_frames=_integer(obj, "episode_frames", where, optional=True),
                 latency_ms=_latency(obj, "latency_ms", where),
                 replan_latency_ms=_latency(obj, "replan_latency_ms", where))


def read_trials(path: Path) -> tuple[list[Trial], list[str]]:
    """The records of one trials.jsonl in file order; an unreadable last line (torn write) is skipped."""
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise TfsError(f"{path} cannot be read ({exc.__class__.__name__}): check the file's permissions "
                       "and that it is the benchmark's trials.jsonl") from None
    last = max((i for i, line in enumerate(lines) if line.strip()), default=-1)
    trials, warnings = [], []
    for i, line in enumerate(lines):
        if not line.strip():
            continue
        where = f"{path} line {i + 1}"
        try:
            obj = json.loads(line)
        except json.JSONDecodeError as exc:
            if i == last:
                warnings.append(f"{where}: skipped a torn last line (the benchmark was stopped mid-write)")
                continue
            raise _fail(where, f"not JSON ({exc.msg})") from None
        trials.append(parse_trial(obj, where))
    return trials, warnings


def trials_file(path: Path) -> Path:
    """The trials.jsonl of a results folder (or the file itself)."""
    if not path.exists():
        raise TfsError(f"{path} does not exist: give a results folder the benchmark wrote, e.g. results/latest")
    if path.is_dir():
        file = path / "trials.jsonl"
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
    merged: dict[tuple[str, str, int], Trial] = {}
    warnings: list[str] = []
    replaced = 0
    for path in paths:
        file = trials_file(path)
        trials, notes = read_trials(file)
        warnings += notes
        if not trials:
            warnings.append(f"{file} holds no trial records yet")
        for trial in trials:
            replaced += trial.key in merged
            merged[trial.key] = trial
    if replaced:
        warnings.append(f"{replaced} records replaced by later ones with the same (method, setting, trial)")
    return Records(list(merged.values()), warnings)
