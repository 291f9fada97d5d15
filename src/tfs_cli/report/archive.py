"""The records of a working folder, without weights: what a results folder needs for anyone to
regenerate the tables and check how they were made (`tfs archive`).

    OUT/trials.jsonl, OUT/bench.json          the bench's records (from the results folder given, or
                                              merged from the bench folders under it: the pipeline's
                                              one per setting)
    OUT/runs/<run>/config.yaml, metrics.jsonl, eval.json, figures/fig5a.json, figures/fig5b.json
                                              every training run's configuration, its logged steps and
                                              (world models) its evaluation and Fig. 5's summaries
    OUT/runs/pipeline_stage_times.jsonl, OUT/runs/pipeline_calibration.json
                                              the pipeline's stage log and its measured rates
    OUT/data/<task>/dataset.json              every dataset's manifest (episodes, seeds, presets)
    OUT/data/store.json                       the training store's fingerprint, sha256 and size
    OUT/carry/<run>/                          with --carry: the weights of a run a resumed pipeline still
                                              needs (`tfs pipeline --records`, tfs_cli.report.restore)

An archive into an existing OUT adds to it: what the working folder holds replaces OUT's copy, and what
it lacks is kept (the cells it has not benched, the runs it has not restored), so archiving a resumed
run midway never loses records; data that differ from OUT's manifests are refused. The folder is built
under a temporary name and then takes OUT's place, so it is never half written.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import shutil
from pathlib import Path

from tfs_cli.data.manifest import MANIFEST
from tfs_cli.errors import TfsError
from tfs_cli.trials import cell_name, merge_plans, read_lines, read_plan
from tfs_cli.workspace import CONFIG, EVAL, FIGURES, METRICS, MODEL, PLAN, STATE, TRAIN_WEIGHTS, TRIALS, Workspace

RUN_FILES = (CONFIG, METRICS, EVAL, f"{FIGURES}/fig5a.json", f"{FIGURES}/fig5b.json")   # a run's records
CARRY = "carry"                                  # OUT/carry/<run relative to the working folder>/
WEIGHTS = (MODEL, TRAIN_WEIGHTS, STATE)          # what --carry keeps of a run
EPISODE_KEYS = ("seed", "success", "score", "frames", "events", "estimate_error")   # what re-collected data must repeat


def sha256(path: Path, block: int = 1 << 24) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as f:
        while chunk := f.read(block):
            digest.update(chunk)
    return "sha256:" + digest.hexdigest()


def store_record(path: Path) -> dict:
    """A training store's identity: its content fingerprint (episode table, stream shapes, attributes),
    the file's sha256 and size, and its sources."""
    from tfs_cli.data.store import TrainingStore

    store = TrainingStore(path)
    try:
        sources = json.loads(store.file.attrs.get("sources", "[]"))
        return {"file": path.name, "fingerprint": store.fingerprint, "sha256": sha256(path),
                "bytes": path.stat().st_size, "episodes": int(len(store.episodes["length"])),
                "frames": int(store.episodes["length"].sum()), "sources": sources}
    finally:
        store.close()


def bench_folders(results: Path) -> list[Path]:
    """The bench folders whose records go in: `results` itself, or the folders under it, at any depth,
    that hold a bench (the pipeline benches each cell into `results/pipeline/<setting>/<method>`; the
    `latest` links beside them are left out)."""
    if (results / TRIALS).exists():
        return [results]
    return sorted(p.parent for p in results.glob(f"**/{PLAN}") if (p.parent / TRIALS).exists()
                  and not p.parent.is_symlink())


def _copy_bench(results: Path, tmp: Path) -> int:
    """trials.jsonl and bench.json from the bench folders of `results` (several: their trials one after
    the other, their plans merged); the trials they hold. Each trial's line is checked and copied as it
    stands (`tfs_cli.trials.read_lines`)."""
    folders = bench_folders(results)
    if not folders:
        return 0
    lines = [line for folder in folders for line, _ in read_lines(folder / TRIALS)[0]]
    (tmp / TRIALS).write_text("".join(f"{line}\n" for line in lines))
    if len(folders) == 1 and (folders[0] / PLAN).exists():
        shutil.copy2(folders[0] / PLAN, tmp / PLAN)
    elif len(folders) > 1:
        plans = [read_plan(folder / PLAN) for folder in folders]
        for key in ("preset", "seed_base"):
            for folder, plan in zip(folders[1:], plans[1:], strict=True):
                if plan[key] != plans[0][key]:
                    raise TfsError(f"{folder} was benched with {key} {plan[key]!r}, {folders[0]} with "
                                   f"{plans[0][key]!r}: one archive holds one configuration, archive them apart")
        merged = functools.reduce(lambda old, new: merge_plans(old, new, results), plans)
        (tmp / PLAN).write_text(json.dumps(merged, indent=2) + "\n")
    return len(lines)


def _copy_records(workdir: Path, results: Path, tmp: Path) -> dict[str, int]:
    ws = Workspace.under(workdir)
    counts = {"trials": _copy_bench(results, tmp), "runs": 0, "datasets": 0}
    if ws.runs.exists():
        for config in sorted(ws.runs.rglob(CONFIG)):
            folder = config.parent
            if (folder.parent / CONFIG).exists():          # a policy's copy of the world model it reads
                continue
            target = tmp / "runs" / folder.relative_to(ws.runs)
            target.mkdir(parents=True, exist_ok=True)
            for name in RUN_FILES:
                if (folder / name).exists():
                    (target / name).parent.mkdir(parents=True, exist_ok=True)
                    shutil.copy2(folder / name, target / name)
            counts["runs"] += 1
        for log in (ws.stage_times, ws.runs / "pipeline_calibration.json"):
            if log.exists():
                (tmp / "runs").mkdir(exist_ok=True)
                shutil.copy2(log, tmp / "runs" / log.name)
    if ws.data.exists():
        for manifest in sorted(ws.data.glob(f"*/{MANIFEST}")):
            target = tmp / "data" / manifest.parent.name
            target.mkdir(parents=True, exist_ok=True)
            shutil.copy2(manifest, target / MANIFEST)
            counts["datasets"] += 1
        if ws.store.exists():
            (tmp / "data").mkdir(exist_ok=True)
            (tmp / "data" / "store.json").write_text(json.dumps(store_record(ws.store), indent=2) + "\n")
    return counts


def _episodes(manifest: Path) -> list[dict]:
    return [{k: e.get(k) for k in EPISODE_KEYS} for e in json.loads(manifest.read_text()).get("episodes", [])]


def check_dataset(records: Path, folder: Path, complete: bool = True) -> None:
    """Refuse a re-collected dataset whose episodes differ from the records' manifest of it, episode by
    seed (a dataset being collected lists its episodes as its workers finish them), or, with `complete`,
    hold fewer. A dataset that holds more episodes than the records (they were archived while it was
    being collected) may hold seeds they lack."""
    recorded = records / "data" / folder.name / MANIFEST
    if not recorded.exists():
        return
    old, new = _episodes(recorded), _episodes(folder / MANIFEST)
    by_seed = {e["seed"]: e for e in old}
    for now in new:
        before = by_seed.get(now["seed"])
        if before == now or (before is None and len(new) > len(old)):
            continue
        if before is None:
            what = "not in the records"
        else:
            field = next(k for k in EPISODE_KEYS if before[k] != now[k])
            what = f"{field} {now[field]!r}, recorded {before[field]!r}"
        raise TfsError(f"{folder} differs from the records' {recorded} (episode of seed {now['seed']}: {what}): "
                       "these records were made on other data; archive this run into another folder")
    if complete and len(new) < len(old):
        raise TfsError(f"{folder} holds {len(new)} episodes, the records' {recorded} {len(old)}: collect them all")


def check_store(records: Path, store: Path) -> None:
    """Refuse a rebuilt training store whose content fingerprint differs from the records' one."""
    from tfs_cli.data.store import TrainingStore

    recorded = records / "data" / "store.json"
    if not recorded.exists():
        return
    expected = json.loads(recorded.read_text())["fingerprint"]
    opened = TrainingStore(store)
    try:
        fingerprint = opened.fingerprint
    finally:
        opened.close()
    if fingerprint != expected:
        raise TfsError(f"{store} has fingerprint {fingerprint}, the records' {recorded} {expected}: the records "
                       "were made on another store; archive this run into another folder")


def _keep_old(out: Path, tmp: Path) -> None:
    """Add to the archive being written at `tmp` what the existing archive `out` holds and `tmp` lacks:
    the trials of the cells `tmp` has none of (their plan merged in) and every other file."""
    new_cells = {record.key[:3] for _, record in read_lines(tmp / TRIALS)[0]}     # (method, setting, training seed)
    kept = [line for line, record in read_lines(out / TRIALS)[0] if record.key[:3] not in new_cells]
    if kept:
        old_plan = read_plan(out / PLAN)
        names = {cell_name(*cell) for cell in new_cells}
        benched = {cell[:2] for cell in new_cells}
        old_plan |= {"cells": [c for c in old_plan["cells"] if tuple(c) not in benched],
                     "checkpoints": {k: v for k, v in old_plan["checkpoints"].items() if k not in names},
                     "cost": {k: v for k, v in old_plan["cost"].items() if k not in names}}
        plan = merge_plans(old_plan, read_plan(tmp / PLAN), out) if (tmp / PLAN).exists() else old_plan
        (tmp / PLAN).write_text(json.dumps(plan, indent=2) + "\n")
        with (tmp / TRIALS).open("a") as trials:
            trials.writelines(f"{line}\n" for line in kept)
    for path in sorted(out.rglob("*")):
        target = tmp / path.relative_to(out)
        if path.is_file() and path.name not in (TRIALS, PLAN) and (not target.exists() or _longer(path, target)):
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(path, target)


def _longer(old: Path, new: Path) -> bool:
    """Whether `old` is a dataset manifest with more episodes than `new` (a dataset still being collected)."""
    if old.name != MANIFEST:
        return False
    return len(_episodes(old)) > len(_episodes(new))


def carry(workdir: Path, run: Path, tmp: Path) -> None:
    """Copy the weights of `run` (relative to `workdir`) into an archive being written at `tmp`."""
    source = workdir / run
    if not (source / MODEL).exists() and not (source / STATE).exists():
        raise TfsError(f"--carry {run}: {source} holds no weights ({MODEL} or {STATE}): give a run folder "
                       "relative to the working folder, e.g. runs/wm/default")
    target = tmp / CARRY / run
    target.mkdir(parents=True, exist_ok=True)
    for name in WEIGHTS:
        if (source / name).exists():
            shutil.copy2(source / name, target / name)


def archive(workdir: Path, results: Path, out: Path, carried: list[Path] = ()) -> dict[str, int]:
    """Copy the records of `workdir` (and the bench records of `results`) into `out`, adding to it,
    with the weights of the `carried` runs (paths relative to `workdir`); returns how many trials, runs
    and datasets it holds."""
    if not workdir.is_dir():
        raise TfsError(f"{workdir} is not a folder: give the working folder of `tfs pipeline` (or of your commands)")
    if out.resolve() == results.resolve():
        raise TfsError(f"--out {out} is the bench's results folder: archive into another folder, e.g. results/cpu")
    ws = Workspace.under(workdir)
    if out.is_dir():
        for manifest in sorted(ws.data.glob(f"*/{MANIFEST}")):
            check_dataset(out, manifest.parent, complete=False)     # a dataset still being collected
        if ws.store.exists():
            check_store(out, ws.store)
    tmp = out.with_name(f".{out.name}.partial-{os.getpid()}")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    try:
        counts = _copy_records(workdir, results, tmp)
        for run in carried:
            carry(workdir, run, tmp)
        if not any(counts.values()):
            raise TfsError(f"{workdir} holds no records (no trials under {results}, no runs, no datasets): "
                           "give the working folder the pipeline ran in")
        if out.is_dir():
            _keep_old(out, tmp)
            counts["trials"] = len(read_lines(tmp / TRIALS)[0])
        old = out.with_name(f".{out.name}.old-{os.getpid()}")
        if out.exists():
            out.rename(old)
        tmp.rename(out)
        shutil.rmtree(old, ignore_errors=True)
        return counts
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

