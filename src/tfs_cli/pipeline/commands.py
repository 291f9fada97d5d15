"""The calls the pipeline's stages make, one per `tfs` command it runs, each beside how that command's
line spells its arguments (`Command.flags`). Each does the command's work through the same library
function the command calls, prints what it wrote, and fails with the command's one-line TfsError.
The stages that run alone (collect, convert) show a progress bar; the jobs print into their log."""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

MAX_PROBLEMS = 10          # validation problems listed; `tfs validate` lists them all

COLLECT = {"task": "--task", "episodes": "--episodes", "out": "--out", "workers": "--workers", "resume": "--resume",
           "preset": "--preset"}
VALIDATE = {"path": ""}
CONVERT = {"sources": "", "to": "--to", "out": "--out", "valid_ratio": "--valid-ratio"}
TRAIN_WM = {"data": "--data", "condition": "--condition", "out": "--out", "tokenizer": "--tokenizer",
            "latents": "--latents/--no-latents", "resume": "--resume", "preset": "--preset", "overrides": "--set"}
EVAL_WM = {"ckpt": "--ckpt", "data": "--data", "split": "--split", "as_json": "--json", "figures": "--figures"}
TRAIN_POLICY = {"method": "--method", "task": "--task", "data": "--data", "out": "--out", "resume": "--resume",
                "preset": "--preset", "overrides": "--set"}
BENCH = {"methods": "--methods", "tasks": "--tasks", "trials": "--trials", "out": "--out", "workers": "--workers",
         "preset": "--preset", "resume": "--resume", "train_seed": "--train-seed"}
REPORT = {"results": "", "fmt": "--format", "out": "--out", "figures": "--figures", "with_paper": "--paper",
          "wm_eval": "--wm-eval"}


@contextmanager
def _bar(title: str, total: int) -> Iterator[Callable[[int], None]]:
    """A progress bar of `total` items on the console; yields `show(done items)`."""
    with Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                  TextColumn("ETA"), TimeRemainingColumn()) as bar:
        task = bar.add_task(title, total=total)
        yield lambda done: bar.update(task, completed=done)


def collect(task: str, episodes: int, out: Path, workers: int, resume: bool, preset: str) -> None:
    """`tfs collect`: record the task's expert episodes into `out` until it holds `episodes` successes."""
    from tfs_cli.collect import collect as record
    from tfs_cli.collect import collect_plan

    plan = collect_plan(task, episodes, out, preset, workers=workers, resume=resume)
    with _bar(task, episodes) as show:
        manifest = record(plan, lambda dataset, attrs: show(dataset.counts()["successes"]))
    counts = manifest.counts()
    print(f"wrote {plan.out}: {counts['episodes']} episodes, expert success {counts['successes']}/"
          f"{counts['attempts']}")


def validate(path: Path) -> None:
    """`tfs validate`: check a dataset's episodes and manifest. Its problems are listed (the first
    MAX_PROBLEMS) and the chain goes on: the stages after it read what is there."""
    from tfs_cli.data.validate import validate_path

    files, problems, _ = validate_path(path)
    if not problems:
        print(f"clean: {len(files)} episode files")
        return
    print(f"{len(problems)} problems in {path} ({len(files)} episode files): `tfs validate {path}` lists them; "
          "the pipeline goes on")
    for problem in problems[:MAX_PROBLEMS]:
        print(f"  {Path(problem.file).name}: {problem.check}: {problem.message}")


def convert(sources: list[Path], to: str, out: Path, valid_ratio: float) -> None:
    """`tfs convert`: the dataset folders `sources` to format `to` at `out`."""
    from tfs_cli.data.convert import conversion_episodes, convert_datasets

    with _bar("converting", conversion_episodes(sources, to, out)) as show:
        done = itertools.count(1)
        line = convert_datasets(sources, to, out, valid_ratio, step=lambda: show(next(done)))
    print(line)


def train_wm(data: list[Path], condition: str, out: Path, tokenizer: Path | None, latents: bool, resume: bool,
             preset: str, overrides: list[str] | None) -> None:
    """`tfs train wm`: train (or resume) a world-model run."""
    from tfs_cli.train.run import wm_training

    print(wm_training(data, condition, out, tokenizer, latents, resume, preset=preset, overrides=overrides).run())


def eval_wm(ckpt: Path, data: Path, split: str, as_json: Path, figures: Path) -> None:
    """`tfs eval wm`: a world-model run's forecast metrics and Fig. 5, the metrics file last."""
    from tfs_cli.evaluate.run import evaluate_wm

    for line in evaluate_wm(ckpt, data, split, as_json, figures):
        print(line)


def train_policy(method: str, task: str, data: list[Path], out: Path, resume: bool, preset: str,
                 overrides: list[str] | None) -> None:
    """`tfs train policy`: train (or resume) a policy run, or fit a reference."""
    from tfs_cli.train.run import policy_training

    print(policy_training(method, task, data, out=out, resume=resume, preset=preset, overrides=overrides).run())


def bench(methods: str, tasks: str, trials: int, out: Path, workers: int, preset: str, resume: bool,
          train_seed: int) -> None:
    """`tfs bench`: the trials of the cells of `methods` on `tasks` without a record in `out`."""
    from tfs_cli.bench.request import bench_plan
    from tfs_cli.bench.run import run_bench
    from tfs_cli.workspace import TRIALS

    plan = bench_plan(methods, tasks=tasks, trials=trials, out=out, workers=workers, resume=resume,
                      train_seed=train_seed, preset=preset)

    def warn(pending: int) -> None:
        for warning in plan.warnings:
            print(f"warning: {warning}")

    stats = run_bench(plan, on_start=warn)
    print(f"records: {plan.out / TRIALS} ({stats.trials} new trials)")


def report(results: list[Path], fmt: str, out: Path, figures: Path, with_paper: bool, wm_eval: list[Path]) -> None:
    """`tfs report`: the tables of the bench's records and the world models' evaluations, written to `out`."""
    from tfs_cli.report.document import write_report

    written = write_report(results, fmt, with_paper, out=out, figures=figures, wm_eval=wm_eval)
    for warning, note in written.notes:
        print(f"warning: {note}" if warning else note)
    print(f"wrote {out} ({written.tables} tables, {written.fmt})")
