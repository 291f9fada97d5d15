"""`tfs pipeline`: the whole chain as the commands a user would type, in a working folder —
collect (task demos, recovery demos, primitives) → validate → convert to the training store →
train the world models (all four conditions) and evaluate them → train every policy → bench →
report. A stage whose outputs are complete is skipped, an unfinished one resumes, so an
interrupted pipeline continues where it stopped.

Sizes come from the preset's `pipeline` section (episodes, methods, settings); the time
estimates from its `estimate` rates, measured on a 2-core machine. Every stage that runs
appends its wall time to `STAGE_TIMES`, so the measured duration of a pipeline that took
several invocations is the sum over them.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from tfs_cli.bench.plan import plan_cells
from tfs_cli.data.manifest import MANIFEST, Manifest

WM_RUNS = {"wrench": "default", "none": "none", "state": "state", "rgb": "rgb"}
RESULTS = Path("results/pipeline")
STAGE_TIMES = Path("runs/pipeline_stage_times.jsonl")     # one line per stage run: name, status, wall_s


@dataclass
class Stage:
    name: str
    argv: list[str]            # a `tfs` command line
    estimate_s: float          # seconds on the reference machine when it has to run in full
    done: bool                 # its outputs are complete: skipped


def _dataset_complete(folder: Path, episodes: int) -> bool:
    if not (folder / MANIFEST).exists():
        return False
    return sum(e.success for e in Manifest.load(folder).episodes) >= episodes


def _run_complete(folder: Path, steps: int) -> bool:
    metrics = folder / "metrics.jsonl"
    if not (folder / "model.safetensors").exists() or not metrics.exists():
        return False
    lines = metrics.read_text().splitlines()
    return bool(lines) and json.loads(lines[-1])["step"] >= steps


def _trials_recorded(folder: Path) -> int:
    trials = folder / "trials.jsonl"
    return sum(1 for line in trials.read_text().splitlines() if line.strip()) if trials.exists() else 0


def _train_args(folder: Path, steps: int) -> list[str]:
    return ["--resume"] if (folder / "state.pt").exists() and not _run_complete(folder, steps) else []


def record_stage_time(name: str, status: str, seconds: float, path: Path = STAGE_TIMES) -> None:
    """Append one stage run (status `ran`, `failed` or `interrupted`, wall seconds) to the log."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("a") as log:
        log.write(json.dumps({"stage": name, "status": status, "wall_s": round(seconds, 3)}) + "\n")
        log.flush()


def measured_times(path: Path = STAGE_TIMES) -> dict[str, float]:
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
    pipe, rate = cfg["pipeline"], cfg["pipeline"]["estimate"]
    common = ["--preset", preset_name]
    stages: list[Stage] = []
    tasks = [*pipe["settings"], "primitives"]
    for task in tasks:
        count = pipe["primitives"] if task == "primitives" else pipe["episodes"]
        folder = Path("data") / task
        stages.append(Stage(f"collect {task}", ["collect", "--task", task, "--episodes", str(count), "--out",
                                                str(folder), "--workers", str(pipe["workers"]), "--resume", *common],
                            count * rate["collect_episode_s"], _dataset_complete(folder, count)))
    datasets = [str(Path("data") / t) for t in sorted(tasks)]
    stages += [Stage(f"validate {t}", ["validate", str(Path("data") / t)], rate["validate_s"], False) for t in tasks]
    store = Path("data/store.h5")
    stages.append(Stage("convert to the training store", ["convert", *datasets, "--to", "store", "--out", str(store),
                                                          "--valid-ratio", str(pipe["valid_ratio"])],
                        len(tasks) * rate["convert_dataset_s"], store.exists()))
    wm_steps, policy_steps = cfg["train_wm"]["steps"], cfg["train_policy"]["steps"]
    for condition in pipe["wm_conditions"]:
        folder = Path("runs/wm") / WM_RUNS[condition]
        stages.append(Stage(f"train wm ({condition})", ["train", "wm", "--data", str(store), "--condition", condition,
                                                        "--out", str(folder), *_train_args(folder, wm_steps), *common],
                            wm_steps * rate["wm_step_s"], _run_complete(folder, wm_steps)))
        evaluation = folder / "eval.json"
        split = "valid" if pipe["valid_ratio"] > 0 else "train"           # quick holds nothing out
        stages.append(Stage(f"eval wm ({condition})", ["eval", "wm", "--ckpt", str(folder), "--data", str(store),
                                                       "--split", split, "--json", str(evaluation)],
                            rate["eval_wm_s"], evaluation.exists()))
    methods = [*pipe["methods"], *(["expert"] if pipe["expert"] else [])]
    cells = plan_cells(methods, list(pipe["ablations"]), list(pipe["settings"]))      # the bench's cells
    for method, setting in [cell for cell in cells if cell[0] != "expert"]:
        folder = Path("runs/policy") / method / setting
        stages.append(Stage(f"train policy {method} {setting}",
                            ["train", "policy", "--method", method, "--task", setting, "--data", str(store),
                             "--out", str(folder), *_train_args(folder, policy_steps), *common],
                            policy_steps * rate["policy_step_s"], _run_complete(folder, policy_steps)))
    trials = cfg["bench"]["trials"]
    expected = len(cells) * trials
    bench = ["bench", "--methods", ",".join(methods), "--tasks", ",".join(pipe["settings"]), "--trials", str(trials),
             "--out", str(RESULTS), "--workers", str(pipe["workers"]), *common]
    if pipe["ablations"]:
        bench[3:3] = ["--ablations", ",".join(pipe["ablations"])]
    if (RESULTS / "trials.jsonl").exists():
        bench.append("--resume")
    recorded = _trials_recorded(RESULTS)
    stages.append(Stage("bench", bench, (expected - min(recorded, expected)) * rate["trial_s"], recorded >= expected))
    evaluations = [str(Path("runs/wm") / WM_RUNS[c] / "eval.json") for c in pipe["wm_conditions"]]
    stages.append(Stage("report", ["report", str(RESULTS), "--format", "markdown", "--out", str(RESULTS / "report.md"),
                                   "--figures", str(RESULTS / "figures"), "--paper",
                                   *[arg for e in evaluations for arg in ("--wm-eval", e)]],
                        rate["report_s"], False))
    return stages
