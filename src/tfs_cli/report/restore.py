"""Continue an archived run on a machine that lacks its working folder (`tfs pipeline --records`): the
inverse of `tfs archive`. What the records hold is copied back into the working folder, so the plan
skips what they show done, and what is made again is checked against them.

    OUT/trials.jsonl, bench.json    split into the pipeline's cell folders, results/pipeline/<setting>/<method>
    OUT/runs/pipeline_*             the stage log and the calibration, where the working folder has none
    OUT/carry/<run>/                the weights `tfs archive --carry` kept of a run still needed (a world
                                    model the remaining policies read), with that run's records
    OUT/runs/<run>/                 a run's records (config.yaml, metrics.jsonl, eval.json, Fig. 5's JSON), restored once the plan
                                    no longer needs the run (`restore_run`) so the next archive keeps them

Data are never archived: the pipeline collects them again, and `check_dataset` / `check_store` refuse
data that differ from the records' manifests and store fingerprint (`tfs_cli.report.archive`; the collect
is deterministic, on any x86-64 host: `tfs_cli` pins numpy's SIMD kernels).
"""

from __future__ import annotations

import shutil
from collections import defaultdict
from pathlib import Path

from tfs_cli.atomic import atomic_path, write_json
from tfs_cli.errors import TfsError
from tfs_cli.report.archive import CARRY, RUN_FILES, WEIGHTS
from tfs_cli.trials import cell_name, read_lines, read_plan
from tfs_cli.workspace import MODEL, PLAN, STATE, TRIALS, Workspace


def _check_records(records: Path) -> None:
    if not (records / "runs").is_dir() and not (records / TRIALS).exists():
        raise TfsError(f"--records {records} holds no archive (no runs/, no trials.jsonl): give the folder "
                       "`tfs archive --out` wrote, e.g. results/cpu")


def _cell_plan(plan: dict, method: str, setting: str, seed: int) -> dict:
    key = cell_name(method, setting, seed)
    return plan | {"methods": [method], "settings": [setting], "cells": [[method, setting]],
                   "checkpoints": {k: v for k, v in plan["checkpoints"].items() if k == key},
                   "policies": {k: v for k, v in plan.get("policies", {}).items() if k == method},
                   "cost": {k: v for k, v in plan["cost"].items() if k == key}}


def restore_cells(records: Path, workdir: Path) -> int:
    """Write the records' trials into the pipeline's cell folders that hold none; the trials restored. A cell
    with fewer trials than the plan's is left out: its policy is trained again, and one cell's trials come
    from one checkpoint, so it is benched again whole. Each trial's line is copied as it stands."""
    lines, _ = read_lines(records / TRIALS)
    if not lines:
        return 0
    plan = read_plan(records / PLAN)
    by_cell: dict[tuple[str, str, int], list[str]] = defaultdict(list)
    for line, record in lines:
        by_cell[record.key[:3]].append(line)
    restored = 0
    for (method, setting, seed), cell_trials in by_cell.items():
        folder = Workspace.under(workdir).bench_cell(method, setting, seed)
        if (folder / TRIALS).exists() or len(cell_trials) < plan["trials"]:
            continue
        folder.mkdir(parents=True, exist_ok=True)
        write_json(folder / PLAN, _cell_plan(plan, method, setting, seed))
        with atomic_path(folder / TRIALS) as tmp:
            tmp.write_text("".join(f"{line}\n" for line in cell_trials))
        restored += len(cell_trials)
    return restored


def _copy(source: Path, target: Path) -> None:
    target.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(target) as tmp:
        shutil.copy2(source, tmp)


def restore_logs(records: Path, workdir: Path) -> list[str]:
    """The stage log and the calibration, where the working folder has none; the names restored."""
    ws, restored = Workspace.under(workdir), []
    for log in (ws.stage_times, ws.runs / "pipeline_calibration.json"):
        source = records / "runs" / log.name
        if source.exists() and not log.exists():
            _copy(source, log)
            restored.append(log.name)
    return restored


def restore_run(records: Path, workdir: Path, run: Path) -> bool:
    """Copy the records of `run` (relative to the working folder, e.g. runs/policy/dp/wiping) into a
    working folder that lacks it; whether anything was copied."""
    source, target = records / run, workdir / run
    if not source.is_dir() or target.exists():
        return False
    tmp = target.with_name(f".{target.name}.restoring")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    for name in RUN_FILES:
        if (source / name).exists():
            (tmp / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source / name, tmp / name)
    tmp.rename(target)
    return True


def restore_carried(records: Path, workdir: Path) -> list[Path]:
    """Every run the records carry weights of, with its records, where the working folder lacks it;
    the runs restored (relative paths)."""
    carried = records / CARRY
    restored = []
    folders = sorted({p.parent for name in WEIGHTS for p in carried.rglob(name)}) if carried.is_dir() else []
    for folder in folders:
        run = folder.relative_to(carried)
        target = workdir / run
        if (target / MODEL).exists() or (target / STATE).exists():
            continue
        restore_run(records, workdir, run)
        for name in WEIGHTS:
            if (folder / name).exists():
                _copy(folder / name, target / name)
        restored.append(run)
    return restored


def restore(records: Path, workdir: Path) -> dict[str, int]:
    """Restore the records' trials, logs and carried runs into `workdir` (what it lacks); counts."""
    _check_records(records)
    return {"trials": restore_cells(records, workdir), "logs": len(restore_logs(records, workdir)),
            "carried": len(restore_carried(records, workdir))}
