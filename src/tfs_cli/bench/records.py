"""The results folder: `trials.jsonl` (one JSON line per finished trial, appended and synced at
once), `bench.json` (the plan, checkpoints and cost), `videos/`, and the `latest` link beside it.

A kill can leave at most one torn last line; opening the log cuts it off, and `--resume` runs
only the trials without a record. A full disk leaves no torn line (the log is cut back to its
last record). bench.json is written before the log and rewritten after every record; its
per-cell `trials` are counted from the records, `timed` those whose cost it sums (a kill between
a record and the rewrite leaves one untimed). The records are `tfs_cli.trials.TrialRecord`s.
"""

from __future__ import annotations

import os
import time
from collections import Counter
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from typing import TYPE_CHECKING

from tfs_cli import __version__
from tfs_cli.atomic import remove_temporaries, write_json
from tfs_cli.bench.plan import BenchPlan
from tfs_cli.errors import TfsError, file_error
from tfs_cli.trials import TrialRecord, cell_name, merge_plans, read_plan, read_records
from tfs_cli.workspace import LATEST, PLAN, TRIALS

if TYPE_CHECKING:
    from tfs_cli.data.episode import Episode

COST = ("setup_s", "sim_s", "policy_s")


@dataclass
class Outcome:
    """One trial as this process runs it: `result`, its record as far as the trial decides it (trial, seed,
    score, success, stage, perturbation, failure, timeline; `TrialRecord.of` adds its cell and what follows
    from the rest), and what only this process keeps: what it cost (s of this process's wall time)."""

    result: TrialRecord
    frames: int = 0
    setup_s: float = 0.0                       # build the cell, reset the task
    sim_s: float = 0.0                         # physics, sensors, rendering, scoring
    policy_s: float = 0.0                      # this row's share of the batched policy calls
    latencies: list[float] = field(default_factory=list)   # s, every policy call the trial took part in
    replans: list[float] = field(default_factory=list)     # s, those that re-planned
    episode: Episode | None = None             # the frames, when kept for a video
    batch: tuple[int, int] | None = None       # (first trial, rows) of the lockstep batch it ran in


def cost_of(outcome: Outcome) -> dict[str, float]:
    return {key: getattr(outcome, key) for key in COST}


class TrialLog:
    """Appends records to trials.jsonl, each written and synced before the next."""

    def __init__(self, path: Path):
        if path.exists():                                 # cut a torn last line (a kill mid-write)
            data = path.read_bytes()
            os.truncate(path, data.rfind(b"\n") + 1)
        self.path = path
        self.fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o666)

    def append(self, record: TrialRecord) -> None:
        """Write one line; on a write error (a full disk) cut the log back to its last record."""
        end = os.lseek(self.fd, 0, os.SEEK_END)
        try:
            self._write((record.to_json() + "\n").encode())
            os.fsync(self.fd)
        except OSError as exc:
            os.ftruncate(self.fd, end)
            error = file_error(exc, self.path)
            if error is None:
                raise
            raise error from None

    def _write(self, data: bytes) -> None:
        view = memoryview(data)
        while view:
            view = view[os.write(self.fd, view):]

    def close(self) -> None:
        os.close(self.fd)


def open_results(plan: BenchPlan) -> tuple[TrialLog, set[tuple[str, str, int, int]], dict]:
    """The log to append to, the trials already recorded (`TrialRecord.key`), and bench.json's
    content for this run (a resumed run keeps the earlier plan's cells and cost). A folder that
    holds only what a failed start leaves (an empty log, temporaries) counts as new."""
    out = plan.out
    if out.exists() and not out.is_dir():
        raise TfsError(f"--out {out} is a file: give a folder")
    summary = _plan_summary(plan)
    if (out / PLAN).exists():
        if not plan.resume:
            raise TfsError(f"{out} already holds a benchmark: add --resume to continue it, or choose another --out")
        summary = merge_plans(read_plan(out / PLAN), summary, out)
    elif not _blank(out):
        raise TfsError(f"{out} exists and is not a tfs bench folder: choose an empty or new --out")
    remove_temporaries(out)
    records, _ = read_records(out / TRIALS)
    _recount(summary, records)
    write_json(out / PLAN, summary)
    log = TrialLog(out / TRIALS)
    point_latest(out)
    return log, {r.key for r in records}, summary


def _blank(path: Path) -> bool:
    """Nothing there but empty files and folders and temporaries."""
    if path.is_dir():
        return all(_blank(p) for p in path.iterdir())
    return not path.exists() or (path.name.startswith(".") and ".tmp" in path.name) or path.stat().st_size == 0


def _plan_summary(plan: BenchPlan) -> dict:
    return {"tfs_version": __version__, "created": datetime.now().isoformat(timespec="seconds"),
            "preset": plan.preset_name, "seed_base": plan.seed_base, "seeds": "trial k runs seed seed_base + k",
            "trials": plan.trials, "batch": plan.batch, "train_seed": plan.train_seed, "methods": plan.methods, "settings": plan.settings,
            "cells": [list(c) for c in plan.cells], "checkpoints": plan.checkpoints,
            "policies": {name: p.target for name, p in plan.policies.items()}, "sim": plan.preset["sim"],
            "cost": {}}


def _cell_cost(summary: dict, cell: str) -> dict:
    entry = summary["cost"].setdefault(cell, {"trials": 0, "timed": 0} | dict.fromkeys(COST, 0.0))
    entry.setdefault("timed", entry["trials"])          # bench.json before `timed`: its trials were all timed
    return entry


def _recount(summary: dict, records: list[TrialRecord]) -> None:
    """Set every cell's `trials` in bench.json's `cost` to its records in trials.jsonl."""
    counts = Counter(cell_name(*r.key[:3]) for r in records)
    for cell in [*summary["cost"], *counts]:
        _cell_cost(summary, cell)["trials"] = counts[cell]


def add_cost(summary: dict, record: TrialRecord, cost: dict[str, float]) -> None:
    """Count a new record and add its cost (s) under its cell in bench.json's `cost`."""
    cell = _cell_cost(summary, cell_name(*record.key[:3]))
    cell["trials"] += 1
    cell["timed"] += 1
    for key in COST:
        cell[key] = round(cell[key] + cost[key], 4)


def save_summary(out: Path, summary: dict) -> None:
    write_json(out / PLAN, summary | {"updated": datetime.now().isoformat(timespec="seconds")})


def point_latest(out: Path) -> None:
    """Make `<out's parent>/latest` a link to `out`, replaced atomically."""
    latest = out.parent / LATEST
    if out.name == LATEST or (latest.exists() and not latest.is_symlink()):      # never replace a real folder
        return
    tmp = out.parent / f".latest.{os.getpid()}.{time.monotonic_ns()}"
    tmp.symlink_to(out.name)
    os.replace(tmp, latest)
