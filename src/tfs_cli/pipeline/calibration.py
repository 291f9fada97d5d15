"""The rates behind `tfs pipeline`'s time estimates, measured on this machine and cached.

A short calibration (two or three minutes on two cores) runs, two at a time on one thread each — the way
the pipeline runs its trainings — a few training steps and one validation pass of every model the
plan trains (`tfs_cli.train.throughput`), and expert episodes of every task with the camera, two at a
time as collect runs them (first, before any training item):

  train[job]      step_s, validation_s (job: a method, `wm:<condition>` or `wm:<condition>:shared`,
                  a condition trained on the wrench model's frozen tokenizer), sample_s (one chunk for
                  a bench batch: a policy's re-planning), latents_s (a world model's tokenizer per
                  frame), forecast_s (the wrench and none models: the chunk forecast made at a frame)
  episode[task]   frames, seconds (simulated and written, collect's rate) and sim_seconds (the
                  bench's sim rate) of an expert episode with the camera: the mean over
                  EPISODE_SEEDS seeds (an episode's length varies with its seed by up to a third)

The cache (`runs/pipeline_calibration.json`) is keyed by everything the rates depend on: the
preset's sizes, the jobs, the machine, torch and tfs; another key measures again. Measure on a quiet
machine: another job on the same cores slows every rate, and the estimate with it.
"""

from __future__ import annotations

import hashlib
import json
import multiprocessing
import os
import platform
import time
from pathlib import Path

from tfs_cli.atomic import write_json
from tfs_cli.sim.tasks.spec import load_task_spec
from tfs_cli.vocabulary import WRENCH, is_reference

CALIBRATION = "pipeline_calibration.json"
SECTIONS = ("sim", "wm", "train_wm", "policy", "train_policy", "baselines", "bench")
LENGTHS = ("steps", "min_epochs", "warmup", "val_every", "seed", "log")   # how long a run trains, where its metrics
                                                                         # go: no rate depends on them
VERSION = 6                 # of what the calibration measures: another version measures again
STEPS, WARMUP = 6, 2        # timed and untimed training steps per job (its rate: the median)
EPISODE_SEEDS = 3           # expert episodes per task


def shares_tokenizer(pipe: dict, condition: str, seed: int = 0) -> bool:
    """Whether the plan trains seed `seed` of `condition`'s world model on the frozen tokenizer of the
    wrench model of seed 0 (every world model but that one, with `pipeline.shared_tokenizer`)."""
    return pipe["shared_tokenizer"] and WRENCH in pipe["wm_conditions"] and (condition != WRENCH or seed > 0)


def wm_job(pipe: dict, condition: str, seed: int = 0) -> str:
    """The calibration job of seed `seed` of `condition`'s world model in the plan."""
    return f"wm:{condition}" + (":shared" if shares_tokenizer(pipe, condition, seed) else "")


def training_jobs(pipe: dict) -> list[str]:
    """Every model kind the plan trains: its world models (`wm_job`) and each learned method or ablation."""
    methods = [m for m in [*pipe["methods"], *pipe["ablations"]] if not is_reference(m)]
    models = [wm_job(pipe, c, s) for c in pipe["wm_conditions"] for s in range(pipe["wm_seeds"][c])]
    return list(dict.fromkeys(models)) + list(dict.fromkeys(methods))


def calibration_key(cfg: dict) -> str:
    """sha256 of what the rates depend on."""
    import torch

    import tfs_cli

    preset = {k: {name: v for name, v in cfg[k].items() if not (k.startswith("train_") and name in LENGTHS)}
              for k in SECTIONS}
    facts = {"version": VERSION, "preset": preset, "jobs": training_jobs(cfg["pipeline"]),
             "machine": [platform.machine(), platform.processor(),
             os.cpu_count(), _cpu_model()], "torch": torch.__version__, "tfs": tfs_cli.__version__}
    return "sha256:" + hashlib.sha256(json.dumps(facts, sort_keys=True, default=str).encode()).hexdigest()


def _cpu_model(cpuinfo: Path = Path("/proc/cpuinfo")) -> str:
    """The first CPU's model name, family, model and stepping: the name alone can be one for several
    generations (two 2-core machines here both say "AMD EPYC", a Zen 1 and a Zen 3 running twice as fast)."""
    fields = {}
    try:
        for line in cpuinfo.read_text().splitlines():
            name, _, value = line.partition(":")
            if not name.strip():                     # the first processor's block ends
                break
            fields.setdefault(name.strip(), value.strip())
    except OSError:
        pass
    parts = [fields.get(k) for k in ("model name", "cpu family", "model", "stepping")]
    return " / ".join(p for p in parts if p) or platform.processor()


def _measure(task: tuple[str, str, dict]) -> tuple[str, str, dict]:
    """One calibration item in a worker process on one thread."""
    import torch

    torch.set_num_threads(1)
    kind, name, cfg = task
    if kind == "train":
        from tfs_cli.train.throughput import measure_job

        return kind, name, measure_job(cfg, name, STEPS, WARMUP)
    name, seed = name
    os.environ.setdefault("MUJOCO_GL", "egl")
    import tempfile

    from tfs_cli.data.episode import write_episode
    from tfs_cli.sim.episode import Recorder

    recorder = Recorder(load_task_spec(name), cfg["sim"], rgb=True)
    start = time.perf_counter()
    episode = recorder.record(seed)
    simulated = time.perf_counter()
    with tempfile.TemporaryDirectory() as folder:            # collect also compresses and writes it
        write_episode(Path(folder) / "episode.h5", episode)
    return kind, name, {"frames": int(episode.frames), "seconds": time.perf_counter() - start,
                        "sim_seconds": simulated - start}


def calibrate(cfg: dict, workers: int, progress=None) -> dict:
    """Measure every rate (module docstring) with `workers` single-thread processes."""
    pipe = cfg["pipeline"]
    tasks = [("episode", (task, seed), cfg) for task in [*pipe["settings"], "primitives"]
             for seed in range(EPISODE_SEEDS)]                 # first: the workers record side by side
    tasks += [("train", job, cfg) for job in training_jobs(pipe)]
    rates: dict = {"train": {}, "episode": {}}
    episodes: dict[str, list[dict]] = {}
    context = multiprocessing.get_context("spawn")
    with context.Pool(max(1, workers), maxtasksperchild=4) as pool:
        for kind, name, result in pool.imap_unordered(_measure, tasks):
            if kind == "train":
                rates["train"][name] = result
            else:
                episodes.setdefault(name, []).append(result)
            if progress is not None:
                progress(name)
    rates["episode"] = {task: {key: sum(r[key] for r in runs) / len(runs) for key in runs[0]}
                        for task, runs in episodes.items()}
    return rates


def load_or_calibrate(cfg: dict, runs: Path, workers: int, console=None, again: bool = False) -> dict:
    """The cached rates for this preset and machine, measured first when absent, stale or `again`."""
    path, key = runs / CALIBRATION, calibration_key(cfg)
    if path.exists() and not again:
        try:
            cached = json.loads(path.read_text())
            if cached.get("key") == key:
                return cached["rates"]
        except (OSError, ValueError):
            pass
    if console is not None:
        console.print("calibrating the time estimates on this machine (once per preset and machine, two or three "
                      "minutes; measure on a quiet machine) ...")
    start = time.perf_counter()
    rates = calibrate(cfg, workers)
    runs.mkdir(parents=True, exist_ok=True)
    write_json(path, {"key": key, "measured_s": round(time.perf_counter() - start, 1), "rates": rates})
    return rates
