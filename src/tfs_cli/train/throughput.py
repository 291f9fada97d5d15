"""What one training step costs, measured on synthetic batches: the pipeline's calibration and
benchmarks/performance/train_throughput.py both time the steps built here.

A step is what the trainer does (forward, backward, gradient clipping, AdamW) on a batch shaped as
the method's input contract (`tfs_cli.inputs`) at the preset's batch size, with fresh weights; the
time does not depend on the values. `validation` is one validation pass of the trainer (the policies
sample `val_batches` chunks and take the loss; the world model forecasts `val_batches` windows)."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import torch

from tfs_cli.inputs import ACTION_DIM, POSE_CHANNELS, POSE_OBJECTS, InputSpec
from tfs_cli.methods.registry import build_policy, get_method
from tfs_cli.nets.wm import TacForceWM
from tfs_cli.vocabulary import STREAMED_CONDITIONS

STATE_DIM = 17
DINOV2_DIM = 384
FROZEN_VISION = ("dinov2_small", "spatial_ae")      # encoders whose features policies read from the store


def fake_stats() -> dict[str, list[float]]:
    """Normaliser statistics of the right widths (actions in ±1 cm, unit state and wrench)."""
    stats = {k: [0.0] * n for k, n in (("action_min", ACTION_DIM), ("state_mean", STATE_DIM), ("wrench_mean", 6))}
    stats.update(action_max=[0.01] * ACTION_DIM, state_std=[1.0] * STATE_DIM, wrench_std=[1.0] * 6)
    return stats


def fake_meta(preset: dict, method: str) -> dict:
    """The run meta a method's builder reads, with the preset's latent and vision widths."""
    meta: dict = {"stats": fake_stats()}
    if get_method(method).wm_condition:
        meta.update(latents="features/wm/synthetic", latent_dim=preset["wm"]["dim"],
                    wm_horizon=preset["wm"]["horizon"])
    vision = preset["policy"]["vision"]
    if vision["name"] in FROZEN_VISION:
        meta.update(vision_key=f"features/vision/{vision['name']}", vision_dim=frozen_width(vision))
    return meta


def frozen_width(vision: dict) -> int:
    """The width of a frozen encoder's cached features: DINOv2's [CLS], or the in-domain encoder's keypoints."""
    return DINOV2_DIM if vision["name"] == "dinov2_small" else 2 * vision["keypoints"]


def _normal(rng: np.random.Generator, shape: tuple, std: float = 1.0) -> torch.Tensor:
    return torch.from_numpy(rng.normal(0, std, shape).astype(np.float32))


def policy_batch(spec: InputSpec, preset: dict, size: int, rng: np.random.Generator) -> dict[str, torch.Tensor]:
    """A training batch of `size` samples shaped as `spec` asks."""
    side, latent = preset["sim"]["camera"]["width"], preset["wm"]["dim"]
    shapes = {"state": (spec.state, STATE_DIM), "tactile": (spec.tactile, 2, 35, 20, 3),
              "wrench": (4 * spec.wrench, 6), "z": (spec.horizon, latent),
              "zhat": (spec.horizon, latent) if spec.latents else (0,), "action": (spec.actions, ACTION_DIM),
              "future_wrench": (4 * spec.future_wrench, 6)}
    batch = {k: _normal(rng, (size, *s), 0.01 if k == "action" else 1.0) for k, s in shapes.items() if s[0] > 0}
    if spec.rgb:
        batch["rgb"] = torch.from_numpy(rng.integers(0, 255, (size, spec.rgb, side, side, 3), dtype=np.uint8))
    if spec.vision:
        batch["vision"] = _normal(rng, (size, spec.vision_frames, frozen_width(preset["policy"]["vision"])))
    if spec.poses:
        batch["pose_targets"] = _normal(rng, (size, POSE_CHANNELS * POSE_OBJECTS))
        batch["pose_present"] = torch.ones(size, POSE_CHANNELS * POSE_OBJECTS)
    return batch


@dataclass
class SyntheticRun:
    """A model with one fixed synthetic batch: `loss()` is the step's loss, `validation()` one validation pass."""

    model: torch.nn.Module
    loss: Callable[[], tuple[torch.Tensor, dict]]
    validation: Callable[[], None]
    batch: int


def wm_run(preset: dict, condition: str, shared: bool = False) -> SyntheticRun:
    """A world model's step; `shared`: on a frozen tokenizer's cached latents (`tfs train wm --tokenizer`)."""
    wm, cfg = preset["wm"], preset["train_wm"]
    rng, length, size = np.random.default_rng(0), wm["horizon"] + wm["offset"], cfg["batch"]
    model = TacForceWM(wm, condition, STATE_DIM)
    batch = {"wrench": _normal(rng, (size, 4 * length, 6)), "state": _normal(rng, (size, length, STATE_DIM))}
    if shared:
        model.freeze_tokenizer(model.tokenizer)
        batch["z"] = _normal(rng, (size, length, wm["dim"]))
    else:
        batch["tactile"] = _normal(rng, (size, length, 2, 35, 20, 3), 0.05)
    if condition == "rgb":
        side = preset["sim"]["camera"]["width"]
        batch["rgb"] = torch.from_numpy(rng.integers(0, 255, (size, length, side, side, 3), dtype=np.uint8))

    def validation() -> None:
        with torch.no_grad():
            for _ in range(cfg["val_batches"]):
                model(batch)

    return SyntheticRun(model, lambda: model.loss(batch, cfg["lambda_dyn"], cfg["lambda_sig"], cfg["slices"],
                                                  torch.Generator().manual_seed(0)), validation, size)


def policy_run(preset: dict, method: str) -> SyntheticRun:
    model = build_policy(method, preset, fake_meta(preset, method))
    cfg = preset["train_policy"]
    size = cfg["batch"]
    batch = policy_batch(model.spec, preset, size, np.random.default_rng(0))

    def validation() -> None:
        with torch.no_grad():
            for _ in range(cfg["val_batches"]):
                model.sample(batch)
                model.loss(batch)

    return SyntheticRun(model, lambda: model.training_loss(batch, torch.Generator().manual_seed(0)), validation, size)


def synthetic_run(preset: dict, job: str) -> SyntheticRun:
    """`job`: a method name, or `wm:<condition>` for the world model (`wm:<condition>:shared` on a frozen
    tokenizer's latents)."""
    if not job.startswith("wm:"):
        return policy_run(preset, job)
    _, condition, *shared = job.split(":")
    return wm_run(preset, condition, bool(shared))


def step_function(run: SyntheticRun) -> Callable[[], None]:
    optimizer = torch.optim.AdamW(run.model.parameters(), lr=1e-4)

    def step() -> None:
        run.model.train()
        loss, _ = run.loss()
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(run.model.parameters(), 1.0)
        optimizer.step()

    return step


def median_seconds(function: Callable[[], None], repeats: int, warmup: int = 1) -> float:
    """Median wall seconds of `function()` over `repeats` calls after `warmup` untimed ones."""
    for _ in range(warmup):
        function()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def measure(preset: dict, job: str, steps: int = 3, warmup: int = 1) -> dict[str, float]:
    """{"step_s", "validation_s"} of `job` at `preset` on this thread: the median of `steps` steps after
    `warmup` (the first steps are slower while the allocator and oneDNN's kernels warm up)."""
    torch.manual_seed(0)
    run = synthetic_run(preset, job)
    step_s = median_seconds(step_function(run), steps, warmup)
    run.model.eval()
    return {"step_s": step_s, "validation_s": median_seconds(run.validation, 1, warmup=0)}


def measure_job(preset: dict, job: str, steps: int = 3, warmup: int = 1) -> dict[str, float]:
    """`measure` plus what the rest of the pipeline spends on the model: a policy's `sample_s` (one chunk
    for a bench batch of `bench.batch` rows, its re-planning), a world model's `latents_s` (its latents
    of one store frame: the tokenizer's, and `forecast_s`, the chunk forecast made at the frame, of the wrench
    and none models, which write both after training)."""
    rates = measure(preset, job, steps, warmup)
    if job.startswith("wm:"):
        condition = job.split(":")[1]
        model = TacForceWM(preset["wm"], condition if condition == "wrench" else "none", STATE_DIM).eval()
        rng = np.random.default_rng(0)
        frames = _normal(rng, (256, 2, 35, 20, 3), 0.05)
        with torch.no_grad():
            rates["latents_s"] = median_seconds(lambda: model.tokenizer(frames), 2) / len(frames)
            if condition in STREAMED_CONDITIONS:
                chunk = _normal(rng, (256, model.horizon, preset["wm"]["dim"]), 1.0)
                wrench = _normal(rng, (256, 4 * model.horizon, 6), 1.0)
                rates["forecast_s"] = median_seconds(lambda: model.chunk_forecast(chunk, wrench), 2) / len(chunk)
        return rates
    run = policy_run({**preset, "train_policy": {**preset["train_policy"], "batch": preset["bench"]["batch"]}}, job)
    run.model.eval()
    batch = policy_batch(run.model.spec, preset, run.batch, np.random.default_rng(1))
    with torch.no_grad():
        rates["sample_s"] = median_seconds(lambda: run.model.sample(batch), 2)
    return rates
