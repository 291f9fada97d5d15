"""Run folders on disk, one module for the trainer and the run time: config.yaml (everything needed
to rebuild the model), the weights (model.safetensors, what inference uses; train.safetensors, the raw
weights of a run trained with an EMA), state.pt (optimizer, scheduler and step; tensors only, loaded
with weights_only=True), metrics.jsonl, a world-model run as a model, and a run's identity: the sha256
of model.safetensors, which bench records and cached world-model latents carry, so a changed
checkpoint is never mistaken for the old one.

torch is imported only where weights are read or written: hashing a run (the bench's main process)
does not load it.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import yaml

from tfs_cli.atomic import atomic_path
from tfs_cli.workspace import CONFIG, METRICS, MODEL, STATE, TRAIN_WEIGHTS


def checkpoint_hash(folder: Path) -> str:
    """sha256 of a run's model.safetensors, as `sha256:<hex>` (read in 1 MiB blocks)."""
    digest = hashlib.sha256()
    with open(folder / MODEL, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return f"sha256:{digest.hexdigest()}"


def read_config(folder: Path) -> dict:
    return yaml.safe_load((Path(folder) / CONFIG).read_text())


def checkpoint_step(folder: Path) -> int | None:
    """The training step of a run folder's checkpoint (from its state.pt); None without one."""
    import torch

    state = Path(folder) / STATE
    return int(torch.load(state, weights_only=True)["step"]) if state.exists() else None


def load_weights(model, folder: Path, name: str = MODEL) -> None:
    """Load `folder`/`name` into the torch module `model`."""
    from safetensors.torch import load_file

    model.load_state_dict(load_file(str(Path(folder) / name)))


def save_weights(model, path: Path) -> None:
    from safetensors.torch import save_file

    with atomic_path(path) as tmp:
        save_file({k: v.detach().cpu().contiguous() for k, v in model.state_dict().items()}, str(tmp))


def load_wm(folder: Path):
    """The `TacForceWM` of a `tfs train wm` run folder, in eval mode."""
    from tfs_cli.nets.wm import TacForceWM

    config = read_config(folder)
    model = TacForceWM(config["wm"], config["condition"], config["state_dim"])
    load_weights(model, folder)
    return model.eval()


class Run:
    """A run folder being trained: saves and restores the model, the optimizer state and the step."""

    def __init__(self, folder: Path):
        self.folder = folder
        self.writer = True                  # False on data-parallel ranks other than 0
        self.tracker = None                 # tfs_cli.train.tracker's TensorBoard or W&B run, fed every record
        folder.mkdir(parents=True, exist_ok=True)

    @property
    def exists(self) -> bool:
        return (self.folder / MODEL).exists() and (self.folder / STATE).exists()

    def save(self, model, optimizer, scheduler, step: int, config: dict, ema=None) -> None:
        import torch

        if not self.writer:
            return
        with atomic_path(self.folder / CONFIG) as tmp:
            tmp.write_text(yaml.safe_dump(config, sort_keys=False))
        if ema is not None:
            save_weights(model, self.folder / TRAIN_WEIGHTS)
        save_weights(ema.module if ema is not None else model, self.folder / MODEL)
        extra = {"ema_count": ema.n_averaged} if ema is not None else {}
        with atomic_path(self.folder / STATE) as tmp:
            torch.save({"optimizer": optimizer.state_dict(), "scheduler": scheduler.state_dict(), "step": step,
                        **extra}, tmp)

    def load_state(self, model, optimizer, scheduler, ema=None) -> int:
        """Restore a checkpoint for training: raw weights, EMA, optimizer, scheduler; returns the step."""
        import torch

        state = torch.load(self.folder / STATE, weights_only=True)
        if ema is not None:
            load_weights(model, self.folder, TRAIN_WEIGHTS)
            load_weights(ema.module, self.folder)
            ema.n_averaged.copy_(state["ema_count"])
        else:
            load_weights(model, self.folder)
        optimizer.load_state_dict(state["optimizer"])
        scheduler.load_state_dict(state["scheduler"])
        return int(state["step"])

    def log(self, record: dict) -> None:
        if not self.writer:
            return
        with open(self.folder / METRICS, "a") as f:
            f.write(json.dumps(record) + "\n")
        if self.tracker is not None:
            self.tracker.log(record)

    def close_tracker(self) -> None:
        if self.tracker is not None:
            self.tracker.close()
            self.tracker = None

    def truncate_log(self, step: int) -> None:
        """Drop the metrics logged after `step` (a resumed run logs them again)."""
        path = self.folder / METRICS
        if not self.writer or not path.exists():
            return
        kept = [line for line in path.read_text().splitlines() if line and json.loads(line)["step"] <= step]
        with atomic_path(path) as tmp:
            tmp.write_text("".join(line + "\n" for line in kept))

    def clear_log(self) -> None:
        """Start metrics.jsonl afresh (a new run in a folder that held one)."""
        if self.writer and (self.folder / METRICS).exists():
            (self.folder / METRICS).unlink()
