"""`tfs train wm` and `tfs train policy`."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

from tfs_cli.cli.common import Device, Log, Overrides, Preset, Resume, TrainingData, with_log
from tfs_cli.config import load_preset
from tfs_cli.vocabulary import OURS, WRENCH, has_run_folder, is_reference
from tfs_cli.workspace import Workspace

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
    log: Log = None,
) -> None:
    from tfs_cli.train.run import wm_training

    training = wm_training(data, condition, out, tokenizer, latents, resume, device, preset,
                           with_log(overrides, "train_wm", log),
                           Console().print)
    columns = (TextColumn("[bold]training"), BarColumn(), MofNCompleteColumn(),
               TextColumn("loss {task.fields[loss]:.4f} mse {task.fields[mse]:.4f} sigreg {task.fields[sig]:.3f} "
                          "· val rel-mse {task.fields[val]}"), TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn())
    with Progress(*columns) as bar:
        task = bar.add_task("", total=training.steps, loss=0.0, mse=0.0, sig=0.0, val="–")

        def on_step(step: int, parts: dict) -> None:
            fields = {"loss": parts["loss"], "mse": parts["mse"], "sig": parts["sigreg"]}
            if "val_rel_mse" in parts:
                fields["val"] = f"{parts['val_rel_mse']:.3f}"
            bar.update(task, completed=step, **fields)

        line = training.run(on_step)
    Console().print(line)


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
    log: Log = None,
) -> None:
    from tfs_cli.train.run import policy_training

    if is_reference(method) and not has_run_folder(method):      # zero: nothing to fit
        Console(soft_wrap=True).print(f"{method} needs no training: `tfs bench --methods {method}` runs it without a "
                                      "run folder")
        return
    training = policy_training(method, task, data, wm, out, vision_weights, resume, device, preset,
                               with_log(overrides, "train_policy", log),
                               Console().print)
    if is_reference(method):
        Console().print(training.run())
        return
    with LossBar(method, training.steps, "action error", "val_action_error") as on_step:
        line = training.run(on_step)
    Console().print(line)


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
    log: Log = None,
) -> None:
    from tfs_cli.train.run import check_new_run, training_store
    from tfs_cli.train.vision import train_vision as run_training

    cfg = load_preset(preset, with_log(overrides, "train_vision", log))
    check_new_run(out, resume)
    store = training_store(data, out, Console().print)
    with LossBar("vision", cfg["train_vision"]["steps"], "mse", "val_mse") as on_step:
        final = run_training(store, cfg, out, resume, device, on_step)
    poses = f", object position error {final['pose_mm']:.1f} mm" if "pose_mm" in final else ""
    Console().print(f"wrote {out}: validation reconstruction mse {final['mse']:.4f}{poses}; train policies on it with "
                    f"--set policy.vision.name=spatial_ae (--vision-weights {out}/encoder.safetensors)")
