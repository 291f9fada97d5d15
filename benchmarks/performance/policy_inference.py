"""Closed-loop policy inference on one CPU core: `act()` per control step, everything included
(world-model tokenizer and predictor on the newest frame, vision encoder, proprio MLP, fusion,
the flow or diffusion sampler every n steps), amortised over the executed chunk.

    python benchmarks/performance/policy_inference.py [--preset cpu] [--methods tacforesight,dp,...] [--steps 400]
        [--device cpu] [--json out.json]

Weights are freshly initialised (speed does not depend on them); the paper preset's frozen
DINOv2-small is built with random weights too. Prints the control rate (Hz, amortised) and
per-call latency percentiles of the re-planning and the in-between steps.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import torch

from tfs_cli.atomic import write_json
from tfs_cli.config import load_preset
from tfs_cli.methods.registry import get_method
from tfs_cli.runtime.chunk import ChunkRuntime
from tfs_cli.train.throughput import fake_meta


def build_runtime(preset: dict, method: str, device: str):
    """A runtime of `method` at `preset` sizes with fresh weights (and a fresh world model)."""
    from tfs_cli.nets.wm import StreamingWM, TacForceWM

    spec = get_method(method)
    meta = fake_meta(preset, method)
    wm = None
    if spec.wm_condition:
        wm = StreamingWM(TacForceWM(preset["wm"], spec.wm_condition).to(device))
    vision = None
    if preset["policy"]["vision"]["name"] == "dinov2_small":
        from tfs_cli.nets.vision import VisionEncoder, dinov2_small

        cfg = preset["policy"]["vision"]
        vision = VisionEncoder("dinov2_small", dinov2_small(), 384, image_size=cfg["image_size"]).to(device).eval()
    policy = spec.build(preset, meta).to(device)
    runtime = spec.runtime or ChunkRuntime
    return runtime(policy, preset["policy"]["execute"], wm, vision, device)


def observation(preset: dict, rng: np.random.Generator) -> dict[str, np.ndarray]:
    side = preset["sim"]["camera"]["width"]
    state = np.zeros((1, 17), np.float32)
    state[0, 3], state[0, 7] = 1.0, 1.0                      # an identity rotation in 6D
    return {"rgb": rng.integers(0, 255, (1, side, side, 3), dtype=np.uint8),
            "tactile": rng.normal(0, 0.05, (1, 2, 35, 20, 3)).astype(np.float32),
            "wrench": rng.normal(0, 1, (1, 4, 6)).astype(np.float32), "state": state}


def measure(preset: dict, method: str, steps: int, device: str) -> dict:
    policy = build_runtime(preset, method, device)
    policy.reset(seeds=[0])
    rng = np.random.default_rng(0)
    frames = [observation(preset, rng) for _ in range(16)]
    replan, other = [], []
    for k in range(steps + 2 * policy.execute):
        policy.act(frames[k % len(frames)])
        seconds, planned = policy.last_latency
        if k >= 2 * policy.execute:                         # warm-up: two chunks
            (replan if planned else other).append(seconds * 1e3)
    total = np.sum(replan) + np.sum(other)
    pct = lambda xs: {f"p{q}": float(np.percentile(xs, q)) for q in (50, 90, 99)}   # noqa: E731
    return {"method": method, "rate_hz": 1e3 * (len(replan) + len(other)) / total,
            "mean_ms": total / (len(replan) + len(other)), "replan_ms": pct(replan), "step_ms": pct(other),
            "parameters_m": sum(p.numel() for p in policy.model.parameters()) / 1e6}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="cpu")
    parser.add_argument("--methods", default="tacforesight")
    parser.add_argument("--steps", type=int, default=400)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    preset = load_preset(args.preset)
    rows = []
    for method in args.methods.split(","):
        start = time.perf_counter()
        row = measure(preset, method, args.steps, args.device)
        rows.append(row)
        print(f"{method:22s} {row['rate_hz']:7.1f} Hz  mean {row['mean_ms']:6.2f} ms  re-plan p50 "
              f"{row['replan_ms']['p50']:6.1f} p99 {row['replan_ms']['p99']:6.1f} ms  other steps p50 "
              f"{row['step_ms']['p50']:5.2f} ms  ({row['parameters_m']:.1f}M params, {time.perf_counter() - start:.0f} s)",
              flush=True)
    if args.json:
        write_json(args.json, {"preset": args.preset, "device": args.device, "threads": args.threads, "rows": rows})


if __name__ == "__main__":
    main()
