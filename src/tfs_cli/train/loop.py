"""The one training loop: device choice, AdamW with warm-up and cosine decay, gradient clipping,
periodic validation, JSON-lines metrics, atomic checkpoints and bit-identical resume on CPU.

Data-parallel training runs under `torchrun` (any backend: nccl on GPUs, gloo on CPUs): each
rank draws its own batches, gradients are averaged over ranks with all_reduce after every
backward pass, so all ranks keep identical weights; only rank 0 writes the run folder.

A run folder holds config.yaml (everything needed to rebuild the model), model.safetensors,
state.pt (optimizer, scheduler and step; tensors only, loaded with weights_only=True) and
metrics.jsonl (one line per logged step). With an exponential moving average of the weights
(the policies), model.safetensors holds the EMA weights — what inference uses — and
train.safetensors the raw ones.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path

import torch
import yaml
from safetensors.torch import load_file, save_file

from tfs_cli.atomic import atomic_path


def rank_and_world() -> tuple[int, int]:
    """(rank, world size) of this process; (0, 1) outside torch.distributed."""
    import torch.distributed as dist

    if dist.is_available() and dist.is_initialized():
        return dist.get_rank(), dist.get_world_size()
    return 0, 1


def average_gradients(model: torch.nn.Module, world: int) -> None:
    import torch.distributed as dist

    for parameter in model.parameters():
        if parameter.grad is not None:
            dist.all_reduce(parameter.grad)
            parameter.grad /= world


def pick_device(name: str = "auto") -> torch.device:
    if name != "auto":
        return torch.device(name)
    if torch.cuda.is_available():
        return torch.device("cuda")
    if getattr(torch.backends, "mps", None) is not None and torch.backends.mps.is_available():
        return torch.device("mps")
    return torch.device("cpu")


def make_ema(model: torch.nn.Module, cap: float) -> torch.optim.swa_utils.AveragedModel:
    """EMA of the weights and buffers with Diffusion Policy's decay ramp min(cap, 1 − (1 + n)^−0.75)."""
    def average(averaged: torch.Tensor, current: torch.Tensor, count: torch.Tensor) -> torch.Tensor:
        decay = min(cap, 1.0 - (1.0 + float(count)) ** -0.75)
        return decay * averaged + (1.0 - decay) * current

    return torch.optim.swa_utils.AveragedModel(model, avg_fn=average, use_buffers=True)


def schedule(warmup: int, steps: int) -> Callable[[int], float]:
    """Linear warm-up to 1, then cosine decay to 0.05 at `steps`."""
    def factor(step: int) -> float:
        if step < warmup:
            return (step + 1) / warmup
        progress = min(1.0, (step - warmup) / max(1, steps - warmup))
        return 0.05 + 0.95 * 0.5 * (1 + math.cos(math.pi * progress))
    return factor


def _save_weights(model: torch.nn.Module, path: Path) -> None:
    with atomic_path(path) as tmp:
        save_file({k: v.detach().cpu().contiguous() for k, v in model.state_dict().items()}, str(tmp))


class Run:
    """A run folder: saves and restores the model, the optimizer state and the step."""

    def __init__(self, folder: Path):
        self.folder = folder
        self.writer = True                  # False on data-parallel ranks other than 0
        folder.mkdir(parents=True, exist_ok=True)

    @property
    def exists(self) -> bool:
        return (self.folder / "model.safetensors").exists() and (self.folder / "state.pt").exists()

    def save(self, model: torch.nn.Module, optimizer, scheduler, step: int, config: dict, ema=None) -> None:
        if not self.writer:
            return
        with atomic_path(self.folder / "config.yaml") as tmp:
            tmp.write_text(yaml.safe_dump(config, sort_keys=False))
        if ema is not None:
            _save_weights(model, self.folder / "train.safetensors")
        _save_weights(ema.module if ema is not None else model, self.folder / "model.safetensors")
        extra = {"ema_count": ema.n_averaged} if ema is not None else {}
        with atomic_path(self.folder / "state.pt") as tmp:
            torch.save({"optimizer": optimizer.state_dict(), "scheduler": scheduler.state_dict(), "step": step,
                        **extra}, tmp)

    def load_model(self, model: torch.nn.Module) -> None:
        model.load_state_dict(load_file(str(self.folder / "model.safetensors")))

    def load_state(self, model: torch.nn.Module, optimizer, scheduler, ema=None) -> int:
        """Restore a checkpoint for training: raw weights, EMA, optimizer, scheduler; returns the step."""
        state = torch.load(self.folder / "state.pt", weights_only=True)
        if ema is not None:
            model.load_state_dict(load_file(str(self.folder / "train.safetensors")))
            ema.module.load_state_dict(load_file(str(self.folder / "model.safetensors")))
            ema.n_averaged.copy_(state["ema_count"])
        else:
            self.load_model(model)
        optimizer.load_state_dict(state["optimizer"])
        scheduler.load_state_dict(state["scheduler"])
        return int(state["step"])

    def log(self, record: dict) -> None:
        if not self.writer:
            return
        with open(self.folder / "metrics.jsonl", "a") as f:
            f.write(json.dumps(record) + "\n")

    def truncate_log(self, step: int) -> None:
        """Drop the metrics logged after `step` (a resumed run logs them again)."""
        path = self.folder / "metrics.jsonl"
        if not self.writer or not path.exists():
            return
        kept = [line for line in path.read_text().splitlines() if line and json.loads(line)["step"] <= step]
        with atomic_path(path) as tmp:
            tmp.write_text("".join(line + "\n" for line in kept))

    def config(self) -> dict:
        return yaml.safe_load((self.folder / "config.yaml").read_text())


def train(model: torch.nn.Module, step_loss: Callable[[int], tuple[torch.Tensor, dict]],
          validate: Callable[[], dict], cfg: dict, run: Run, config: dict, resume: bool = False,
          device: torch.device | None = None, on_step: Callable[[int, dict], None] | None = None,
          ema: torch.optim.swa_utils.AveragedModel | None = None) -> int:
    """Optimise `step_loss(step)` for cfg["steps"] steps, updating `ema` after every step when
    given (`validate` should then read `ema.module`); returns the last step."""
    device = device or pick_device()
    rank, world = rank_and_world()
    run.writer = rank == 0
    model.to(device)
    if ema is not None:
        ema.to(device)
    optimizer = torch.optim.AdamW(model.parameters(), lr=cfg["lr"], weight_decay=cfg["weight_decay"])
    scheduler = torch.optim.lr_scheduler.LambdaLR(optimizer, schedule(cfg["warmup"], cfg["steps"]))
    start = 0
    if resume and run.exists:
        start = run.load_state(model, optimizer, scheduler, ema)
        run.truncate_log(start)
    elif (run.folder / "metrics.jsonl").exists() and run.writer:
        (run.folder / "metrics.jsonl").unlink()
    if start == 0:
        run.log({"step": 0, **{f"val_{k}": v for k, v in validate().items()}})
    model.train()
    autocast = torch.autocast("cuda", dtype=torch.bfloat16) if device.type == "cuda" else torch.autocast("cpu", enabled=False)
    for step in range(start, cfg["steps"]):
        with autocast:
            loss, parts = step_loss(step)
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        if world > 1:
            average_gradients(model, world)
        parts["grad_norm"] = float(torch.nn.utils.clip_grad_norm_(model.parameters(), cfg["clip"]))
        optimizer.step()
        scheduler.step()
        if ema is not None:
            ema.update_parameters(model)
        parts["lr"] = scheduler.get_last_lr()[0]
        done = step + 1
        if done % cfg["val_every"] == 0 or done == cfg["steps"]:
            parts.update({f"val_{k}": v for k, v in validate().items()})
            model.train()
            run.save(model, optimizer, scheduler, done, config, ema)
        if done % 10 == 0 or "val_mse" in parts:
            run.log({"step": done, **parts})
        if on_step is not None:
            on_step(done, parts)
    return cfg["steps"]
