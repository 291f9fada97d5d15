"""The plan of `tfs pipeline`: the whole chain in a working folder as the commands a user would type —
collect (task demos, recovery demos, primitives) → validate → convert to the training store → train
the world models (all four conditions) and evaluate them → train every policy → bench each setting →
report. Each stage calls the library function its command calls (`tfs_cli.pipeline.commands`). A
stage whose outputs are complete is skipped, an unfinished one resumes, so an interrupted pipeline
continues where it stopped.

Sizes come from the preset's `pipeline` section (episodes, methods, settings); the time estimates
from rates measured on this machine (`tfs_cli.pipeline.calibration`, `tfs_cli.pipeline.estimates`),
except the few small stages whose fixed seconds the preset's `pipeline.estimate` gives. The
trainings, and each cell's bench once its policy is trained, run two at a time on one thread each
(`tfs_cli.pipeline.schedule`), setting by setting so that a cell's records exist as early as they
can; collect runs alone on every core. A job whose users are all done is skipped (`recorded`): what
continuing a run from its archived records leaves (`tfs pipeline --records`, tfs_cli.report.restore).
"""

from __future__ import annotations

from pathlib import Path

from tfs_cli.bench.plan import plan_cells
from tfs_cli.methods.registry import get_method
from tfs_cli.pipeline import commands
from tfs_cli.pipeline.calibration import shares_tokenizer, wm_job
from tfs_cli.pipeline.estimates import bench_estimate_s, setting_steps, training_s
from tfs_cli.pipeline.outputs import (
    WORKSPACE,
    resumable_steps,
    resumes,
    run_complete,
    successes,
    trials_recorded,
)
from tfs_cli.pipeline.stages import Command, Stage, users
from tfs_cli.vocabulary import EXPERT, STREAMED_CONDITIONS, WRENCH, has_run_folder, is_learned, is_reference
from tfs_cli.workspace import EVAL, FIGURES, LATENTS, MODEL, REPORT, TRIALS

Cell = tuple[str, str, int]          # (method, setting, training seed)


def wm_runs(pipe: dict) -> list[tuple[str, int]]:
    """(condition, training seed) of every world model the plan trains, seed by seed: seed 0 of every
    condition first (the policies read those; the wrench model of seed 0 first, whose tokenizer the
    others share)."""
    seeds = pipe["wm_seeds"]
    return [(c, s) for s in range(max(seeds[c] for c in pipe["wm_conditions"]))
            for c in pipe["wm_conditions"] if s < seeds[c]]


def wm_stage(condition: str, seed: int) -> str:
    return f"train wm ({condition})" if seed == 0 else f"train wm ({condition}, seed {seed})"


def policy_seeds(pipe: dict, method: str) -> int:
    """How many training seeds the plan trains and benches of `method` (`pipeline.policy_seeds`; 1 for a method
    it does not name: the references, and a method without weights benches once)."""
    return pipe["policy_seeds"].get(method, 1) if is_learned(method) else 1


def _seeded(name: str, seed: int) -> str:
    return name if seed == 0 else f"{name} (seed {seed})"


def policy_stage(method: str, setting: str, seed: int = 0) -> str:
    return _seeded(f"train policy {method} {setting}", seed)


def _episodes(pipe: dict, task: str) -> int:
    return pipe["primitives"] if task == "primitives" else pipe["episodes"]


def _data_stages(preset_name: str, cfg: dict, rates: dict, tasks: list[str], frames: float) -> list[Stage]:
    """Collect every task (what its dataset misses), validate each dataset, convert them to the store."""
    pipe, fixed, ws = cfg["pipeline"], cfg["pipeline"]["estimate"], WORKSPACE
    workers = pipe["workers"]
    stages: list[Stage] = []
    for task in tasks:
        count, folder, episode = _episodes(pipe, task), ws.dataset(task), rates["episode"][task]
        left = max(0, count - successes(folder))          # a resumed collect records what is missing
        stages.append(Stage(f"collect {task}", Command("collect", commands.collect, {
            "task": task, "episodes": count, "out": folder, "workers": workers, "resume": True,
            "preset": preset_name}, commands.COLLECT), left * episode["seconds"] / workers, left == 0))
    stages += [Stage(f"validate {t}", Command("validate", commands.validate, {"path": ws.dataset(t)}, commands.VALIDATE),
                     fixed["validate_s"], False) for t in tasks]
    stages.append(Stage("convert to the training store", Command("convert", commands.convert, {
        "sources": [ws.dataset(t) for t in sorted(tasks)], "to": "store", "out": ws.store,
        "valid_ratio": pipe["valid_ratio"]}, commands.CONVERT), frames * fixed["convert_frame_s"], ws.store.exists()))
    return stages


def _wm_stages(preset_name: str, cfg: dict, rates: dict, frames: float) -> list[Stage]:
    """Train every world model (`wm_runs`) and evaluate each."""
    pipe, fixed, ws = cfg["pipeline"], cfg["pipeline"]["estimate"], WORKSPACE
    wm_cfg, store, stages = cfg["train_wm"], ws.store, []
    for condition, seed in wm_runs(pipe):
        folder, job = ws.wm_run(condition, seed), rates["train"][wm_job(pipe, condition, seed)]
        steps = wm_cfg["steps"]
        estimate = training_s(job, steps, resumable_steps(folder), wm_cfg["val_every"], fixed["job_start_s"])
        shared = shares_tokenizer(pipe, condition, seed)
        if condition in STREAMED_CONDITIONS and seed == 0:      # the latents it writes for the policies: z and ẑ
            estimate += frames * (job["forecast_s"] + (0 if shared else job["latents_s"]))   # (a shared run copies z)
        train_name = wm_stage(condition, seed)
        stages.append(Stage(train_name, Command("train wm", commands.train_wm, {
            "data": [store], "condition": condition, "out": folder,
            "tokenizer": ws.wm_run(WRENCH) if shared else None, "latents": seed == 0, "resume": resumes(folder, steps),
            "preset": preset_name, "overrides": [f"train_wm.seed={seed}"] if seed else None}, commands.TRAIN_WM),
            estimate, run_complete(folder, steps), True, (wm_stage(WRENCH, 0),) if shared else (), folder, steps,
            reads=ws.wm_run(WRENCH) if shared else None))
        split = "valid" if pipe["valid_ratio"] > 0 else "train"           # quick holds nothing out
        stages.append(Stage(f"eval {train_name[len('train '):]}", Command("eval wm", commands.eval_wm, {
            "ckpt": folder, "data": store, "split": split, "as_json": folder / EVAL, "figures": folder / FIGURES},
            commands.EVAL_WM), fixed["job_start_s"] + fixed["eval_wm_s"] + fixed["figures_s"],
            (folder / EVAL).exists(), True, (train_name,), folder))
    return stages


def _seeded_cells(pipe: dict) -> list[Cell]:
    """The bench's cells, each training seed of a cell its own."""
    methods = [*pipe["methods"], *pipe["references"], *([EXPERT] if pipe["expert"] else [])]
    cells = plan_cells(methods, list(pipe["ablations"]), list(pipe["settings"]))
    return [(m, s, seed) for m, s in cells for seed in range(policy_seeds(pipe, m))]


def _policy_stages(preset_name: str, cfg: dict, rates: dict, cells: list[Cell]) -> list[Stage]:
    """Train the policy of every cell that reads a run folder (fit it, for a reference)."""
    pipe, fixed, ws = cfg["pipeline"], cfg["pipeline"]["estimate"], WORKSPACE
    store, stages = ws.store, []
    steps_of = setting_steps(cfg, rates, store)
    for method, setting, seed in [cell for cell in cells if has_run_folder(cell[0])]:
        folder, steps = ws.policy_run(method, setting, seed), steps_of[setting]
        condition = None
        if is_reference(method):             # fitted from the demos without gradient steps
            estimate, done, needs = fixed["job_start_s"] + fixed["reference_s"], (folder / MODEL).exists(), ()
        else:
            condition = get_method(method).wm_condition
            estimate = training_s(rates["train"][method], steps, resumable_steps(folder),
                                  cfg["train_policy"]["val_every"], fixed["job_start_s"])
            done, needs = run_complete(folder, steps), (f"train wm ({condition})",) if condition else ()
        stages.append(Stage(policy_stage(method, setting, seed), Command("train policy", commands.train_policy, {
            "method": method, "task": setting, "data": [store], "out": folder,
            "resume": not is_reference(method) and resumes(folder, steps), "preset": preset_name,
            "overrides": [f"train_policy.seed={seed}"] if seed else None}, commands.TRAIN_POLICY),
            estimate, done, True, needs, folder, 0 if is_reference(method) else steps,
            1 + pipe["settings"].index(setting), reads=ws.wm_run(condition) if condition else None))
    return stages


def _bench_stages(preset_name: str, cfg: dict, rates: dict, cells: list[Cell]) -> list[Stage]:
    """Bench each cell, on one worker, as soon as its policy is trained."""
    pipe, trials, stages = cfg["pipeline"], cfg["bench"]["trials"], []
    for method, setting, seed in cells:
        results = WORKSPACE.bench_cell(method, setting, seed)
        recorded = trials_recorded(results)
        stages.append(Stage(_seeded(f"bench {method} {setting}", seed), Command("bench", commands.bench, {
            "methods": method, "tasks": setting, "trials": trials, "out": results, "workers": 1, "preset": preset_name,
            "resume": (results / TRIALS).exists(), "train_seed": seed}, commands.BENCH),
            bench_estimate_s(cfg, rates, [(method, setting)], trials - min(recorded, trials), workers=1),
            recorded >= trials, True, (policy_stage(method, setting, seed),) if has_run_folder(method) else (),
            group=1 + pipe["settings"].index(setting)))
    return stages


def _report_stage(cfg: dict, cells: list[Cell]) -> Stage:
    """The report of every cell's records and every world model's evaluation."""
    ws = WORKSPACE
    return Stage("report", Command("report", commands.report, {
        "results": [ws.bench_cell(m, s, seed) for m, s, seed in cells], "fmt": "markdown",
        "out": ws.pipeline_results / REPORT, "figures": ws.pipeline_results / FIGURES,
        "with_paper": True, "wm_eval": [ws.wm_run(c, seed) / EVAL for c, seed in wm_runs(cfg["pipeline"])]},
        commands.REPORT), cfg["pipeline"]["estimate"]["report_s"], False)


def plan_stages(preset_name: str, cfg: dict, rates: dict) -> list[Stage]:
    """Every stage of the pipeline in order, with its command, its estimate from the measured `rates`
    (`tfs_cli.pipeline.calibration`) and whether it is done."""
    pipe = cfg["pipeline"]
    tasks = [*pipe["settings"], "primitives"]
    frames = sum(_episodes(pipe, task) * rates["episode"][task]["frames"] for task in tasks)
    cells = _seeded_cells(pipe)
    stages = [*_data_stages(preset_name, cfg, rates, tasks, frames), *_wm_stages(preset_name, cfg, rates, frames),
              *_policy_stages(preset_name, cfg, rates, cells), *_bench_stages(preset_name, cfg, rates, cells),
              _report_stage(cfg, cells)]
    wm_latents_s = {WORKSPACE.wm_run(c): frames * (rates["train"][wm_job(pipe, c)]["latents_s"]
                                                    + rates["train"][wm_job(pipe, c)]["forecast_s"])
                    for c in pipe["wm_conditions"] if c in STREAMED_CONDITIONS}
    return _charge_latents(_skip_unneeded(stages), wm_latents_s)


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
