"""The results folder: `trials.jsonl` (one JSON line per finished trial, appended and synced at
once), `bench.json` (the plan, checkpoints and cost), `videos/`, and the `latest` link beside it.

A kill can leave at most one torn last line; opening the log cuts it off, and `--resume` runs
only the trials without a record. Records are built in docs/interfaces.md's field order.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from tfs_cli import __version__
from tfs_cli.atomic import write_json
from tfs_cli.bench.plan import BenchPlan
from tfs_cli.errors import TfsError

if TYPE_CHECKING:
    from tfs_cli.data.episode import Episode

TRIALS, PLAN, VIDEOS = "trials.jsonl", "bench.json", "videos"
WALL_CLOCK = ("wall_seconds", "latency_ms", "replan_latency_ms")     # differ between identical runs
COST = ("setup_s", "sim_s", "policy_s")


@dataclass
class Outcome:
    """How one trial went, and what it cost (s of this process's wall time)."""

    trial: int
    seed: int
    score: float = 0.0
    success: bool = False
    stage: int = 0
    perturbation_time: float | None = None     # s
    recovery_time: float | None = None         # s
    frames: int = 0
    failure: str = ""
    setup_s: float = 0.0                       # build the cell, reset the task
    sim_s: float = 0.0                         # physics, sensors, rendering, scoring
    policy_s: float = 0.0                      # this row's share of the batched policy calls
    latencies: list[float] = field(default_factory=list)   # s, every policy call the trial took part in
    replans: list[float] = field(default_factory=list)     # s, those that re-planned
    episode: Episode | None = None             # the frames, when kept for a video


def make_record(method: str, setting: str, task: str, outcome: Outcome, checkpoint: str | None,
                frame_hz: int) -> dict:
    """The trials.jsonl line of one trial."""
    o = outcome
    return {"method": method, "setting": setting, "task": task, "trial": o.trial, "seed": o.seed,
            "score": o.score, "success": o.success, "stage": o.stage, "perturbation_time": o.perturbation_time,
            "recovery_time": o.recovery_time, "episode_frames": o.frames, "sim_seconds": o.frames / frame_hz,
            "wall_seconds": round(o.setup_s + o.sim_s + o.policy_s, 4), "latency_ms": _quantiles(o.latencies),
            "replan_latency_ms": _quantiles(o.replans), "failure": o.failure, "checkpoint": checkpoint,
            "tfs_version": __version__}


def cost_of(outcome: Outcome) -> dict[str, float]:
    return {key: getattr(outcome, key) for key in COST}


def _quantiles(seconds: list[float]) -> dict[str, float] | None:
    if not seconds:
        return None
    ms = np.asarray(seconds) * 1000
    return {name: round(float(np.percentile(ms, q)), 3) for name, q in (("p50", 50), ("p90", 90), ("p99", 99))} | {
        "max": round(float(ms.max()), 3), "mean": round(float(ms.mean()), 3)}


def without_wall_clock(record: dict) -> dict:
    return {k: v for k, v in record.items() if k not in WALL_CLOCK}


def read_trials(path: Path) -> list[dict]:
    """The complete records of a trials.jsonl (a torn last line is left out)."""
    if not path.exists():
        return []
    lines = path.read_bytes().split(b"\n")[:-1]          # the part after the last newline is torn or empty
    records = []
    for number, line in enumerate(lines, 1):
        try:
            records.append(json.loads(line))
        except ValueError:
            raise TfsError(f"line {number} of {path} is not JSON: repair or delete it, then --resume") from None
    return records


class TrialLog:
    """Appends records to trials.jsonl, each written, flushed and synced before the next."""

    def __init__(self, path: Path):
        path.parent.mkdir(parents=True, exist_ok=True)
        if path.exists():                                 # cut a torn last line (a kill mid-write)
            data = path.read_bytes()
            os.truncate(path, data.rfind(b"\n") + 1)
        self.file = open(path, "a")

    def append(self, record: dict) -> None:
        self.file.write(json.dumps(record) + "\n")
        self.file.flush()
        os.fsync(self.file.fileno())

    def close(self) -> None:
        self.file.close()


def open_results(plan: BenchPlan) -> tuple[TrialLog, set[tuple[str, str, int]], dict]:
    """The log to append to, the (method, setting, trial) already recorded, and bench.json's
    content for this run (a resumed run keeps the earlier plan's cells and cost)."""
    out = plan.out
    if out.exists() and not out.is_dir():
        raise TfsError(f"--out {out} is a file: give a folder")
    summary = _plan_summary(plan)
    if (out / PLAN).exists():
        if not plan.resume:
            raise TfsError(f"{out} already holds a benchmark: add --resume to continue it, or choose another --out")
        summary = _merge(json.loads((out / PLAN).read_text()), summary, out)
    elif out.exists() and any(out.iterdir()):
        raise TfsError(f"{out} exists and is not a tfs bench folder: choose an empty or new --out")
    done = {(r["method"], r["setting"], r["trial"]) for r in read_trials(out / TRIALS)}
    log = TrialLog(out / TRIALS)
    write_json(out / PLAN, summary)
    point_latest(out)
    return log, done, summary


def _plan_summary(plan: BenchPlan) -> dict:
    return {"tfs_version": __version__, "created": datetime.now().isoformat(timespec="seconds"),
            "preset": plan.preset_name, "seed_base": plan.seed_base, "seeds": "trial k runs seed seed_base + k",
            "trials": plan.trials, "batch": plan.batch, "methods": plan.methods, "settings": plan.settings,
            "cells": [list(c) for c in plan.cells], "checkpoints": plan.checkpoints, "sim": plan.preset["sim"],
            "cost": {}}


def _merge(old: dict, new: dict, out: Path) -> dict:
    """A resumed plan: refuse another preset, seed set or checkpoint; add cells and trials."""
    for key in ("preset", "seed_base"):
        if old[key] != new[key]:
            raise TfsError(f"{out} was run with {key} {old[key]!r}: resume with the same (now {new[key]!r}), "
                           "or choose another --out")
    for cell, digest in new["checkpoints"].items():
        if old["checkpoints"].get(cell, digest) != digest:
            raise TfsError(f"the checkpoint of {cell} changed since {out} was started: "
                           "bench it into another --out")
    cells = old["cells"] + [c for c in new["cells"] if c not in old["cells"]]
    merged = old | {"cells": cells, "trials": max(old["trials"], new["trials"]),
                    "methods": list(dict.fromkeys(c[0] for c in cells)),
                    "settings": list(dict.fromkeys(c[1] for c in cells)),
                    "checkpoints": old["checkpoints"] | new["checkpoints"]}
    return merged


def add_cost(summary: dict, method: str, setting: str, cost: dict[str, float]) -> None:
    """Accumulate a trial's cost (s) under its cell in bench.json's `cost`."""
    cell = summary["cost"].setdefault(f"{method}/{setting}", {"trials": 0} | dict.fromkeys(COST, 0.0))
    cell["trials"] += 1
    for key in COST:
        cell[key] = round(cell[key] + cost[key], 4)


def save_summary(out: Path, summary: dict) -> None:
    write_json(out / PLAN, summary | {"updated": datetime.now().isoformat(timespec="seconds")})


def point_latest(out: Path) -> None:
    """Make `<out's parent>/latest` a link to `out`, replaced atomically."""
    latest = out.parent / "latest"
    if out.name == "latest" or (latest.exists() and not latest.is_symlink()):      # never replace a real folder
        return
    tmp = out.parent / f".latest.{os.getpid()}.{time.monotonic_ns()}"
    tmp.symlink_to(out.name)
    os.replace(tmp, latest)
