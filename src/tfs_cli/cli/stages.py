"""The plan of `tfs pipeline`: the whole chain in a working folder as the commands a user would type —
collect (task demos, recovery demos, primitives) → validate → convert to the training store → train
the world models (all four conditions) and evaluate them → train every policy → bench each setting →
report. Each stage calls its command's function directly. A stage whose outputs are complete is
skipped, an unfinished one resumes, so an interrupted pipeline continues where it stopped.

Sizes come from the preset's `pipeline` section (episodes, methods, settings); the time estimates
from rates measured on this machine (`tfs_cli.cli.calibration`), except the few small stages whose
fixed seconds the preset's `pipeline.estimate` gives. The trainings, and each cell's bench once
its policy is trained, run two at a time on one thread each (`tfs_cli.cli.schedule`), setting by
setting so that a cell's records exist as early as they can; collect runs alone on every core. A job
whose users are all done is skipped (`recorded`): what continuing a run from its archived records
leaves (`tfs pipeline --records`, tfs_cli.report.restore). Every stage that runs appends its wall time to the workspace's stage-time log, so the
measured duration of a pipeline that took several invocations is the sum over them.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

from typer.models import ArgumentInfo
from typer.utils import get_params_from_function

from tfs_cli.bench.plan import plan_cells
from tfs_cli.cli.bench import bench
from tfs_cli.cli.calibration import shares_tokenizer, wm_job
from tfs_cli.cli.collect import collect
from tfs_cli.cli.convert import convert
from tfs_cli.cli.data import validate
from tfs_cli.cli.evaluate import eval_wm
from tfs_cli.cli.report import report
from tfs_cli.cli.train import train_policy, train_wm
from tfs_cli.data.manifest import MANIFEST, Manifest
from tfs_cli.methods.registry import get_method
from tfs_cli.sim.tasks.spec import load_task_spec
from tfs_cli.train.budget import expected_frames, policy_steps, training_tasks
from tfs_cli.vocabulary import EXPERT, STREAMED_CONDITIONS, WRENCH, has_run_folder, is_expert, is_learned, is_reference
from tfs_cli.workspace import EVAL, FIGURES, LATENTS, METRICS, MODEL, REPORT, STATE, TRIALS, Workspace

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
        """The command line that runs the same: positional arguments, a flag for a boolean that differs
        from its default (`--no-x` of an `--x/--no-x` option), an option per value (repeated for a list);
        None is left out."""
        params = get_params_from_function(self.function)
        parts = ["tfs", self.words]
        for name, value in self.arguments.items():
            info, values = params[name].default, value if isinstance(value, list) else [value]
            if isinstance(info, ArgumentInfo):
                parts += map(str, values)
            elif isinstance(value, bool):
                on, _, off = info.param_decls[0].partition("/")
                if value != bool(info.default):
                    parts.append(on if value else off)
            elif value is not None:
                parts += [str(part) for v in values for part in (info.param_decls[0], v)]
        return " ".join(parts)


@dataclass
class Stage:
    name: str
    command: Command
    estimate_s: float          # seconds it takes on this machine when it runs (what is left of it)
    done: bool                 # its outputs are complete: skipped
    parallel: bool = False     # a single-thread training job that runs beside another (else: alone, on every core)
    needs: tuple[str, ...] = ()    # stages it waits for besides every earlier stage that runs alone
    run: Path | None = None    # the run folder whose metrics.jsonl shows its progress
    steps: int = 0             # its training steps, for the progress
    group: int = 0             # among ready jobs a lower group starts first: the world models, then setting by setting
    recorded: bool = False     # skipped though its outputs are absent: every stage that needs it is done
    reads: Path | None = None  # the world-model run whose latents of the store it reads (computing them when absent)


def _successes(folder: Path) -> int:
    """The successful episodes a dataset folder holds (0 without a manifest)."""
    if not (folder / MANIFEST).exists():
        return 0
    return sum(e.success for e in Manifest.load(folder).episodes)


def done_steps(folder: Path | None) -> int:
    """The last step a run folder's metrics.jsonl logged (0 without one); reads only the file's tail."""
    metrics = folder / METRICS if folder is not None else None
    if metrics is None or not metrics.exists():
        return 0
    try:
        with metrics.open("rb") as f:
            f.seek(max(0, metrics.stat().st_size - 4096))
            lines = [line for line in f.read().decode(errors="replace").splitlines() if line.strip()]
        return int(json.loads(lines[-1])["step"]) if lines else 0
    except (OSError, ValueError, KeyError):
        return 0


def resumable_steps(folder: Path | None) -> int:
    """The steps a run would not train again: its logged steps where it holds weights or a training
    state to continue from, else 0 (a folder restored with only its records trains from the start)."""
    if folder is None or not ((folder / STATE).exists() or (folder / MODEL).exists()):
        return 0
    return done_steps(folder)


def _run_complete(folder: Path, steps: int) -> bool:
    return (folder / MODEL).exists() and done_steps(folder) >= steps


def _trials_recorded(folder: Path) -> int:
    trials = folder / TRIALS
    return sum(1 for line in trials.read_text().splitlines() if line.strip()) if trials.exists() else 0


def _resume(folder: Path, steps: int) -> bool:
    return (folder / STATE).exists() and not _run_complete(folder, steps)


def record_stage_time(name: str, status: str, seconds: float, path: Path = WORKSPACE.stage_times,
                      estimate_s: float | None = None) -> None:
    """Append one stage run (status `ran`, `failed` or `interrupted`, wall seconds, the seconds the plan
    estimated for what was left of it when it started, and when it ended, UTC) to the log."""
    path.parent.mkdir(parents=True, exist_ok=True)
    entry = {"stage": name, "status": status, "wall_s": round(seconds, 3),
             "ended": datetime.now(UTC).isoformat(timespec="seconds")}
    if estimate_s is not None:
        entry["estimate_s"] = round(estimate_s, 3)
    with path.open("a") as log:
        log.write(json.dumps(entry) + "\n")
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


def _training_s(rates: dict, steps: int, done: int, val_every: int, start_s: float) -> float:
    """Seconds for the steps left of a run: its process's start, the steps and their validation passes."""
    left = max(0, steps - done)
    return start_s + left * rates["step_s"] + (left // val_every + 1) * rates["validation_s"]


def bench_estimate_s(cfg: dict, rates: dict, cells: list[tuple[str, str]], trials_left: int,
                     workers: int | None = None) -> float:
    """Seconds for `trials_left` of the bench's trials (spread over its cells) on `workers` (default
    `pipeline.workers`):
    the expert runs its episode's frames, the other methods the setting's horizon, at the sim rate of
    the setting's expert episode, plus a chunk every `policy.execute` frames shared by a bench batch
    and, for methods that read a world model, its tokenizer on every frame."""
    frame_hz, execute, batch = cfg["sim"]["rates"]["frame_hz"], cfg["policy"]["execute"], cfg["bench"]["batch"]
    wm_rates = rates["train"].get(f"wm:{WRENCH}", {})
    total = 0.0
    for method, setting in cells:
        episode = rates["episode"][setting]
        frames = episode["frames"] if is_expert(method) else load_task_spec(setting)["horizon_s"] * frame_hz
        trial = frames * episode.get("sim_seconds", episode["seconds"]) / episode["frames"]
        model = rates["train"].get(method)
        if model is not None:
            trial += frames / execute * model["sample_s"] / batch
            if get_method(method).wm_condition:
                trial += frames * wm_rates.get("latents_s", 0.0)
        total += trial
    per_trial = total / max(1, len(cells))
    return trials_left * per_trial / (workers or cfg["pipeline"]["workers"])


def wm_runs(pipe: dict) -> list[tuple[str, int]]:
    """(condition, training seed) of every world model the plan trains, seed by seed: seed 0 of every
    condition first (the policies read those; the wrench model of seed 0 first, whose tokenizer the
    others share)."""
    seeds = pipe["wm_seeds"]
    return [(c, s) for s in range(max(seeds[c] for c in pipe["wm_conditions"]))
            for c in pipe["wm_conditions"] if s < seeds[c]]


def wm_stage(condition: str, seed: int) -> str:
    return f"train wm ({condition})" if seed == 0 else f"train wm ({condition}, seed {seed})"


def setting_steps(cfg: dict, rates: dict, store: Path) -> dict[str, int]:
    """The policy training steps of each setting (`tfs_cli.train.budget`): from the store's training frames once it
    exists, else from the frames the plan will collect."""
    pipe, policy_cfg = cfg["pipeline"], cfg["train_policy"]
    if policy_cfg["min_epochs"] == 0:
        return dict.fromkeys(pipe["settings"], policy_cfg["steps"])
    if store.exists():
        from tfs_cli.train.policy import planned_steps

        return {s: planned_steps(store, cfg, training_tasks(s)) for s in pipe["settings"]}
    return {s: policy_steps(policy_cfg, expected_frames(training_tasks(s), pipe, rates)) for s in pipe["settings"]}


def policy_seeds(pipe: dict, method: str) -> int:
    """How many training seeds the plan trains and benches of `method` (`pipeline.policy_seeds`; 1 for a method
    it does not name: the references, and a method without weights benches once)."""
    return pipe["policy_seeds"].get(method, 1) if is_learned(method) else 1


def _seeded(name: str, seed: int) -> str:
    return name if seed == 0 else f"{name} (seed {seed})"


def policy_stage(method: str, setting: str, seed: int = 0) -> str:
    return _seeded(f"train policy {method} {setting}", seed)


def plan_stages(preset_name: str, cfg: dict, rates: dict) -> list[Stage]:
    """Every stage of the pipeline in order, with its command, its estimate from the measured `rates`
    (`tfs_cli.cli.calibration`) and whether it is done."""
    pipe, fixed, ws = cfg["pipeline"], cfg["pipeline"]["estimate"], WORKSPACE
    workers = pipe["workers"]
    stages: list[Stage] = []
    tasks = [*pipe["settings"], "primitives"]
    frames = 0.0
    for task in tasks:
        count = pipe["primitives"] if task == "primitives" else pipe["episodes"]
        folder, episode = ws.dataset(task), rates["episode"][task]
        frames += count * episode["frames"]
        left = max(0, count - _successes(folder))          # a resumed collect records what is missing
        stages.append(Stage(f"collect {task}", Command("collect", collect, {
            "task": task, "episodes": count, "out": folder, "workers": workers, "resume": True,
            "preset": preset_name}), left * episode["seconds"] / workers, left == 0))
    stages += [Stage(f"validate {t}", Command("validate", validate, {"path": ws.dataset(t)}), fixed["validate_s"], False)
               for t in tasks]
    store = ws.store
    stages.append(Stage("convert to the training store", Command("convert", convert, {
        "sources": [ws.dataset(t) for t in sorted(tasks)], "to": "store", "out": store,
        "valid_ratio": pipe["valid_ratio"]}), frames * fixed["convert_frame_s"], store.exists()))
    wm_cfg, policy_cfg = cfg["train_wm"], cfg["train_policy"]
    for condition, seed in wm_runs(pipe):
        folder, job = ws.wm_run(condition, seed), rates["train"][wm_job(pipe, condition, seed)]
        steps = wm_cfg["steps"]
        estimate = _training_s(job, steps, resumable_steps(folder), wm_cfg["val_every"], fixed["job_start_s"])
        shared = shares_tokenizer(pipe, condition, seed)
        if condition in STREAMED_CONDITIONS and seed == 0:      # the latents it writes for the policies: z and ẑ
            estimate += frames * (job["forecast_s"] + (0 if shared else job["latents_s"]))   # (a shared run copies z)
        train_name = wm_stage(condition, seed)
        stages.append(Stage(train_name, Command("train wm", train_wm, {
            "data": [store], "condition": condition, "out": folder,
            "tokenizer": ws.wm_run(WRENCH) if shared else None, "latents": seed == 0, "resume": _resume(folder, steps),
            "preset": preset_name, "overrides": [f"train_wm.seed={seed}"] if seed else None}),
            estimate, _run_complete(folder, steps), True, (wm_stage(WRENCH, 0),) if shared else (), folder, steps,
            reads=ws.wm_run(WRENCH) if shared else None))
        split = "valid" if pipe["valid_ratio"] > 0 else "train"           # quick holds nothing out
        stages.append(Stage(f"eval {train_name[len('train '):]}", Command("eval wm", eval_wm, {
            "ckpt": folder, "data": store, "split": split, "as_json": folder / EVAL, "figures": folder / FIGURES}),
            fixed["job_start_s"] + fixed["eval_wm_s"] + fixed["figures_s"],
            (folder / EVAL).exists(), True, (train_name,), folder))
    methods = [*pipe["methods"], *pipe["references"], *([EXPERT] if pipe["expert"] else [])]
    cells = plan_cells(methods, list(pipe["ablations"]), list(pipe["settings"]))      # the bench's cells
    seeded_cells = [(m, s, seed) for m, s in cells for seed in range(policy_seeds(pipe, m))]
    steps_of = setting_steps(cfg, rates, store)
    for method, setting, seed in [cell for cell in seeded_cells if has_run_folder(cell[0])]:
        folder, steps = ws.policy_run(method, setting, seed), steps_of[setting]
        condition = None
        if is_reference(method):             # fitted from the demos without gradient steps
            estimate, done, needs = fixed["job_start_s"] + fixed["reference_s"], (folder / MODEL).exists(), ()
        else:
            condition = get_method(method).wm_condition
            estimate = _training_s(rates["train"][method], steps, resumable_steps(folder), policy_cfg["val_every"],
                                   fixed["job_start_s"])
            done, needs = _run_complete(folder, steps), (f"train wm ({condition})",) if condition else ()
        stages.append(Stage(policy_stage(method, setting, seed), Command("train policy", train_policy, {
            "method": method, "task": setting, "data": [store], "out": folder,
            "resume": not is_reference(method) and _resume(folder, steps), "preset": preset_name,
            "overrides": [f"train_policy.seed={seed}"] if seed else None}),
            estimate, done, True, needs, folder, 0 if is_reference(method) else steps,
            1 + pipe["settings"].index(setting), reads=ws.wm_run(condition) if condition else None))
    trials = cfg["bench"]["trials"]
    for method, setting, seed in seeded_cells:     # each cell's bench as soon as its policy is trained
        results = ws.bench_cell(method, setting, seed)
        recorded = _trials_recorded(results)
        stages.append(Stage(_seeded(f"bench {method} {setting}", seed), Command("bench", bench, {
            "methods": method, "tasks": setting, "trials": trials, "out": results, "workers": 1, "preset": preset_name,
            "resume": (results / TRIALS).exists(), "train_seed": seed}),
            bench_estimate_s(cfg, rates, [(method, setting)], trials - min(recorded, trials), workers=1),
            recorded >= trials, True, (policy_stage(method, setting, seed),) if has_run_folder(method) else (),
            group=1 + pipe["settings"].index(setting)))
    stages.append(Stage("report", Command("report", report, {
        "results": [ws.bench_cell(m, s, seed) for m, s, seed in seeded_cells], "fmt": "markdown",
        "out": ws.pipeline_results / REPORT, "figures": ws.pipeline_results / FIGURES,
        "with_paper": True, "wm_eval": [ws.wm_run(c, seed) / EVAL for c, seed in wm_runs(pipe)]}),
        fixed["report_s"], False))
    wm_latents_s = {ws.wm_run(c): frames * (rates["train"][wm_job(pipe, c)]["latents_s"]
                                             + rates["train"][wm_job(pipe, c)]["forecast_s"])
                    for c in pipe["wm_conditions"] if c in STREAMED_CONDITIONS}
    return _charge_latents(_skip_unneeded(stages), wm_latents_s)


def users(stages: list[Stage], stage: Stage) -> list[Stage]:
    """The stages that need `stage`."""
    return [s for s in stages if stage.name in s.needs]


def _skip_unneeded(stages: list[Stage]) -> list[Stage]:
    """Mark `recorded` (and done) every job not done whose users are all done — a policy whose cell is
    benched, a world model whose evaluation and policies are: on a machine that continues a run from its
    records (`tfs pipeline --records`), their weights need not be made again; and the data stages
    before the jobs when every job is done."""
    for stage in reversed(stages):                      # a stage's users come after it
        needed_by = users(stages, stage)
        if stage.parallel and not stage.done and needed_by and all(s.done for s in needed_by):
            stage.done = stage.recorded = True
    jobs = [s for s in stages if s.parallel]
    if jobs and all(s.done for s in jobs):
        for stage in stages[:stages.index(jobs[0])]:    # collect, validate, convert
            stage.done = stage.recorded = True
    return stages


def _charge_latents(stages: list[Stage], seconds: dict[Path, float]) -> list[Stage]:
    """Where no job to run writes a world-model run's latents of the store but some read them (the run
    is done, its latents file absent: a machine that continues from the records holds the carried
    weights only), the first of those jobs computes them: `seconds[run]` go into its estimate and the
    other readers wait for it, so the other core trains a job that needs no latents meanwhile. A file
    of another checkpoint or store is computed again too, and is not counted."""
    first: dict[Path, Stage] = {}
    for stage in stages:
        run = stage.reads
        if stage.done or run is None or (run / LATENTS).exists():
            continue
        if run in first:
            stage.needs = (*stage.needs, first[run].name)
            continue
        writer = next((s for s in stages if s.run == run and s.steps), None)     # its training, which writes them
        if writer is None or writer.done:
            stage.estimate_s += seconds[run]
            first[run] = stage
    return stages


def restorable(stages: list[Stage]) -> list[Stage]:
    """The jobs not done whose records may come back from an archive: every user not done writes into
    the job's own run folder (a world model's evaluation) — with that record restored, nothing needs
    the job."""
    return [s for s in stages if s.parallel and not s.done and s.run is not None and s.steps
            and all(u.done or u.run == s.run for u in users(stages, s))]

