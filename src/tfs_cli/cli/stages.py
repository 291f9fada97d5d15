"""The plan of `tfs pipeline`: the whole chain in a working folder as the commands a user would type —
collect (task demos, recovery demos, primitives) → validate → convert to the training store → train
the world models (all four conditions) and evaluate them → train every policy → bench → report. Each
stage calls its command's function directly. A stage whose outputs are complete is skipped, an
unfinished one resumes, so an interrupted pipeline continues where it stopped.

Sizes come from the preset's `pipeline` section (episodes, methods, settings); the time estimates
from its `estimate` rates, measured on a 2-core machine. Every stage that runs appends its wall time
to the workspace's stage-time log, so the measured duration of a pipeline that took several
invocations is the sum over them.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from typer.models import ArgumentInfo
from typer.utils import get_params_from_function

from tfs_cli.bench.plan import plan_cells
from tfs_cli.cli.bench import bench
from tfs_cli.cli.collect import collect
from tfs_cli.cli.convert import convert
from tfs_cli.cli.data import validate
from tfs_cli.cli.evaluate import eval_wm
from tfs_cli.cli.report import report
from tfs_cli.cli.train import train_policy, train_wm
from tfs_cli.data.manifest import MANIFEST, Manifest
from tfs_cli.vocabulary import EXPERT
from tfs_cli.workspace import EVAL, FIGURES, METRICS, MODEL, REPORT, STATE, TRIALS, Workspace

WORKSPACE = Workspace()              # relative: the pipeline runs in its working folder


@dataclass(frozen=True)
class Command:
    """A `tfs` command as a call: the words that name it, its function and its arguments (in the order
    its command line gives them)."""

    words: str
    function: Callable[..., None]
    arguments: dict

    def __call__(self) -> None:
        self.function(**self.arguments)

    def line(self) -> str:
        """The command line that runs the same: positional arguments, flags for true booleans, an option
        per value (repeated for a list); false and None are left out."""
        params = get_params_from_function(self.function)
        parts = ["tfs", self.words]
        for name, value in self.arguments.items():
            info, values = params[name].default, value if isinstance(value, list) else [value]
            if isinstance(info, ArgumentInfo):
                parts += map(str, values)
            elif value is True:
                parts.append(info.param_decls[0])
            elif value is not None and value is not False:
                parts += [str(part) for v in values for part in (info.param_decls[0], v)]
        return " ".join(parts)


@dataclass
class Stage:
    name: str
    command: Command
    estimate_s: float          # seconds on the reference machine when it has to run in full
    done: bool                 # its outputs are complete: skipped


def _dataset_complete(folder: Path, episodes: int) -> bool:
    if not (folder / MANIFEST).exists():
        return False
    return sum(e.success for e in Manifest.load(folder).episodes) >= episodes


def _run_complete(folder: Path, steps: int) -> bool:
    metrics = folder / METRICS
    if not (folder / MODEL).exists() or not metrics.exists():
        return False
    lines = metrics.read_text().splitlines()
    return bool(lines) and json.loads(lines[-1])["step"] >= steps


def _trials_recorded(folder: Path) -> int:
    trials = folder / TRIALS
    return sum(1 for line in trials.read_text().splitlines() if line.strip()) if trials.exists() else 0


def _resume(folder: Path, steps: int) -> bool:
    return (folder / STATE).exists() and not _run_complete(folder, steps)


def record_stage_time(name: str, status: str, seconds: float, path: Path = WORKSPACE.stage_times) -> None:
    """Append one stage run (status `ran`, `failed` or `interrupted`, wall seconds) to the log."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("a") as log:
        log.write(json.dumps({"stage": name, "status": status, "wall_s": round(seconds, 3)}) + "\n")
        log.flush()


def measured_times(path: Path = WORKSPACE.stage_times) -> dict[str, float]:
    """Wall seconds per stage, summed over every run of it logged in this working folder."""
    totals: dict[str, float] = {}
    if path.exists():
        for line in path.read_text().splitlines():
            if line.strip():
                entry = json.loads(line)
                totals[entry["stage"]] = totals.get(entry["stage"], 0.0) + float(entry["wall_s"])
    return totals


def plan_stages(preset_name: str, cfg: dict) -> list[Stage]:
    """Every stage of the pipeline in order, with its command, its estimate and whether it is done."""
    pipe, rate, ws = cfg["pipeline"], cfg["pipeline"]["estimate"], WORKSPACE
    stages: list[Stage] = []
    tasks = [*pipe["settings"], "primitives"]
    for task in tasks:
        count = pipe["primitives"] if task == "primitives" else pipe["episodes"]
        folder = ws.dataset(task)
        stages.append(Stage(f"collect {task}", Command("collect", collect, {
            "task": task, "episodes": count, "out": folder, "workers": pipe["workers"], "resume": True,
            "preset": preset_name}), count * rate["collect_episode_s"], _dataset_complete(folder, count)))
    stages += [Stage(f"validate {t}", Command("validate", validate, {"path": ws.dataset(t)}), rate["validate_s"], False)
               for t in tasks]
    store = ws.store
    stages.append(Stage("convert to the training store", Command("convert", convert, {
        "sources": [ws.dataset(t) for t in sorted(tasks)], "to": "store", "out": store,
        "valid_ratio": pipe["valid_ratio"]}), len(tasks) * rate["convert_dataset_s"], store.exists()))
    wm_steps, policy_steps = cfg["train_wm"]["steps"], cfg["train_policy"]["steps"]
    for condition in pipe["wm_conditions"]:
        folder = ws.wm_run(condition)
        stages.append(Stage(f"train wm ({condition})", Command("train wm", train_wm, {
            "data": [store], "condition": condition, "out": folder, "resume": _resume(folder, wm_steps),
            "preset": preset_name}), wm_steps * rate["wm_step_s"], _run_complete(folder, wm_steps)))
        split = "valid" if pipe["valid_ratio"] > 0 else "train"           # quick holds nothing out
        stages.append(Stage(f"eval wm ({condition})", Command("eval wm", eval_wm, {
            "ckpt": folder, "data": store, "split": split, "as_json": folder / EVAL}), rate["eval_wm_s"],
            (folder / EVAL).exists()))
    methods = [*pipe["methods"], *([EXPERT] if pipe["expert"] else [])]
    cells = plan_cells(methods, list(pipe["ablations"]), list(pipe["settings"]))      # the bench's cells
    for method, setting in [cell for cell in cells if cell[0] != EXPERT]:
        folder = ws.policy_run(method, setting)
        stages.append(Stage(f"train policy {method} {setting}", Command("train policy", train_policy, {
            "method": method, "task": setting, "data": [store], "out": folder,
            "resume": _resume(folder, policy_steps), "preset": preset_name}),
            policy_steps * rate["policy_step_s"], _run_complete(folder, policy_steps)))
    trials, results = cfg["bench"]["trials"], ws.pipeline_results
    expected, recorded = len(cells) * trials, _trials_recorded(results)
    ablations = {"ablations": ",".join(pipe["ablations"])} if pipe["ablations"] else {}
    stages.append(Stage("bench", Command("bench", bench, {
        "methods": ",".join(methods), **ablations, "tasks": ",".join(pipe["settings"]), "trials": trials,
        "out": results, "workers": pipe["workers"], "preset": preset_name, "resume": (results / TRIALS).exists()}),
        (expected - min(recorded, expected)) * rate["trial_s"], recorded >= expected))
    stages.append(Stage("report", Command("report", report, {
        "results": [results], "fmt": "markdown", "out": results / REPORT, "figures": results / FIGURES,
        "with_paper": True, "wm_eval": [ws.wm_run(c) / EVAL for c in pipe["wm_conditions"]]}),
        rate["report_s"], False))
    return stages
