"""`tfs pipeline` in its working folder from start to end: one pipeline at a time in a folder (the lock
file), the records of a run archived elsewhere restored (`--records`), the rates measured once per
preset and machine, the stages planned, and those left run by the schedule, each run's wall time
logged to the stage-time log."""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import IO

from tfs_cli.config import load_preset
from tfs_cli.errors import TfsError
from tfs_cli.pipeline import schedule
from tfs_cli.pipeline.calibration import load_or_calibrate
from tfs_cli.pipeline.outputs import WORKSPACE
from tfs_cli.pipeline.plan import plan_stages
from tfs_cli.pipeline.stages import Stage, restorable
from tfs_cli.pipeline.times import record_stage_time

LOCK = Path(".tfs-pipeline.lock")        # in the working folder: one pipeline at a time
PRESETS = ("test", "quick", "cpu", "paper")


def lock_folder() -> IO:
    """Hold the working folder's lock for this process's life (the open file keeps it); refuse a second
    pipeline in the same folder, whose collects and trainings would write the same files."""
    import fcntl

    handle = LOCK.open("a+")
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        handle.seek(0)
        holder = handle.read().strip() or "unknown"
        handle.close()
        raise TfsError(f"another tfs pipeline is running in {Path.cwd()} (pid {holder}): let it finish or stop it "
                       "(Ctrl-C) before starting one here") from None
    handle.truncate(0)
    handle.write(f"{os.getpid()}\n")
    handle.flush()
    return handle


@dataclass
class Pipeline:
    """A pipeline planned in its working folder (the current one): the preset as given and as its stages
    name it (a YAML file by its absolute path), the rates, the archive it continues, its stages, and
    the folder's lock (None for a plain dry run, which only reads the folder)."""

    preset: str
    preset_arg: str
    cfg: dict
    rates: dict
    records: Path | None
    stages: list[Stage]
    lock: IO | None

    @property
    def workers(self) -> int:
        return self.cfg["pipeline"]["workers"]

    @property
    def left(self) -> list[Stage]:
        """The stages to run: those not done."""
        return [s for s in self.stages if not s.done]

    def plan(self) -> list[Stage]:
        """The stages as the working folder now stands."""
        return plan_stages(self.preset_arg, self.cfg, self.rates)


def _restore_unneeded_runs(records: Path, stages: list[Stage]) -> bool:
    """Restore from `records` the run records of the jobs the plan no longer needs (and of the world
    models whose evaluation is all that needs them), so the next archive keeps them; whether any came back."""
    from tfs_cli.report.restore import restore_run

    wanted = restorable(stages) + [s for s in stages if s.recorded]
    return any([restore_run(records, Path("."), s.run) for s in wanted if s.run is not None])


def prepare(preset: str, out: Path, records: Path | None, recalibrate: bool, dry_run: bool, console) -> Pipeline:
    """Work in `out` (made if absent; the current folder from here on): take its lock (not for a plain
    `dry_run`), restore the archive `records` into it, measure the rates (`recalibrate`: again) and
    plan the stages, with the runs the restored records make unneeded restored too."""
    from tfs_cli.report import restore

    cfg = load_preset(preset)
    records = records.resolve() if records is not None else None
    preset_arg = preset if preset in PRESETS else str(Path(preset).resolve())
    out.mkdir(parents=True, exist_ok=True)
    os.chdir(out)
    lock = None if dry_run and records is None else lock_folder()
    if records is not None:
        counts = restore.restore(records, Path("."))
        console.print(f"restored from {records}: {counts['trials']} trials, {counts['logs']} logs, "
                      f"{counts['carried']} runs with their weights")
    rates = load_or_calibrate(cfg, WORKSPACE.runs, cfg["pipeline"]["workers"], console, again=recalibrate)
    pipeline = Pipeline(preset, preset_arg, cfg, rates, records, [], lock)
    pipeline.stages = pipeline.plan()
    while records is not None and _restore_unneeded_runs(records, pipeline.stages):
        pipeline.stages = pipeline.plan()           # what the restored records make unneeded
    return pipeline


def _run_alone(pipeline: Pipeline, console, finished_stage: Callable[[Stage, str, float], None],
               stage: Stage) -> None:
    """Run a stage that runs alone in this process, planned again (its inputs may be new); data made
    again for an archive's records must match them."""
    from tfs_cli.report.archive import check_dataset, check_store

    stage = next(s for s in pipeline.plan() if s.name == stage.name)
    console.rule(f"[bold]{stage.name}[/]  {stage.command.line()}")
    start, status, records = time.perf_counter(), "interrupted", pipeline.records
    try:
        stage.command()
        if records is not None and stage.command.words == "collect":     # the records' data, made again
            check_dataset(records, stage.command.arguments["out"])
        if records is not None and stage.command.words == "convert":
            check_store(records, stage.command.arguments["out"])
        status = "ran"
    except TfsError as exc:
        status = "failed"
        raise TfsError(f"stage '{stage.name}' failed: {exc}") from None     # the chain adds how to continue
    finally:
        finished_stage(stage, status, time.perf_counter() - start)


def execute(pipeline: Pipeline, console) -> dict[str, float]:
    """Run the stages left by the schedule, logging each run (its status, wall seconds and the plan's
    estimate); returns the wall seconds of each stage that ran to its end. A failure is one TfsError
    line that ends with how to continue."""
    estimates = {s.name: s.estimate_s for s in pipeline.stages}
    ran: dict[str, float] = {}

    def finished_stage(stage: Stage, status: str, seconds: float) -> None:
        record_stage_time(stage.name, status, seconds, estimate_s=estimates.get(stage.name))
        if status == "ran":
            ran[stage.name] = seconds

    try:
        schedule.run(pipeline.left, pipeline.workers, partial(_run_alone, pipeline, console, finished_stage),
                     finished_stage, console)
    except TfsError as exc:
        raise TfsError(f"{exc} — fix it and rerun `tfs pipeline --preset {pipeline.preset}` to continue") from None
    return ran
