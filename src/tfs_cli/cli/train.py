"""`tfs train wm` and `tfs train policy`."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

from tfs_cli.cli.common import Device, Overrides, Preset, Resume, TrainingData, store_file
from tfs_cli.config import load_preset
from tfs_cli.errors import TfsError
from tfs_cli.vocabulary import OURS, SETTINGS, WRENCH, ZERO, is_reference
from tfs_cli.workspace import MODEL, STORE, Workspace

train_app = typer.Typer(no_args_is_help=True, help="Train models: the tactile world model and the policies.")


WORKSPACE = Workspace()


class LossBar:
    """A training progress bar (loss, the last validation figure `key` as `label`, rate and ETA); entering it
    gives the trainer's `on_step(step, parts)`."""

    def __init__(self, title: str, steps: int, label: str, key: str):
        self.steps, self.key = steps, key
        self.bar = Progress(TextColumn(f"[bold]{title}"), BarColumn(), MofNCompleteColumn(),
                            TextColumn(f"loss {{task.fields[loss]:.4f}} · val {label} {{task.fields[val]}}"),
                            TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn())

    def __enter__(self):
        self.bar.__enter__()
        task = self.bar.add_task("", total=self.steps, loss=0.0, val="–")

        def on_step(step: int, parts: dict) -> None:
            fields = {"loss": parts["loss"]} | ({"val": f"{parts[self.key]:.4f}"} if self.key in parts else {})
            self.bar.update(task, completed=step, **fields)

        return on_step

    def __exit__(self, *exc) -> None:
        self.bar.__exit__(*exc)


def _default_store() -> Path:
    """data/store.h5 over every dataset folder under data/ (the working-folder convention),
    rebuilt when the set of datasets changed."""
    import h5py

    from tfs_cli.data.manifest import MANIFEST
    from tfs_cli.data.store import build_store

    folders = sorted(p for p in WORKSPACE.data.glob("*") if (p / MANIFEST).exists())
    if not folders:
        raise TfsError("no datasets under data/: record some with `tfs collect --task TASK`, or pass --data")
    store = WORKSPACE.store
    if store.exists():
        with h5py.File(store, "r") as f:
            if sorted(json.loads(f.attrs.get("sources", "[]"))) == [str(p) for p in folders]:
                return store
    Console().print(f"building the training store {store} from {len(folders)} datasets")
    build_store(folders, store)
    return store


def _store(data: list[Path] | None, out: Path) -> Path:
    """A training store: the given .h5, one built from dataset folders into the run folder, or
    the default data/store.h5."""
    if not data:
        return _default_store()
    if len(data) == 1 and data[0].suffix == ".h5":
        return store_file(data[0])
    from tfs_cli.data.store import build_store

    for folder in data:
        if folder.is_file() and folder.suffix == ".h5":
            store_file(folder)
            raise TfsError("give one training store (.h5) or dataset folders, not several stores")
        if not folder.is_dir():
            raise TfsError(f"{folder} is neither a training store (.h5) nor a dataset folder")
    store = out / STORE
    if not store.exists():
        Console().print(f"building the training store {store} from {len(data)} datasets")
        build_store(data, store)
    return store


def _init_distributed(device: str) -> str:
    """Under torchrun (WORLD_SIZE > 1): join the process group (nccl on GPUs, gloo otherwise) and
    pin this rank's GPU; returns the device to train on."""
    import os

    import torch
    import torch.distributed as dist

    if int(os.environ.get("WORLD_SIZE", "1")) <= 1 or dist.is_initialized():
        return device
    cuda = torch.cuda.is_available() and device in ("auto", "cuda")
    dist.init_process_group("nccl" if cuda else "gloo")
    if cuda:
        local = int(os.environ.get("LOCAL_RANK", "0"))
        torch.cuda.set_device(local)
        return f"cuda:{local}"
    return "cpu" if device == "auto" else device


@train_app.command("wm", help="Train TacForceWM on windows from a training store (or dataset folders).")
def train_wm(
    data: TrainingData = None,
    condition: Annotated[str, typer.Option("--condition", help="wrench, state, rgb or none.")] = "wrench",
    out: Annotated[Path, typer.Option("--out", help="Run folder.")] = WORKSPACE.wm_run(WRENCH),
    tokenizer: Annotated[Path | None, typer.Option(
        "--tokenizer", help="A world-model run whose tokenizer this run takes, frozen (it trains the condition "
        "encoder and the predictor on that run's latents): how the Table II conditions share one latent space.")] = None,
    latents: Annotated[bool, typer.Option(
        "--latents/--no-latents", help="Write the run's latents of the store for the policies when it ends "
        "(wrench and none runs; `tfs train policy` computes them when absent). Off for a run no policy reads, "
        "such as a Table II seed.")] = True,
    resume: Resume = False,
    device: Device = "auto",
    preset: Preset = "cpu",
    overrides: Overrides = None,
) -> None:
    from tfs_cli.train.wm import train_wm as run_training
    from tfs_cli.vocabulary import WM_CONDITIONS

    if condition not in WM_CONDITIONS:
        raise TfsError(f"unknown --condition {condition!r}: use one of {', '.join(WM_CONDITIONS)}")
    cfg = load_preset(preset, overrides or [])
    device = _init_distributed(device)
    if (out / MODEL).exists() and not resume:
        raise TfsError(f"{out} already holds a run: add --resume to continue it, or choose another --out")
    if tokenizer is not None and not (tokenizer / MODEL).exists():
        raise TfsError(f"--tokenizer {tokenizer} holds no trained world model: train it first with `tfs train wm`")
    store = _store(data, out)
    steps = cfg["train_wm"]["steps"]
    columns = (TextColumn("[bold]training"), BarColumn(), MofNCompleteColumn(),
               TextColumn("loss {task.fields[loss]:.4f} mse {task.fields[mse]:.4f} sigreg {task.fields[sig]:.3f} "
                          "· val rel-mse {task.fields[val]}"), TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn())
    with Progress(*columns) as bar:
        task = bar.add_task("", total=steps, loss=0.0, mse=0.0, sig=0.0, val="–")

        def on_step(step: int, parts: dict) -> None:
            fields = {"loss": parts["loss"], "mse": parts["mse"], "sig": parts["sigreg"]}
            if "val_rel_mse" in parts:
                fields["val"] = f"{parts['val_rel_mse']:.3f}"
            bar.update(task, completed=step, **fields)

        final, _ = run_training(store, cfg, condition, out, resume, on_step, device, tokenizer, latents)
    Console().print(f"wrote {out}: validation " + ", ".join(f"{k} {v:.4f}" for k, v in final.items()))


@train_app.command("policy", help="Train a policy (TacForeSight, an ablation or a baseline), or fit a reference "
                   "(mean, replay), for one task setting.")
def train_policy(
    method: Annotated[str, typer.Option("--method", help="tacforesight, an ablation, a baseline (dp, ...) or "
                                        "a reference (mean, replay: fitted without gradient steps; zero needs no "
                                        "training).")] = OURS,
    task: Annotated[str, typer.Option("--task", help="Task setting; perturbation settings add their nominal demos "
                                      "(default: the --out folder's name when it is a setting, else every "
                                      "episode).")] = None,
    data: TrainingData = None,
    wm: Annotated[Path, typer.Option("--wm", help="World-model run (default: runs/wm/default; runs/wm/none for "
                                     "no_force_condition).")] = None,
    out: Annotated[Path, typer.Option("--out", help="Run folder (default: runs/policy/METHOD/TASK).")] = None,
    vision_weights: Annotated[str, typer.Option("--vision-weights", help="DINOv2-small weights file (dinov2_small "
                                                "presets; else $TFS_DINOV2_WEIGHTS).")] = None,
    resume: Resume = False,
    device: Device = "auto",
    preset: Preset = "cpu",
    overrides: Overrides = None,
) -> None:
    from tfs_cli.methods.registry import get_method
    from tfs_cli.train.budget import training_tasks
    from tfs_cli.train.policy import planned_steps
    from tfs_cli.train.policy import train_policy as run_training

    if method == ZERO:
        Console(soft_wrap=True).print("zero needs no training: `tfs bench --methods zero` runs it without a run folder")
        return
    spec = None if is_reference(method) else get_method(method)
    cfg = load_preset(preset, overrides or [])
    if task is not None and task not in SETTINGS:
        raise TfsError(f"unknown --task {task!r}: use one of {', '.join(SETTINGS)}")
    out = out or WORKSPACE.policy_run(method, task or "all")
    task = task or (out.name if out.name in SETTINGS else None)
    if (out / MODEL).exists() and not resume:
        raise TfsError(f"{out} already holds a run: add --resume to continue it, or choose another --out")
    if spec is None:
        _fit_reference(method, _store(data, out), out, training_tasks(task) if task else None)
        return
    device = _init_distributed(device)
    store = _store(data, out)
    wm_folder = wm or (WORKSPACE.wm_run(spec.wm_condition) if spec.wm_condition else None)
    tasks = training_tasks(task) if task else None
    with LossBar(method, planned_steps(store, cfg, tasks), "action error", "val_action_error") as on_step:
        final, _ = run_training(store, cfg, method, out, tasks, wm_folder, resume, on_step, device, vision_weights)
    Console().print(f"wrote {out}: validation " + ", ".join(f"{k} {v:.4f}" for k, v in final.items()))


def _fit_reference(method: str, store: Path, out: Path, tasks: list[str] | None) -> None:
    """`mean` or `replay`: read the training episodes, write the run folder (no gradient steps)."""
    from tfs_cli.train.reference import write_reference

    meta = write_reference(method, store, out, tasks)
    episodes = meta["episodes"]["train"]
    Console().print(f"wrote {out}: {method} of {episodes} training episode(s), {meta['frames']} frames, of "
                    f"{', '.join(tasks or ['every task'])}")


@train_app.command("vision", help="Train the frozen in-domain camera encoder (a spatial autoencoder on the store's "
                   "frames, optionally locating the objects: train_vision.pose_weight) that policies read with "
                   "policy.vision.name=spatial_ae.")
def train_vision(
    data: TrainingData = None,
    out: Annotated[Path, typer.Option("--out", help="Run folder.")] = WORKSPACE.vision_run(),
    resume: Resume = False,
    device: Device = "auto",
    preset: Preset = "cpu",
    overrides: Overrides = None,
) -> None:
    from tfs_cli.train.vision import train_vision as run_training

    cfg = load_preset(preset, overrides or [])
    if (out / MODEL).exists() and not resume:
        raise TfsError(f"{out} already holds a run: add --resume to continue it, or choose another --out")
    store = _store(data, out)
    with LossBar("vision", cfg["train_vision"]["steps"], "mse", "val_mse") as on_step:
        final = run_training(store, cfg, out, resume, device, on_step)
    poses = f", object position error {final['pose_mm']:.1f} mm" if "pose_mm" in final else ""
    Console().print(f"wrote {out}: validation reconstruction mse {final['mse']:.4f}{poses}; train policies on it with "
                    f"--set policy.vision.name=spatial_ae (--vision-weights {out}/encoder.safetensors)")
