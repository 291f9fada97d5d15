"""A training run checked and ready to train, for `tfs train` and the pipeline's trainings: the
training store it reads (the given .h5, one built from dataset folders into the run folder, or
data/store.h5), the torchrun process group, and a world-model or policy run whose every option was
checked (one TfsError line each) before anything trains."""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from tfs_cli.config import load_preset
from tfs_cli.data.paths import store_file
from tfs_cli.errors import TfsError
from tfs_cli.vocabulary import SETTINGS, WM_CONDITIONS, is_reference
from tfs_cli.workspace import MODEL, STORE, Workspace

Say = Callable[[str], None]          # where a line for the user goes


def _default_store(say: Say) -> Path:
    """data/store.h5 over every dataset folder under data/ (the working-folder convention), rebuilt
    when the set of datasets changed."""
    import h5py

    from tfs_cli.data.manifest import MANIFEST
    from tfs_cli.data.store import build_store

    workspace = Workspace()
    folders = sorted(p for p in workspace.data.glob("*") if (p / MANIFEST).exists())
    if not folders:
        raise TfsError("no datasets under data/: record some with `tfs collect --task TASK`, or pass --data")
    store = workspace.store
    if store.exists():
        with h5py.File(store, "r") as f:
            if sorted(json.loads(f.attrs.get("sources", "[]"))) == [str(p) for p in folders]:
                return store
    say(f"building the training store {store} from {len(folders)} datasets")
    build_store(folders, store)
    return store


def training_store(data: list[Path] | None, out: Path, say: Say = print) -> Path:
    """The training store a run in `out` reads: the given .h5, one built from the dataset folders
    `data` into the run folder, or the default data/store.h5."""
    if not data:
        return _default_store(say)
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
        say(f"building the training store {store} from {len(data)} datasets")
        build_store(data, store)
    return store


def init_distributed(device: str) -> str:
    """Under torchrun (WORLD_SIZE > 1): join the process group (nccl on GPUs, gloo otherwise) and
    pin this rank's GPU; returns the device to train on."""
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


def check_new_run(out: Path, resume: bool) -> None:
    """Refuse to train over the run `out` holds unless it continues (`resume`)."""
    if (out / MODEL).exists() and not resume:
        raise TfsError(f"{out} already holds a run: add --resume to continue it, or choose another --out")


def _trained(out: Path, final: dict) -> str:
    return f"wrote {out}: validation " + ", ".join(f"{k} {v:.4f}" for k, v in final.items())


@dataclass(frozen=True)
class WmTraining:
    """A world-model run of `condition` on `store` into `out`, checked (`wm_training`)."""

    store: Path
    cfg: dict
    condition: str
    out: Path
    resume: bool
    device: str
    tokenizer: Path | None
    latents: bool

    @property
    def steps(self) -> int:
        return self.cfg["train_wm"]["steps"]

    def run(self, on_step: Callable[[int, dict], None] | None = None) -> str:
        """Train (or resume) it, `on_step(step, loss parts)` after each step; returns the line that says
        what it wrote."""
        from tfs_cli.train.wm import train_wm

        final, _ = train_wm(self.store, self.cfg, self.condition, self.out, self.resume, on_step, self.device,
                            self.tokenizer, self.latents)
        return _trained(self.out, final)


def wm_training(data: list[Path] | None, condition: str, out: Path, tokenizer: Path | None = None,
                latents: bool = True, resume: bool = False, device: str = "auto", preset: str = "cpu",
                overrides: list[str] | None = None, say: Say = print) -> WmTraining:
    """`tfs train wm`'s run, checked: the condition, the run folder, the `tokenizer` run it takes frozen
    and the training store."""
    if condition not in WM_CONDITIONS:
        raise TfsError(f"unknown --condition {condition!r}: use one of {', '.join(WM_CONDITIONS)}")
    cfg = load_preset(preset, overrides or [])
    device = init_distributed(device)
    check_new_run(out, resume)
    if tokenizer is not None and not (tokenizer / MODEL).exists():
        raise TfsError(f"--tokenizer {tokenizer} holds no trained world model: train it first with `tfs train wm`")
    return WmTraining(training_store(data, out, say), cfg, condition, out, resume, device, tokenizer, latents)


@dataclass(frozen=True)
class PolicyTraining:
    """A policy run of `method` on `store`'s episodes of `tasks` (None: every one) into `out`, checked
    (`policy_training`); a reference (mean, replay) is fitted without gradient steps."""

    method: str
    store: Path
    cfg: dict
    out: Path
    tasks: list[str] | None
    wm: Path | None
    resume: bool
    device: str
    vision_weights: str | None

    @property
    def steps(self) -> int:
        """The training steps it takes (0 for a reference)."""
        from tfs_cli.train.policy import planned_steps

        return 0 if is_reference(self.method) else planned_steps(self.store, self.cfg, self.tasks)

    def run(self, on_step: Callable[[int, dict], None] | None = None) -> str:
        """Train (or resume) it, `on_step(step, loss parts)` after each step, or fit the reference;
        returns the line that says what it wrote."""
        if is_reference(self.method):
            from tfs_cli.train.reference import write_reference

            meta = write_reference(self.method, self.store, self.out, self.tasks)
            return (f"wrote {self.out}: {self.method} of {meta['episodes']['train']} training episode(s), "
                    f"{meta['frames']} frames, of {', '.join(self.tasks or ['every task'])}")
        from tfs_cli.train.policy import train_policy

        final, _ = train_policy(self.store, self.cfg, self.method, self.out, self.tasks, self.wm, self.resume,
                                on_step, self.device, self.vision_weights)
        return _trained(self.out, final)


def policy_training(method: str, task: str | None = None, data: list[Path] | None = None, wm: Path | None = None,
                    out: Path | None = None, vision_weights: str | None = None, resume: bool = False,
                    device: str = "auto", preset: str = "cpu", overrides: list[str] | None = None,
                    say: Say = print) -> PolicyTraining:
    """`tfs train policy`'s run, checked: the method, the task setting (default: the `out` folder's name
    when it is one, else every episode; a perturbation setting adds its nominal demos), the run folder
    (default runs/policy/METHOD/TASK), the world-model run (default: the method's condition's) and the
    training store."""
    from tfs_cli.methods.registry import get_method
    from tfs_cli.train.budget import training_tasks

    spec = None if is_reference(method) else get_method(method)
    cfg = load_preset(preset, overrides or [])
    if task is not None and task not in SETTINGS:
        raise TfsError(f"unknown --task {task!r}: use one of {', '.join(SETTINGS)}")
    out = out or Workspace().policy_run(method, task or "all")
    task = task or (out.name if out.name in SETTINGS else None)
    check_new_run(out, resume)
    tasks = training_tasks(task) if task else None
    if spec is None:
        return PolicyTraining(method, training_store(data, out, say), cfg, out, tasks, None, resume, device,
                              vision_weights)
    device = init_distributed(device)
    wm = wm or (Workspace().wm_run(spec.wm_condition) if spec.wm_condition else None)
    return PolicyTraining(method, training_store(data, out, say), cfg, out, tasks, wm, resume, device, vision_weights)
