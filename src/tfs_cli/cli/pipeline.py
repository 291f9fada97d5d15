"""`tfs pipeline`: collect → validate → convert → train world models → train policies → bench → report
(the plan and its run: tfs_cli.pipeline)."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from tfs_cli.workspace import REPORT, Workspace


def _duration(seconds: float) -> str:
    minutes, secs = divmod(int(round(seconds)), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}h{minutes:02d}m" if hours else f"{minutes}m{secs:02d}s"


def _plan_table(preset: str, stages: list) -> Table:
    table = Table(title=f"tfs pipeline --preset {preset} in {Path.cwd()}")
    for column in ("stage", "command", "estimate"):
        table.add_column(column)
    for stage in stages:
        table.add_row(stage.name, stage.command.line(), "not needed (recorded)" if stage.recorded
                      else "done" if stage.done else _duration(stage.estimate_s))
    return table


def _summary_table(stages: list, ran: dict[str, float], measured: dict[str, float], wall_s: float) -> Table:
    result = Table(title=f"pipeline finished in {_duration(wall_s)}")
    for column in ("stage", "status", "estimate", "wall", "wall ÷ estimate", "measured over every run"):
        result.add_column(column)
    for stage in stages:
        seconds, estimate = ran.get(stage.name), stage.estimate_s
        result.add_row(stage.name, "skipped (recorded)" if stage.recorded else "skipped (complete)" if stage.done
                       else "ran",
                       "–" if stage.done else _duration(estimate),
                       _duration(seconds) if seconds else "–",
                       f"{seconds / estimate:.2f}" if seconds and estimate > 0 else "–",
                       _duration(measured[stage.name]) if stage.name in measured else "–")
    return result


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
    from tfs_cli.pipeline.run import execute, prepare
    from tfs_cli.pipeline.schedule import simulate
    from tfs_cli.pipeline.times import measured_times

    console = Console()
    planned = prepare(preset, out, records, recalibrate, dry_run, console)
    stages, left, workers = planned.stages, planned.left, planned.workers
    console.print(_plan_table(preset, stages))
    console.print(f"to run: {len(left)} of {len(stages)} stages, about {_duration(simulate(left, workers))} "
                  f"(the trainings {workers} at a time; {_duration(sum(s.estimate_s for s in left))} one after another)")
    if dry_run:
        return
    started = time.perf_counter()
    ran = execute(planned, console)
    measured = measured_times()
    console.print(_summary_table(stages, ran, measured, time.perf_counter() - started))
    console.print(f"measured duration of the whole pipeline in this folder, summed over its runs: "
                  f"{_duration(sum(measured.get(s.name, 0.0) for s in stages))}"
                  + ("" if all(s.name in measured for s in stages) else
                     f" ({sum(s.name not in measured for s in stages)} stages were complete before any logged run)"))
    console.print(f"tables: {Path.cwd() / Workspace().pipeline_results / REPORT}")
    planned.lock.close()
