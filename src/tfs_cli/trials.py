"""The trial record: one JSON line of `results/<name>/trials.jsonl` per finished benchmark trial, a
`TrialRecord` (its fields are the line's keys, in order; docs/benchmark.md#the-trial-record lists them,
`make docs-tables` writes that list from the fields' docs). `tfs bench` builds them (`TrialRecord.of`) and
reads them back to resume; `tfs report` reads them; both read with `read_records`, which checks each line
(`TrialRecord.from_dict`). `tfs archive` and `tfs pipeline --records` copy the lines they read as they
stand (`read_lines`), so a record written before a field existed keeps its bytes.

A line is complete once its newline is written: what follows the last newline is a torn write (a kill
mid-record), left out with a warning; `tfs bench --resume` cuts it off.

Beside it, `bench.json` is the benchmark's plan (preset, seed base, cells, checkpoints, cost):
`read_plan` reads one, `merge_plans` joins two of one benchmark (a resumed run; the pipeline's
per-cell benches in one archive).
"""

from __future__ import annotations

import json
import math
from dataclasses import MISSING, dataclass, field, fields, replace
from pathlib import Path

import numpy as np

from tfs_cli import __version__
from tfs_cli.errors import TfsError
from tfs_cli.vocabulary import seeded

SCHEMA = "docs/interfaces.md"
WALL_CLOCK = ("wall_seconds", "latency_ms", "replan_latency_ms")     # differ between identical runs


def _doc(text: str, default=None):
    """A field with its one-line doc (docs/benchmark.md's list) and the value an absent key reads as."""
    return field(default=default, metadata={"doc": text})


@dataclass(frozen=True, kw_only=True)
class TrialRecord:
    """One finished trial. A record read is checked (`from_dict`); a key it lacks (written before that field
    existed) reads as the field's default. The bench's rollout decides a trial's part (`trial`, `seed`, how it
    ended: `tfs_cli.bench.records.Outcome.result`) and `of` adds its cell's and what its costs give."""

    method: str = _doc("the method benched: a registry name, or the `--name` of a `--policy`", "")
    setting: str = _doc("the task setting, e.g. `wiping_p`", "")
    task: str = _doc("the task it runs, e.g. `wiping`", "")
    trial: int = _doc("the trial's index k in its cell, from 0", MISSING)
    seed: int = _doc("the bench seed, `seed_base` + k", MISSING)
    train_seed: int | None = _doc("the policy's training seed; null: a method without a checkpoint (absent: 0)")
    score: float = _doc("the completion score when the trial ended, 0–1", 0.0)
    success: bool = _doc("true when the task succeeded", False)
    stage: int = _doc("the stages reached (a count)", 0)
    perturbation_time: float | None = _doc("s from the start to the perturbation; null: it never fired")
    recovery_time: float | None = _doc("s from the perturbation to the recovery; null: none")
    episode_frames: int | None = _doc("frames run, `sim.rates.frame_hz` (30) per s")
    sim_seconds: float | None = _doc("s of simulated time, `episode_frames` / frame_hz")
    wall_seconds: float | None = _doc("s of its worker's wall time: its setup, simulation and share of the "
                                      "batched policy calls (wall clock)")
    latency_ms: dict | None = _doc("ms, `p50`, `p90`, `p99`, `max` and `mean` of the batched policy calls it "
                                   "took part in; null: none (wall clock)")
    replan_latency_ms: dict | None = _doc("ms, the same of those calls that re-planned (wall clock)")
    failure: str = _doc("empty on success, else why it ended: `timeout`, an error's text", "")
    checkpoint: str | None = _doc("`sha256:` and the hex digest of the policy's checkpoint; null: none")
    tfs_version: str = _doc("the tfs version that ran it", "")
    batch: dict | None = _doc("the lockstep batch it ran in: its `first` trial and `rows` (trial k is row k − first)")
    timeline: dict | None = _doc("samples every `every_frames` frames (`hz`: `bench.timeline_hz`) and at the last: "
                                 "`progress` 0–1, `stage`, `contact` 0/1, `speed_mm_s` mm/s")
    failure_class: str | None = _doc("how it ended, one of the [failure classes](#failure-classes)")

    @classmethod
    def of(cls, method: str, setting: str, task: str, outcome, checkpoint: str | None, frame_hz: int,
           train_seed: int | None = None) -> TrialRecord:
        """The record of one trial; `outcome` is how it went (`tfs_cli.bench.records.Outcome`: its `result`
        and costs); `train_seed`: the policy's training seed (None: a method without a checkpoint)."""
        o = outcome
        return replace(o.result, method=method, setting=setting, task=task, train_seed=train_seed,
                       episode_frames=o.frames, sim_seconds=o.frames / frame_hz,
                       wall_seconds=round(o.setup_s + o.sim_s + o.policy_s, 4), latency_ms=_quantiles(o.latencies),
                       replan_latency_ms=_quantiles(o.replans), checkpoint=checkpoint, tfs_version=__version__,
                       batch=None if o.batch is None else {"first": o.batch[0], "rows": o.batch[1]})

    def as_dict(self) -> dict:
        """The JSON object, keys in the fields' order."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def to_json(self) -> str:
        """The trials.jsonl line, without its newline."""
        return json.dumps(self.as_dict())

    @classmethod
    def from_dict(cls, obj: object, where: str) -> TrialRecord:
        """The record `obj` holds when it is one (the fields bench and report read have their types; keys
        that are no field are left out); else a TfsError naming `where` and the field."""
        _check(obj, where)
        return cls(**{f.name: obj[f.name] for f in fields(cls) if f.name in obj})

    @property
    def key(self) -> tuple[str, str, int, int]:
        """What identifies a trial: (method, setting, training seed, trial); no training seed counts as 0."""
        return self.method, self.setting, self.train_seed or 0, self.trial


def _quantiles(seconds: list[float]) -> dict[str, float] | None:
    if not seconds:
        return None
    ms = np.asarray(seconds) * 1000
    return {name: round(float(np.percentile(ms, q)), 3) for name, q in (("p50", 50), ("p90", 90), ("p99", 99))} | {
        "max": round(float(ms.max()), 3), "mean": round(float(ms.mean()), 3)}


def cell_name(method: str, setting: str, train_seed: int = 0) -> str:
    """A cell's name in bench.json (its checkpoint and cost): `method/setting`, `-seed<s>` for a training seed s > 0."""
    return f"{method}/{seeded(setting, train_seed)}"


def without_wall_clock(record: TrialRecord) -> TrialRecord:
    return replace(record, **dict.fromkeys(WALL_CLOCK))


def _fail(where: str, problem: str) -> TfsError:
    return TfsError(f"{where}: {problem}: fix or delete that line (one JSON trial record per line, see {SCHEMA})")


def _number(obj: dict, name: str, where: str, optional: bool = False) -> None:
    value = obj.get(name)
    if value is None and optional:
        return
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise _fail(where, f"'{name}' must be a finite number, got {value!r}")


def _integer(obj: dict, name: str, where: str, optional: bool = False) -> None:
    value = obj.get(name)
    if value is None and optional:
        return
    if isinstance(value, bool) or not isinstance(value, int):
        raise _fail(where, f"'{name}' must be an integer, got {value!r}")


def _latency(obj: dict, name: str, where: str) -> None:
    value = obj.get(name) or {}
    if not isinstance(value, dict):
        raise _fail(where, f"'{name}' must be an object of milliseconds such as {{\"p50\": 1.1}}, got {value!r}")
    for key in value:
        if value[key] is not None:
            _number(value, key, where)


def _check(obj: object, where: str) -> None:
    """Refuse `obj` unless it is a trial record: a TfsError naming `where` and the field."""
    if not isinstance(obj, dict):
        raise _fail(where, f"expected a JSON object, got {type(obj).__name__}")
    for name in ("method", "setting"):
        if not isinstance(obj.get(name), str) or not obj[name]:
            raise _fail(where, f"'{name}' must be a non-empty string, got {obj.get(name)!r}")
    _number(obj, "score", where)
    if not 0.0 <= obj["score"] <= 1.0:
        raise _fail(where, f"'score' must lie in [0, 1], got {float(obj['score'])}")
    if not isinstance(obj.get("success"), bool):
        raise _fail(where, f"'success' must be true or false, got {obj.get('success')!r}")
    _integer(obj, "trial", where)
    _integer(obj, "seed", where)
    _integer(obj, "train_seed", where, optional=True)
    _number(obj, "recovery_time", where, optional=True)
    _integer(obj, "episode_frames", where, optional=True)
    _latency(obj, "latency_ms", where)
    _latency(obj, "replan_latency_ms", where)
    _timeline(obj.get("timeline"), where)


def _timeline(value: object, where: str) -> None:
    """None, or a timeline: hz and columns of one length with numbers in them."""
    if value is None:
        return
    columns = ("progress", "stage", "contact", "speed_mm_s")
    if not isinstance(value, dict) or not isinstance(value.get("hz"), int) or value["hz"] <= 0 or not all(
            isinstance(value.get(c), list) for c in columns):
        raise _fail(where, f"'timeline' must be an object with a positive integer 'hz' and the lists {', '.join(columns)}")
    lengths = {len(value[c]) for c in columns}
    if len(lengths) != 1 or not all(isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)
                                    for c in columns for x in value[c]):
        raise _fail(where, "'timeline' lists must have one length and hold finite numbers")


def read_lines(path: Path) -> tuple[list[tuple[str, TrialRecord]], list[str]]:
    """The complete lines of a trials.jsonl in file order, each with its checked record, and a warning for a
    torn last line; blank lines are skipped. No file: no lines."""
    if not path.exists():
        return [], []
    try:
        text = path.read_bytes().decode("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise TfsError(f"{path} cannot be read ({exc.__class__.__name__}): check the file's permissions "
                       "and that it is the benchmark's trials.jsonl") from None
    *lines, torn = text.split("\n")
    records = []
    for number, line in enumerate(lines, 1):
        if not line.strip():
            continue
        where = f"{path} line {number}"
        try:
            obj = json.loads(line)
        except json.JSONDecodeError as exc:
            raise _fail(where, f"not JSON ({exc.msg})") from None
        records.append((line, TrialRecord.from_dict(obj, where)))
    warnings = [f"{path} line {len(lines) + 1}: skipped a torn last line (the benchmark was stopped mid-write)"
                ] if torn.strip() else []
    return records, warnings


def read_records(path: Path) -> tuple[list[TrialRecord], list[str]]:
    """The complete, checked records of a trials.jsonl in file order, and a warning for a torn last line
    (`read_lines`)."""
    lines, warnings = read_lines(path)
    return [record for _, record in lines], warnings


def read_plan(path: Path) -> dict:
    """A results folder's bench.json, checked to hold a plan's keys."""
    try:
        plan = json.loads(path.read_text())
    except (ValueError, UnicodeDecodeError):
        plan = None
    if not isinstance(plan, dict) or not {"preset", "seed_base", "cells", "trials", "checkpoints", "cost"} <= set(plan):
        raise TfsError(f"{path} is not a bench plan (damaged?): bench into another --out")
    return plan


def merge_plans(old: dict, new: dict, out: Path) -> dict:
    """Two plans of one benchmark (a resumed run, or the pipeline's per-cell benches into one
    archive): refuse another preset, seed set, checkpoint or `--policy` under a name; add cells,
    trials and cost."""
    for key in ("preset", "seed_base"):
        if old[key] != new[key]:
            raise TfsError(f"{out} was run with {key} {old[key]!r}: resume with the same (now {new[key]!r}), "
                           "or choose another --out")
    for cell, digest in new["checkpoints"].items():
        if old["checkpoints"].get(cell, digest) != digest:
            raise TfsError(f"the checkpoint of {cell} changed since {out} was started: "
                           "bench it into another --out")
    policies = old.get("policies", {})
    for name, target in new["policies"].items():
        if policies.get(name, target) != target:
            raise TfsError(f"{out} benched {policies[name]} as {name}: resume with that --policy, or give "
                           f"{target} another --name")
    cells = old["cells"] + [c for c in new["cells"] if c not in old["cells"]]
    merged = old | {"cells": cells, "trials": max(old["trials"], new["trials"]),
                    "methods": list(dict.fromkeys(c[0] for c in cells)),
                    "settings": list(dict.fromkeys(c[1] for c in cells)),
                    "checkpoints": old["checkpoints"] | new["checkpoints"], "policies": policies | new["policies"],
                    "cost": new["cost"] | old["cost"]}
    return merged


FAILURE_CLASSES = ("success", "error", "no_contact", "stalled_before_trigger", "lost_contact", "stalled", "slow",
                   "timeout")     # docs/benchmark.md#failure-classes


def failure_class(record: TrialRecord, stall_s: float, perturbed: bool) -> str:
    """The class of one trial record (the rules' table: tfs_cli.bench.timeline, docs/benchmark.md#failure-classes);
    `perturbed`: its setting has a perturbation. A record without a `failure` counts as a timeout."""
    if record.success:
        return "success"
    if record.failure not in ("", "timeout"):
        return "error"
    timeline = record.timeline
    if timeline and not any(timeline["contact"]):
        return "no_contact"
    if perturbed and record.perturbation_time is None:
        return "stalled_before_trigger"
    if not timeline:
        return "timeout"
    window = max(1, int(round(stall_s * timeline["hz"])))
    contact, progress = timeline["contact"][-window:], timeline["progress"]
    if not any(contact):
        return "lost_contact"
    before = progress[-window - 1] if len(progress) > window else 0.0
    return "slow" if progress[-1] > before + 1e-6 else "stalled"
