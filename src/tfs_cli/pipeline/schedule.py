"""How `tfs pipeline` runs its stages on the machine's cores, and the wall time that takes.

A stage that runs alone (collect, validate, convert, report: they use every core themselves)
waits for every stage before it, and every stage after it waits for it. Between two such stages
the jobs (trainings, evaluations, a cell's bench) run `workers` at a time, each in its own process
on one thread (two single-thread trainings side by side do about 1.9 times the work of one, a
two-thread one about 1.5 times), each after the stages it `needs`: of the ready ones the lowest
`group` first (world models, then setting by setting), the longest of it first. `simulate` plays that schedule on the
estimates, `run` plays it for real: a job's output goes to `<run folder>/stage.log` (or
runs/logs/), and the live table shows each running job's step, rate and time left. A job that
fails holds back only the stages that need it: the other jobs go on (an unattended run of many
hours keeps working), and the run ends with the failures once nothing else can start.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
import time
from collections.abc import Callable
from pathlib import Path

from rich.live import Live
from rich.table import Table

from tfs_cli.errors import TfsError, first_line
from tfs_cli.pipeline.outputs import WORKSPACE, done_steps
from tfs_cli.pipeline.stages import Stage

STAGE_LOG = "stage.log"


def _next(waiting: list[Stage], finished: set[str], planned: set[str], running: int, workers: int) -> Stage | None:
    """The stage to start now, if any: the first waiting stage when it runs alone and nothing runs;
    else, of the ready jobs up to the next stage that runs alone, those of the lowest `group` (the world
    models first, then a setting's trainings and its cells' benches, setting by setting), a ready bench
    before any training (a cell's records are written as soon as its policy is: a lost machine loses
    only what ran), else the longest. A need outside the `planned` stages (complete before this run) is met."""
    if not waiting or running >= workers:
        return None
    if not waiting[0].parallel:
        return waiting[0] if running == 0 else None
    group = []
    for stage in waiting:
        if not stage.parallel:
            break
        group.append(stage)
    ready = [s for s in group if all(n in finished or n not in planned for n in s.needs)]
    return min(ready, key=lambda s: (s.group, s.command.words != "bench", -s.estimate_s)) if ready else None


def simulate(stages: list[Stage], workers: int) -> float:
    """Wall seconds of running `stages` (those left) by the schedule, on their estimates."""
    waiting, finished, running, now = list(stages), set(), [], 0.0      # running: (end time, name, parallel)
    planned = {s.name for s in stages}
    while waiting or running:
        alone = any(not parallel for _, _, parallel in running)
        stage = None if alone else _next(waiting, finished, planned, len(running), workers)
        if stage is not None:
            waiting.remove(stage)
            running.append((now + stage.estimate_s, stage.name, stage.parallel))
            continue
        if not running:                      # cannot happen with a consistent plan; do not loop forever
            raise TfsError(f"the pipeline plan cannot start {waiting[0].name}: a stage it needs is missing")
        running.sort()
        now, name, _ = running.pop(0)
        finished.add(name)
    return now


def _job(stage: Stage, log: Path) -> None:
    """A training job's process: one thread, output to `log`, exit 1 with the error's line on failure."""
    import torch

    torch.set_num_threads(1)
    log.parent.mkdir(parents=True, exist_ok=True)
    with log.open("a") as out:
        os.dup2(out.fileno(), 1)
        os.dup2(out.fileno(), 2)
        sys.stdout = sys.stderr = open(1, "w", buffering=1, closefd=False)
        try:
            stage.command()
        except TfsError as exc:
            print(f"error: {exc}", flush=True)
            sys.exit(1)


def log_path(stage: Stage) -> Path:
    """Where a training job's output goes."""
    if stage.run is not None:
        return stage.run / STAGE_LOG
    return WORKSPACE.runs / "logs" / (stage.name.replace(" ", "_").replace("(", "").replace(")", "") + ".log")


def _table(running: dict, done: int, total: int) -> Table:
    table = Table(title=f"training jobs: {done} of {total} done, {len(running)} running (one thread each)")
    for column in ("stage", "step", "rate", "elapsed", "left (est.)"):
        table.add_column(column)
    for name, (_, stage, start, first_step) in running.items():
        elapsed, step = time.perf_counter() - start, done_steps(stage.run)
        rate = (step - first_step) / elapsed if elapsed > 0 else 0.0
        left = (stage.steps - step) / rate if rate > 0 else stage.estimate_s - elapsed
        table.add_row(name, f"{step}/{stage.steps}" if stage.steps else "–", f"{rate:.2f} steps/s" if rate else "–",
                      _clock(elapsed), _clock(max(0.0, left)))
    return table


def _clock(seconds: float) -> str:
    minutes, secs = divmod(int(seconds), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}:{minutes:02d}:{secs:02d}"


class _Jobs:
    """The stages of one `run`: those waiting, the jobs running in their processes (name → process,
    stage, start, first step), the failures, and the live table while jobs run."""

    def __init__(self, stages: list[Stage], workers: int, finished_stage: Callable[[Stage, str, float], None],
                 console) -> None:
        self.waiting, self.finished, self.running = list(stages), set(), {}
        self.planned, self.workers = {s.name for s in stages}, workers
        self.finished_stage, self.console = finished_stage, console
        self.total, self.done = sum(s.parallel for s in stages), 0
        self.failures: list[str] = []                         # "stage 'x' failed: why (its output: log)"
        self.context = multiprocessing.get_context("spawn")
        self.live: Live | None = None

    def play(self, run_alone: Callable[[Stage], None]) -> None:
        """Start every stage the schedule allows, `run_alone(stage)` in this process for a stage that runs
        alone, until every one ran or nothing more can start."""
        while self.waiting or self.running:
            stage = _next(self.waiting, self.finished, self.planned, len(self.running), self.workers)
            if stage is not None and not stage.parallel and self.failures:
                break                                        # it would read what a failed job did not write
            if stage is not None:
                self.waiting.remove(stage)
                self._start(stage, run_alone)
                continue
            if not self.running and self.failures:
                break
            if not self.running:
                raise TfsError(f"the pipeline plan cannot start {self.waiting[0].name}: a stage it needs is missing")
            self._wait()
        if self.failures:
            raise TfsError("; ".join(self.failures)
                           + (f"; {len(self.waiting)} stage(s) after them not run" if self.waiting else ""))

    def _start(self, stage: Stage, run_alone: Callable[[Stage], None]) -> None:
        if not stage.parallel:
            self._stop_live()
            run_alone(stage)
            self.finished.add(stage.name)
            return
        os.environ.update(OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")     # the job's numpy and torch
        process = self.context.Process(target=_job, args=(stage, log_path(stage)), name=stage.name)
        process.start()
        self.running[stage.name] = (process, stage, time.perf_counter(), done_steps(stage.run))

    def _wait(self) -> None:
        """Show the live table a second, then collect the jobs that ended."""
        if self.live is None:
            self.live = Live(_table(self.running, self.done, self.total), console=self.console, refresh_per_second=1)
            self.live.start()
        time.sleep(1.0)
        for name, (process, job, start, _) in list(self.running.items()):
            if process.is_alive():
                continue
            process.join()
            del self.running[name]
            seconds = time.perf_counter() - start
            if process.exitcode != 0:
                self._failed(name, job, process.exitcode, seconds)
                continue
            self.finished_stage(job, "ran", seconds)
            self.finished.add(name)
            self.done += 1
        self.live.update(_table(self.running, self.done, self.total))

    def _failed(self, name: str, job: Stage, exitcode: int, seconds: float) -> None:
        self.finished_stage(job, "failed", seconds)
        self.failures.append(f"stage '{name}' failed: {_why(exitcode, log_path(job))} (its output: {log_path(job)})")
        held = _hold_back(self.waiting, name)
        if self.console is not None:
            self.console.print(f"[red]{self.failures[-1]}[/]; {len(held)} stage(s) that need it wait for the "
                               "rerun, the others go on")

    def _stop_live(self) -> None:
        if self.live is not None:
            self.live.stop()
            self.live = None

    def stop(self) -> None:
        """Stop the live table and every job still running (interrupted: each logged so)."""
        self._stop_live()
        for process, job, start, _ in self.running.values():
            process.terminate()
            process.join()
            self.finished_stage(job, "interrupted", time.perf_counter() - start)


def run(stages: list[Stage], workers: int, run_alone: Callable[[Stage], None],
        finished_stage: Callable[[Stage, str, float], None], console) -> None:
    """Run `stages` by the schedule: `run_alone(stage)` in this process for the stages that run alone,
    a process per training job; `finished_stage(stage, status, seconds)` after each."""
    jobs = _Jobs(stages, workers, finished_stage, console)
    previous = signal.signal(signal.SIGTERM, _interrupt)       # a killed pipeline stops its jobs too
    previous_int = signal.signal(signal.SIGINT, _interrupt)   # Ctrl-C, also where a shell started it in the
                                                              # background with SIGINT ignored (`cmd &`)
    try:
        jobs.play(run_alone)
    finally:
        jobs.stop()
        signal.signal(signal.SIGTERM, previous)
        signal.signal(signal.SIGINT, previous_int)


def _hold_back(waiting: list[Stage], failed: str) -> list[Stage]:
    """Take out of `waiting` every stage that needs `failed`, directly or through another; returns them."""
    blocked, held = {failed}, []
    while True:
        more = [s for s in waiting if any(n in blocked for n in s.needs)]
        if not more:
            return held
        for stage in more:
            waiting.remove(stage)
            blocked.add(stage.name)
        held += more


def _why(exitcode: int, log: Path) -> str:
    """A failed job's reason: its last error line, or the signal that killed it."""
    if exitcode < 0:
        name = signal.Signals(-exitcode).name
        hint = " — most often the kernel's out-of-memory killer: see `dmesg`" if name == "SIGKILL" else ""
        return f"killed by {name}{hint}"
    return _last_line(log)


def _interrupt(signum, frame) -> None:
    raise KeyboardInterrupt


def _last_line(log: Path) -> str:
    try:
        lines = [line for line in log.read_text(errors="replace").splitlines() if line.strip()]
    except OSError:
        return "no output"
    errors = [line for line in lines if line.startswith("error:")]
    return first_line((errors or lines or ["no output"])[-1].removeprefix("error: "))
