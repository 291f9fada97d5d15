"""`tfs collect` and `tfs tasks`."""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn
from rich.table import Table

from tfs_cli.cli.common import Overrides, Preset


def collect(
    task: Annotated[str, typer.Option("--task", help="Task setting (see `tfs tasks`) or a task YAML file.")],
    episodes: Annotated[int, typer.Option("--episodes", min=1,
                                          help="Episodes to hold when done (successes, unless --keep-failures).")] = 50,
    out: Annotated[Path, typer.Option("--out", help="Dataset folder (default: data/<task>).")] = None,
    seed: Annotated[int, typer.Option("--seed", help="First seed (default 0); episode seeds are seed, seed+1, ...; "
                                      "--resume keeps the dataset's and refuses another.")] = None,
    workers: Annotated[int, typer.Option("--workers", min=1,
                                         help="Recording processes.")] = min(2, os.cpu_count() or 1),
    resume: Annotated[bool, typer.Option("--resume", help="Continue an existing dataset to --episodes.")] = False,
    keep_failures: Annotated[bool, typer.Option("--keep-failures",
                                                help="Also keep episodes the expert failed.")] = False,
    no_rgb: Annotated[bool, typer.Option("--no-rgb", help="Record without the wrist camera.")] = False,
    preset: Preset = "cpu",
    overrides: Overrides = None,
) -> None:
    """Record scripted-expert episodes of a task setting into HDF5 files with a manifest."""
    from tfs_cli.collect import collect as run
    from tfs_cli.collect import collect_plan

    plan = collect_plan(task, episodes, out, preset, overrides, seed, workers, resume, keep_failures, rgb=not no_rgb)
    console = Console()
    started, sim_seconds = time.perf_counter(), [0.0]
    columns = (TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
               TextColumn("{task.fields[rate]:.2f} ep/s · success {task.fields[success]} · {task.fields[rt]:.1f}x real time"),
               TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn())
    with Progress(*columns, console=console) as bar:
        progress = bar.add_task(plan.spec["name"], total=episodes, rate=0.0, success="–", rt=0.0)

        def on_episode(manifest, attrs) -> None:
            counts = manifest.counts()
            wall = time.perf_counter() - started
            sim_seconds[0] += attrs["duration_s"]
            held = counts["episodes"] if keep_failures else counts["successes"]
            bar.update(progress, completed=held, rate=counts["attempts"] / wall,
                       success=f"{counts['successes']}/{counts['attempts']}", rt=sim_seconds[0] / wall)

        manifest = run(plan, on_episode)
    _summary(console, manifest, plan.out, time.perf_counter() - started, sim_seconds[0])


def _summary(console: Console, manifest, out: Path, wall: float, sim_seconds: float) -> None:
    import numpy as np

    counts = manifest.counts()
    entries = manifest.episodes
    table = Table(title=f"{manifest.task} ({manifest.setting}) → {out}", title_justify="left", show_header=False)
    table.add_column("", style="bold")
    table.add_column("")
    rate = counts["success_rate"]
    table.add_row("episodes held", str(counts["episodes"]))
    table.add_row("expert success", f"{counts['successes']}/{counts['attempts']}" + (f" ({rate:.0%})" if rate is not None else ""))
    if entries:
        table.add_row("mean score", f"{np.mean([e.score for e in entries]):.3f}")
        table.add_row("frames", f"{counts['frames']} ({counts['frames'] / 30:.0f} s of 30 Hz data)")
        recoveries = [ev["recovery_time"] for e in entries for ev in e.events if ev.get("recovery_time") is not None]
        events = sum(len(e.events) for e in entries)
        if events:
            table.add_row("perturbations", f"{events}; recovery {np.mean(recoveries):.2f} s mean" if recoveries else str(events))
        size = sum((out / e.file).stat().st_size for e in entries)
        table.add_row("size", f"{size / 1e6:.1f} MB ({size / max(counts['frames'], 1) * 900 / 1e6:.2f} MB per 30 s)")
    if sim_seconds:
        table.add_row("this run", f"{sim_seconds:.0f} s of episodes in {wall:.0f} s ({sim_seconds / wall:.1f}x real time)")
    console.print(table)


def tasks() -> None:
    """List the task settings, one line each."""
    from tfs_cli.sim.tasks.spec import load_task_spec, task_names

    table = Table(show_header=True, header_style="bold")
    for column in ("task", "title", "setting", "horizon"):
        table.add_column(column)
    for name in task_names():
        spec = load_task_spec(name)
        table.add_row(name, spec["title"], spec["setting"], f"{spec['horizon_s']:g} s")
    Console().print(table)
