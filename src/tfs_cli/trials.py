"""The trial record: one JSON line of `results/<name>/trials.jsonl` per finished benchmark trial, its
fields in docs/interfaces.md's order. `tfs bench` writes them (`make_record`) and reads them back to
resume; `tfs report` reads them; both read with `read_records`, which checks each line against the schema.

A line is complete once its newline is written: what follows the last newline is a torn write (a kill
mid-record), left out with a warning; `tfs bench --resume` cuts it off.

Beside it, `bench.json` is the benchmark's plan (preset, seed base, cells, checkpoints, cost):
`read_plan` reads one, `merge_plans` joins two of one benchmark (a resumed run; the pipeline's
per-cell benches in one archive).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from tfs_cli import __version__
from tfs_cli.errors import TfsError
from tfs_cli.vocabulary import seeded

SCHEMA = "docs/interfaces.md"
WALL_CLOCK = ("wall_seconds", "latency_ms", "replan_latency_ms")     # differ between identical runs


def make_record(method: str, setting: str, task: str, outcome, checkpoint: str | None, frame_hz: int,
                train_seed: int | None = None) -> dict:
    """The trials.jsonl line of one trial; `outcome` is how it went (`tfs_cli.bench.records.Outcome`);
    `train_seed`: the policy's training seed (None: a method without a checkpoint)."""
    o = outcome
    return {"method": method, "setting": setting, "task": task, "trial": o.trial, "seed": o.seed, "train_seed": train_seed,
            "score": o.score, "success": o.success, "stage": o.stage, "perturbation_time": o.perturbation_time,
            "recovery_time": o.recovery_time, "episode_frames": o.frames, "sim_seconds": o.frames / frame_hz,
            "wall_seconds": round(o.setup_s + o.sim_s + o.policy_s, 4), "latency_ms": _quantiles(o.latencies),
            "replan_latency_ms": _quantiles(o.replans), "failure": o.failure, "checkpoint": checkpoint,
            "tfs_version": __version__,
            "batch": None if o.batch is None else {"first": o.batch[0], "rows": o.batch[1]},
            "timeline": o.timeline}


def _quantiles(seconds: list[float]) -> dict[str, float] | None:
    if not seconds:
        return None
    ms = np.asarray(seconds) * 1000
    return {name: round(float(np.percentile(ms, q)), 3) for name, q in (("p50", 50), ("p90", 90), ("p99", 99))} | {
        "max": round(float(ms.max()), 3), "mean": round(float(ms.mean()), 3)}


def trial_key(record: dict) -> tuple[str, str, int, int]:
    """What identifies a trial: (method, setting, training seed, trial); a record without a training seed
    (no checkpoint, or written before the field) counts as seed 0."""
    return record["method"], record["setting"], record.get("train_seed") or 0, record["trial"]


def cell_name(method: str, setting: str, train_seed: int = 0) -> str:
    """A cell's name in bench.json (its checkpoint and cost): `method/setting`, `-seed<s>` for a training seed s > 0."""
    return f"{method}/{seeded(setting, train_seed)}"


def without_wall_clock(record: dict) -> dict:
    return {k: v for k, v in record.items() if k not in WALL_CLOCK}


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


def check_record(obj: object, where: str) -> dict:
    """`obj` when it is a trial record (the fields bench and report read have their types); else a
    TfsError naming `where` and the field."""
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
    return obj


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


def read_records(path: Path) -> tuple[list[dict], list[str]]:
    """The complete, checked records of a trials.jsonl in file order, and a warning for a torn last line;
    blank lines are skipped. No file: no records."""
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
        records.append(check_record(obj, where))
    warnings = [f"{path} line {len(lines) + 1}: skipped a torn last line (the benchmark was stopped mid-write)"
                ] if torn.strip() else []
    return records, warnings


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


def failure_class(record: dict, stall_s: float, perturbed: bool) -> str:
    """The class of one trial record (the rules' table: tfs_cli.bench.timeline, docs/benchmark.md#failure-classes);
    `perturbed`: its setting has a perturbation."""
    if record["success"]:
        return "success"
    if record.get("failure", "timeout") != "timeout":
        return "error"
    timeline = record.get("timeline")
    if timeline and not any(timeline["contact"]):
        return "no_contact"
    if perturbed and record.get("perturbation_time") is None:
        return "stalled_before_trigger"
    if not timeline:
        return "timeout"
    window = max(1, int(round(stall_s * timeline["hz"])))
    contact, progress = timeline["contact"][-window:], timeline["progress"]
    if not any(contact):
        return "lost_contact"
    before = progress[-window - 1] if len(progress) > window else 0.0
    return "slow" if progress[-1] > before + 1e-6 else "stalled"
