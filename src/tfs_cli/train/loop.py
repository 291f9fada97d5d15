"""The one training loop: device choice, AdamW with warm-up and cosine decay, gradient clipping,
periodic validation, JSON-lines metrics, atomic checkpoints and bit-identical resume on CPU.

Data-parallel training runs under `torchrun` (any backend: nccl on GPUs, gloo on CPUs): each
rank draws its own batches, gradients are averaged over ranks with all_reduce after every
backward pass, so all ranks keep identical weights; only rank 0 writes the run folder
(`tfs_cli.checkpoints.Run`). With an exponential moving average of the weights (the policies),
model.safetensors holds the EMA weights — what inference uses — and train.safetensors the raw ones.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import torch

from tfs_cli.checkpoints import Run
from tfs_cli.train.tracker import open_tracker


def rank_and_world() -> tuple[int, int]:
    """(rank, world size) of this process; (0, 1) outside torch.distributed."""
    import torch.distributed as dist

    if dist.is_available() and dist.is_initialized():
        return dist.get_rank(), dist.get_world_size()
    return 0, 1


def rank_zero_first(write):
    """Run `write` (which may write into the store) on rank 0 while the other data-parallel ranks
    wait, then on them (it finds the work done); returns its result."""
    rank, world = rank_and_world()
    if world == 1:
        return write()
    import torch.distributed as dist

    result = write() if rank == 0 else None
    dist.barrier()
    return result if rank == 0 else write()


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
    else:
        run.clear_log()
    run.tracker = open_tracker(cfg["log"], run.folder, config, start) if run.writer else None
    try:
        if start == 0:
            run.log({"step": 0, **{f"val_{k}": v for k, v in validate().items()}})
        _steps(model, step_loss, validate, cfg, run, config, world, optimizer, scheduler, range(start, cfg["steps"]),
               on_step, ema)
    finally:
        run.close_tracker()
    return cfg["steps"]


def _steps(model, step_loss, validate, cfg: dict, run: Run, config: dict, world: int, optimizer, scheduler,
           steps: range, on_step, ema) -> None:
    """`train`'s optimisation steps `steps`: validate, checkpoint and log as its docstring says."""
    device = next(model.parameters()).device
    model.train()
    autocast = torch.autocast("cuda", dtype=torch.bfloat16) if device.type == "cuda" else torch.autocast("cpu", enabled=False)
    for step in steps:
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
        validated = done % cfg["val_every"] == 0 or done == cfg["steps"]
        if validated:
            parts.update({f"val_{k}": v for k, v in validate().items()})
            model.train()
            run.save(model, optimizer, scheduler, done, config, ema)
        if done % 10 == 0 or validated:            # every checkpoint's step is logged: the pipeline reads the last
            run.log({"step": done, **parts})
        if on_step is not None:
            on_step(done, parts)
