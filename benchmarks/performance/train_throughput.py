"""Training-step throughput per method and for the world model, beside a reference matmul.

    python benchmarks/performance/train_throughput.py [--preset cpu] [--methods wm,tacforesight,dp,...]
        [--steps 12] [--threads 1] [--top 6] [--set key=value ...] [--json out.json]

One step is what the trainer does: forward, backward, gradient clipping, AdamW. Batches are
synthetic (the method's input contract at the preset's batch size; step time does not depend on
the values) and weights fresh. For each method: parameters, ms/step (median over `--steps` after
two warm-up steps), GFLOP per step (torch.utils.flop_counter.FlopCounterMode, forward and backward),
achieved GFLOP/s, the step's cost in units of the reference (a 2048 x 2048 float32 matmul on the
same threads, timed before and after the methods: the median of both), and the profile's top
operators by self CPU time.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import numpy as np
import torch
from policy_inference import fake_stats
from torch.utils.flop_counter import FlopCounterMode

from tfs_cli.config import load_preset
from tfs_cli.inputs import ACTION_DIM
from tfs_cli.methods.registry import get_method
from tfs_cli.nets.wm import TacForceWM

METHODS = ["wm", "tacforesight", "dp", "dp_tf", "kinedex", "foar", "rdp"]
MATMUL_SIDE = 2048


def reference_matmul(repeats: int = 15) -> tuple[float, float]:
    """(median ms, GFLOP/s) of a MATMUL_SIDE² float32 matmul."""
    a, b = torch.randn(MATMUL_SIDE, MATMUL_SIDE), torch.randn(MATMUL_SIDE, MATMUL_SIDE)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        a @ b
        times.append(time.perf_counter() - start)
    seconds = statistics.median(times[2:])
    return 1e3 * seconds, 2 * MATMUL_SIDE**3 / seconds / 1e9


def policy_batch(spec, preset: dict, size: int, rng: np.random.Generator) -> dict[str, torch.Tensor]:
    """A training batch of `size` samples shaped as `spec` asks (`tfs_cli.inputs`)."""
    side, latent = preset["sim"]["camera"]["width"], preset["wm"]["dim"]
    shapes = {"state": (spec.state, 17), "tactile": (spec.tactile, 2, 35, 20, 3), "wrench": (4 * spec.wrench, 6),
              "z": (spec.horizon, latent), "zhat": (spec.horizon, latent) if spec.latents else (0,),
              "action": (spec.actions, ACTION_DIM), "future_wrench": (4 * spec.future_wrench, 6)}
    batch = {k: torch.from_numpy(rng.normal(0, 0.01 if k == "action" else 1, (size, *s)).astype(np.float32))
             for k, s in shapes.items() if s[0] > 0}
    if spec.rgb:
        batch["rgb"] = torch.from_numpy(rng.integers(0, 255, (size, spec.rgb, side, side, 3), dtype=np.uint8))
    if spec.vision:
        batch["vision"] = torch.from_numpy(rng.normal(0, 1, (size, spec.vision_frames, 384)).astype(np.float32))
    return batch


def build(preset: dict, method: str) -> tuple[torch.nn.Module, callable, int]:
    """(model, loss of one synthetic batch, batch size) for `method` at `preset`."""
    rng = np.random.default_rng(0)
    if method == "wm":
        wm, cfg = preset["wm"], preset["train_wm"]
        length, size = wm["horizon"] + wm["offset"], cfg["batch"]
        model = TacForceWM(wm, "wrench")
        batch = {"tactile": torch.from_numpy(rng.normal(0, 0.05, (size, length, 2, 35, 20, 3)).astype(np.float32)),
                 "wrench": torch.from_numpy(rng.normal(0, 1, (size, 4 * length, 6)).astype(np.float32)),
                 "state": torch.from_numpy(rng.normal(0, 1, (size, length, 17)).astype(np.float32))}
        return model, lambda: model.loss(batch, cfg["lambda_dyn"], cfg["lambda_sig"], cfg["slices"],
                                         torch.Generator().manual_seed(0)), size
    spec = get_method(method)
    meta = {"stats": fake_stats()}
    if spec.wm_condition:
        meta.update(latents="features/wm/bench", latent_dim=preset["wm"]["dim"], wm_horizon=preset["wm"]["horizon"])
    if preset["policy"]["vision"]["name"] == "dinov2_small":
        meta.update(vision_key="features/vision/dinov2_small", vision_dim=384)
    model, size = spec.build(preset, meta), preset["train_policy"]["batch"]
    batch = policy_batch(model.spec, preset, size, rng)
    return model, lambda: model.loss(batch, torch.Generator().manual_seed(0)), size


def measure(preset: dict, method: str, steps: int, top: int) -> dict:
    torch.manual_seed(0)
    model, loss_fn, size = build(preset, method)
    model.train()
    optimizer = torch.optim.AdamW(model.parameters(), lr=1e-4)

    def step() -> None:
        loss, _ = loss_fn()
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
        optimizer.step()

    times = []
    for _ in range(steps + 2):
        start = time.perf_counter()
        step()
        times.append(time.perf_counter() - start)
    counter = FlopCounterMode(display=False)
    with counter:
        loss, _ = loss_fn()
        loss.backward()
    with torch.profiler.profile(activities=[torch.profiler.ProfilerActivity.CPU]) as profile:
        for _ in range(3):
            step()
    events = sorted(profile.key_averages(), key=lambda e: e.self_cpu_time_total, reverse=True)
    total = sum(e.self_cpu_time_total for e in events)
    seconds = statistics.median(times[2:])
    return {"method": method, "batch": size, "parameters_m": sum(p.numel() for p in model.parameters()) / 1e6,
            "ms_per_step": 1e3 * seconds, "gflop_per_step": counter.get_total_flops() / 1e9,
            "gflops": counter.get_total_flops() / 1e9 / seconds,
            "top": [{"op": e.key, "share": e.self_cpu_time_total / total} for e in events[:top]]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="cpu")
    parser.add_argument("--methods", default=",".join(METHODS))
    parser.add_argument("--steps", type=int, default=12)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--top", type=int, default=6)
    parser.add_argument("--set", action="append", default=[], help="a preset override, as `tfs train --set`")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    preset = load_preset(args.preset, args.set)
    before = reference_matmul()
    rows = [measure(preset, method, args.steps, args.top) for method in args.methods.split(",")]
    after = reference_matmul()
    matmul_ms = statistics.median([before[0], after[0]])
    print(f"preset {args.preset}{''.join(' --set ' + o for o in args.set)}, {args.threads} thread(s); reference {MATMUL_SIDE}² matmul {matmul_ms:.1f} ms "
          f"({2 * MATMUL_SIDE**3 / matmul_ms / 1e6:.0f} GFLOP/s; before {before[0]:.1f}, after {after[0]:.1f} ms)")
    print(f"{'method':14s} {'batch':>5s} {'params':>7s} {'ms/step':>8s} {'GFLOP':>6s} {'GFLOP/s':>7s} {'÷ matmul':>8s}  top ops (self CPU)")
    for row in rows:
        row["matmul_units"] = row["ms_per_step"] / matmul_ms
        ops = ", ".join(f"{t['op'].removeprefix('aten::')} {100 * t['share']:.0f}%" for t in row["top"])
        print(f"{row['method']:14s} {row['batch']:5d} {row['parameters_m']:6.2f}M {row['ms_per_step']:8.0f} "
              f"{row['gflop_per_step']:6.1f} {row['gflops']:7.1f} {row['matmul_units']:8.2f}  {ops}")
    policies = [r["matmul_units"] for r in rows if r["method"] != "wm"]
    print(f"sum over the {len(policies)} policies of ms/step ÷ matmul ms: {sum(policies):.2f}")
    if args.json:
        args.json.write_text(json.dumps({"preset": args.preset, "set": args.set, "threads": args.threads, "matmul_ms": matmul_ms,
                                         "rows": rows}, indent=2))


if __name__ == "__main__":
    main()
