"""`tfs pipeline`: collect → validate → convert → train world models → train policies → bench → report."""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from tfs_cli.config import load_preset
from tfs_cli.errors import TfsError
from tfs_cli.workspace import REPORT


def _duration(seconds: float) -> str:
    minutes, secs = divmod(int(round(seconds)), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}h{minutes:02d}m" if hours else f"{minutes}m{secs:02d}s"


LOCK = Path(".tfs-pipeline.lock")        # in the working folder: one pipeline at a time


def _lock_folder():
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


def _restore_unneeded_runs(records: Path, stages: list) -> bool:
    """Restore from `records` the run records of the jobs the plan no longer needs (and of the world
    models whose evaluation is all that needs them), so the next archive keeps them; whether any came back."""
    from tfs_cli.cli.stages import restorable
    from tfs_cli.report.restore import restore_run

    wanted = restorable(stages) + [s for s in stages if s.recorded]
    return any([restore_run(records, Path("."), s.run) for s in wanted if s.run is not None])


def pipeline(
    preset: Annotated[str, typer.Option("--preset", help="quick (minutes, every stage), cpu (the full tables) or "
                                        "paper (the paper's sizes, GPUs), or a YAML file.")] = "quick",
    out: Annotated[Path, typer.Option("--out",
                                      help="Working folder: data/, runs/ and results/ go under it.")] = Path("."),
    dry_run: Annotated[bool, typer.Option("--dry-run", help="Print the plan and its time estimate, and stop.")] = False,
    recalibrate: Annotated[bool, typer.Option("--recalibrate", help="Measure the rates behind the estimate again "
                                              "(after the machine was busy while they were measured).")] = False,
    records: Annotated[Path, typer.Option("--records", help="Continue the run archived there (`tfs archive`, e.g. "
                                          "results/cpu) in a working folder that lacks it: its trials, logs and "
                                          "carried weights are restored, the data collected again and checked "
                                          "against its manifests.")] = None,
) -> None:
    """Run the whole chain in a working folder, skipping every stage whose outputs are complete."""
    from tfs_cli.cli import schedule
    from tfs_cli.cli.calibration import load_or_calibrate
    from tfs_cli.cli.stages import WORKSPACE, measured_times, plan_stages, record_stage_time
    from tfs_cli.report import restore
    from tfs_cli.report.archive import check_dataset, check_store

    cfg = load_preset(preset)
    records = records.resolve() if records is not None else None
    out.mkdir(parents=True, exist_ok=True)
    os.chdir(out)
    preset_arg = preset if preset in ("test", "quick", "cpu", "paper") else str(Path(preset).resolve())
    console = Console()
    workers = cfg["pipeline"]["workers"]
    lock = None if dry_run and records is None else _lock_folder()     # a plain dry run only reads the folder
    if records is not None:
        counts = restore.restore(records, Path("."))
        console.print(f"restored from {records}: {counts['trials']} trials, {counts['logs']} logs, "
                      f"{counts['carried']} runs with their weights")
    rates = load_or_calibrate(cfg, WORKSPACE.runs, workers, console, again=recalibrate)
    stages = plan_stages(preset_arg, cfg, rates)
    while records is not None and _restore_unneeded_runs(records, stages):
        stages = plan_stages(preset_arg, cfg, rates)           # what the restored records make unneeded
    estimates = {s.name: s.estimate_s for s in stages}
    table = Table(title=f"tfs pipeline --preset {preset} in {Path.cwd()}")
    for column in ("stage", "command", "estimate"):
        table.add_column(column)
    for stage in stages:
        table.add_row(stage.name, stage.command.line(), "not needed (recorded)" if stage.recorded
                      else "done" if stage.done else _duration(stage.estimate_s))
    console.print(table)
    left = [s for s in stages if not s.done]
    console.print(f"to run: {len(left)} of {len(stages)} stages, about {_duration(schedule.simulate(left, workers))} "
                  f"(the trainings {workers} at a time; {_duration(sum(s.estimate_s for s in left))} one after another)")
    if dry_run:
        return
    started = time.perf_counter()
    ran: dict[str, float] = {}

    def finished_stage(stage, status: str, seconds: float) -> None:
        record_stage_time(stage.name, status, seconds, estimate_s=estimates.get(stage.name))
        if status == "ran":
            ran[stage.name] = seconds

    def run_alone(stage) -> None:
        stage = next(s for s in plan_stages(preset_arg, cfg, rates) if s.name == stage.name)   # inputs may be new
        console.rule(f"[bold]{stage.name}[/]  {stage.command.line()}")
        start, status = time.perf_counter(), "interrupted"
        try:
            stage.command()
            if records is not None and stage.command.words == "collect":     # the records' data, made again
                check_dataset(records, stage.command.arguments["out"])
            if records is not None and stage.command.words == "convert":
                check_store(records, stage.command.arguments["out"])
            status = "ran"
        except typer.Exit:              # `tfs validate` found problems: it has listed them, and the chain goes on
            status = "ran"
        except TfsError as exc:
            status = "failed"
            raise TfsError(f"stage '{stage.name}' failed: {exc}") from None     # the chain adds how to continue
        finally:
            finished_stage(stage, status, time.perf_counter() - start)

    try:
        schedule.run(left, workers, run_alone, finished_stage, console)
    except TfsError as exc:
        raise TfsError(f"{exc} — fix it and rerun `tfs pipeline --preset {preset}` to continue") from None
    measured = measured_times()
    result = Table(title=f"pipeline finished in {_duration(time.perf_counter() - started)}")
    for column in ("stage", "status", "estimate", "wall", "wall ÷ estimate", "measured over every run"):
        result.add_column(column)
    for stage in stages:
        seconds = ran.get(stage.name)
        result.add_row(stage.name, "skipped (recorded)" if stage.recorded else "skipped (complete)" if stage.done
                       else "ran",
                       "–" if stage.done else _duration(estimates[stage.name]),
                       _duration(seconds) if seconds else "–",
                       f"{seconds / estimates[stage.name]:.2f}" if seconds and estimates[stage.name] > 0 else "–",
                       _duration(measured[stage.name]) if stage.name in measured else "–")
    console.print(result)
    console.print(f"measured duration of the whole pipeline in this folder, summed over its runs: "
                  f"{_duration(sum(measured.get(s.name, 0.0) for s in stages))}"
                  + ("" if all(s.name in measured for s in stages) else
                     f" ({sum(s.name not in measured for s in stages)} stages were complete before any logged run)"))
    console.print(f"tables: {Path.cwd() / WORKSPACE.pipeline_results / REPORT}")
    lock.close()
