"""Closed-loop inference rate of the KineDex and RDP runtimes on one CPU core: `act()` per control step
(one environment), amortised over the executed chunk, and the latency of the steps that re-plan
(p50/p99) against those that do not. Weights are random (the cost does not depend on them).

    python benchmarks/performance/baseline_inference_kr.py [--preset cpu] [--steps 400] [--methods kinedex rdp]
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import torch  # noqa: E402

from tfs_cli.config import load_preset  # noqa: E402
from tfs_cli.methods.registry import get_method  # noqa: E402

WARMUP = 16      # control steps before timing starts


def unit_stats() -> dict:
    stats = {k: [0.0] * n for k, n in (("action_min", 7), ("state_mean", 17), ("wrench_mean", 6))}
    stats.update(action_max=[0.01] * 7, state_std=[1.0] * 17, wrench_std=[1.0] * 6)
    return stats


def observation(rng: np.random.Generator, side: int) -> dict[str, np.ndarray]:
    state = np.zeros((1, 17), np.float32)
    state[0, 3:9] = [1, 0, 0, 0, 1, 0]               # TCP rotation: identity
    return {"rgb": rng.integers(0, 256, (1, side, side, 3), dtype=np.uint8),
            "tactile": (0.1 * rng.standard_normal((1, 2, 35, 20, 3))).astype(np.float32),
            "wrench": rng.standard_normal((1, 4, 6)).astype(np.float32), "state": state}


def measure(method: str, preset: dict, steps: int) -> dict:
    spec = get_method(method)
    model = spec.build(preset, {"stats": unit_stats()})
    policy = spec.runtime(model, preset["policy"]["execute"])
    rng = np.random.default_rng(0)
    policy.reset(seeds=[0])
    side = preset["sim"]["camera"]["width"]
    plans, steps_only, total = [], [], 0.0
    for k in range(WARMUP + steps):
        policy.act(observation(rng, side))
        latency, replanned = policy.last_latency
        if k >= WARMUP:
            (plans if replanned else steps_only).append(latency)
            total += latency
    params = sum(p.numel() for p in model.parameters()) / 1e6
    return {"method": method, "params_m": params, "hz": steps / total, "mean_ms": 1e3 * total / steps,
            "replan_p50": 1e3 * np.percentile(plans, 50), "replan_p99": 1e3 * np.percentile(plans, 99),
            "step_p50": 1e3 * np.percentile(steps_only, 50), "step_p99": 1e3 * np.percentile(steps_only, 99)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="cpu")
    parser.add_argument("--steps", type=int, default=400)
    parser.add_argument("--methods", nargs="+", default=["kinedex", "rdp"])
    args = parser.parse_args()
    torch.set_num_threads(1)
    preset = load_preset(args.preset)
    print(f"preset {args.preset}: L {preset['policy']['horizon']}, n {preset['policy']['execute']}, 1 thread, "
          f"1 environment, {args.steps} control steps")
    for method in args.methods:
        r = measure(method, preset, args.steps)
        print(f"{r['method']:8s} {r['params_m']:.2f}M params: {r['hz']:.1f} Hz amortised ({r['mean_ms']:.2f} ms/step); "
              f"re-plan p50 {r['replan_p50']:.1f} ms p99 {r['replan_p99']:.1f} ms; "
              f"other steps p50 {r['step_p50']:.2f} ms p99 {r['step_p99']:.2f} ms")


if __name__ == "__main__":
    main()
