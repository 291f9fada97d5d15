"""`tfs bench`: the completion-score benchmark, with a live table of mean scores per cell."""

from __future__ import annotations

import os
import time
from collections import Counter, defaultdict
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console, Group
from rich.live import Live
from rich.markup import escape
from rich.table import Table
from rich.text import Text

from tfs_cli.cli.common import Overrides, Preset
from tfs_cli.workspace import TRIALS, Workspace

if TYPE_CHECKING:
    from tfs_cli.trials import TrialRecord

WORKSPACE = Workspace()


def bench(
    methods: Annotated[str, typer.Option("--methods",
                                         help="Methods, comma-separated (expert: the scripted demonstrators; "
                                              "zero, mean, replay: the reference rows). Default: tacforesight "
                                              "(none with --ablations or --policy).")] = None,
    baselines: Annotated[str, typer.Option("--baselines",
                                           help="Baselines to add: dp,dp_tf,kinedex,foar,rdp or all.")] = "",
    ablations: Annotated[str, typer.Option("--ablations", help="Table III variants to add on wiping, wiping_p and "
                                           "swiping_p (with tacforesight), comma-separated or all.")] = "",
    policy: Annotated[str, typer.Option("--policy",
                                        help="Bench your own policy: module.path:factory or file.py:factory; "
                                             "factory(setting, preset) returns an object with reset(seeds) and "
                                             "act(observation).")] = None,
    name: Annotated[str, typer.Option("--name", help="Method name the --policy is recorded under. Default: the "
                                      "factory's name.")] = None,
    tasks: Annotated[str, typer.Option("--tasks",
                                       help="Task settings, comma-separated, or all (Table I's eight).")] = "all",
    trials: Annotated[int, typer.Option("--trials", min=1,
                                        help="Trials per method and setting. Default: the preset's (20).")] = None,
    runs: Annotated[Path, typer.Option("--runs",
                                       help="Folder holding policy/<method>/<setting>/ checkpoints.")] = WORKSPACE.runs,
    out: Annotated[Path, typer.Option("--out", help="Results folder. Default: results/<timestamp>, or results/latest "
                                      "with --resume.")] = None,
    workers: Annotated[int, typer.Option("--workers", min=1,
                                         help="Worker processes (Ray CPUs).")] = min(2, os.cpu_count() or 1),
    backend: Annotated[str, typer.Option("--backend", help="local (processes) or ray.")] = "local",
    ray_address: Annotated[str, typer.Option("--ray-address",
                                             help="Ray cluster to join. Default: start a local one.")] = None,
    videos: Annotated[str, typer.Option("--videos", help="Videos of failures, all trials, or none.")] = "none",
    resume: Annotated[bool, typer.Option("--resume",
                                         help="Continue a results folder: run only trials without a record.")] = False,
    train_seed: Annotated[int, typer.Option("--train-seed", min=0,
                                            help="Training seed of the policies: bench runs/policy/<method>/"
                                                 "<setting>-seed<s> (seed 0: <setting>), each trained with "
                                                 "train_policy.seed s; the records carry it.")] = 0,
    seed_base: Annotated[int, typer.Option("--seed-base", min=0,
                                           help="First evaluation seed: trial k runs seed_base + k. "
                                                "Default: the preset's (100000).")] = None,
    preset: Preset = "cpu",
    overrides: Overrides = None,
) -> None:
    """Roll out every method on every task setting for --trials paired trials; one JSON line per trial."""
    from tfs_cli.bench.request import bench_plan
    from tfs_cli.bench.run import run_bench

    plan = bench_plan(methods, baselines, ablations, policy, name, tasks, trials, runs, out, workers, backend,
                      ray_address, videos, resume, train_seed, seed_base, preset, overrides)
    console = Console()
    board = _Board(plan)
    live = Live(console=console, refresh_per_second=2)
    shown = False

    def on_start(pending: int) -> None:          # the checks have passed: show the table
        nonlocal shown
        shown = True
        for warning in plan.warnings:
            console.print(f"[yellow]warning:[/yellow] {escape(warning)}")
        board.start(pending)
        live.update(board.render())
        live.start()

    def on_record(record: TrialRecord) -> None:
        board.add(record)
        live.update(board.render())

    try:
        stats = run_bench(plan, on_start=on_start, on_record=on_record)
    finally:
        live.stop()
        if shown and not console.is_terminal:
            console.line()                       # rich ends a non-terminal live frame without a newline
    _summary(console, plan, board, stats)


class _Board:
    """Running scores per (method, setting) of this results folder."""

    def __init__(self, plan):
        self.plan = plan
        self.scores: dict[tuple[str, str], list[float]] = defaultdict(list)
        self.failures: Counter[str] = Counter()
        self.started, self.new, self.pending = time.perf_counter(), 0, 0

    def start(self, pending: int) -> None:
        from tfs_cli.trials import read_records

        for record in read_records(self.plan.out / TRIALS)[0]:
            self.scores[record.method, record.setting].append(record.score)
        self.started, self.pending = time.perf_counter(), pending

    def _cell(self, method: str, setting: str) -> str:
        if (method, setting) not in self.plan.cells:
            return ""
        scores, trials = self.scores.get((method, setting), []), self.plan.trials
        mean = f"{100 * sum(scores) / len(scores):.0f}%" if scores else "–"
        return mean if len(scores) >= trials else f"{mean} [dim]{len(scores)}/{trials}[/]"

    def add(self, record: TrialRecord) -> None:
        self.scores[record.method, record.setting].append(record.score)
        self.new += 1
        if record.failure and record.failure != "timeout":
            self.failures[record.failure.split(":")[0]] += 1

    def render(self) -> Group:
        """Mean score and trials done per cell; the longer of methods and settings runs down the rows."""
        plan = self.plan
        by_method = len(plan.methods) >= len(plan.settings)
        rows, columns = (plan.methods, plan.settings) if by_method else (plan.settings, plan.methods)
        table = Table(header_style="bold")
        table.add_column("method" if by_method else "setting")
        for column in columns:
            table.add_column(column, justify="right")
        for row in rows:
            table.add_row(row, *(self._cell(*((row, c) if by_method else (c, row))) for c in columns))
        wall = time.perf_counter() - self.started
        rate = self.new / wall if wall > 0 else 0.0
        eta = (self.pending - self.new) / rate if rate > 0 else float("nan")
        line = f"{plan.out}: {self.new}/{self.pending} trials this run · {rate:.2f} trials/s · {wall:.0f} s"
        if self.new < self.pending and rate > 0:
            line += f" · ETA {eta / 60:.1f} min"
        if self.failures:
            line += " · failures: " + ", ".join(f"{n} {k}" for k, n in self.failures.most_common())
        return Group(table, Text(line, style="dim"))


def _summary(console: Console, plan, board: _Board, stats) -> None:
    if stats.trials:
        cost = stats.cost
        total = sum(cost.values())
        parts = ", ".join(f"{name} {cost[key] / stats.trials:.2f} s ({100 * cost[key] / total:.0f}%)" for key, name in
                          (("sim_s", "simulation"), ("policy_s", "inference"), ("setup_s", "setup")))
        console.print(f"per trial: {parts}")
    console.print(f"records: {plan.out / TRIALS} ({sum(len(v) for v in board.scores.values())} trials)")
