"""Closed-loop inference cost of the DP-family baselines (dp, dp_tf, foar) on one CPU core: the
runtime's act() on one environment's observations, step after step. Reports the act() rate
amortised over executed chunks (calls per second, re-planning included) and the latency of the
re-planning calls and of the others (p50/p99). Weights are random: the cost does not depend on them.

    python benchmarks/performance/baseline_inference_dp.py [--preset cpu] [--steps 400] [--methods dp dp_tf foar] [--set K=V]
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import torch  # noqa: E402

from tfs_cli.config import load_preset  # noqa: E402
from tfs_cli.methods.registry import get_method  # noqa: E402
from tfs_cli.nets.vision import make_vision_encoder  # noqa: E402
from tfs_cli.runtime.chunk import ChunkRuntime  # noqa: E402

WARMUP = 16        # calls left out of the statistics


def synthetic_stats() -> dict[str, list[float]]:
    return {"action_min": [-0.01] * 7, "action_max": [0.01] * 7, "state_mean": [0.0] * 17, "state_std": [1.0] * 17,
            "wrench_mean": [0.0] * 6, "wrench_std": [1.0] * 6}


def make_runtime(name: str, preset: dict, vision_weights: str | None) -> ChunkRuntime:
    meta, vision = {"stats": synthetic_stats()}, None
    if preset["policy"]["vision"]["name"] == "dinov2_small":
        vision = make_vision_encoder(preset["policy"]["vision"], vision_weights)
        meta.update(vision_key="features/vision/dinov2_small", vision_dim=vision.out_dim)
    method = get_method(name)
    runtime = method.runtime or ChunkRuntime
    return runtime(method.build(preset, meta), preset["policy"]["execute"], None, vision, "cpu")


def observation(rng: np.random.Generator, image: tuple[int, int]) -> dict[str, np.ndarray]:
    """One environment's frame: random image (H, W), tactile fields, wrench samples and state."""
    return {"rgb": rng.integers(0, 256, (1, *image, 3), dtype=np.uint8),
            "tactile": rng.normal(0, 0.2, (1, 2, 35, 20, 3)).astype(np.float32),
            "wrench": rng.normal(0, 1, (1, 4, 6)).astype(np.float32),
            "state": rng.normal(0, 1, (1, 17)).astype(np.float32)}


def measure(policy: ChunkRuntime, steps: int, image: tuple[int, int]) -> dict[str, float]:
    rng = np.random.default_rng(0)
    policy.reset(seeds=[0])
    latencies = []
    for _ in range(steps + WARMUP):
        policy.act(observation(rng, image))
        latencies.append(policy.last_latency)
    seconds = np.array([s for s, _ in latencies[WARMUP:]])
    replans = np.array([r for _, r in latencies[WARMUP:]])
    ms = 1000 * seconds
    return {"rate_hz": len(seconds) / seconds.sum(), "replan_p50": np.percentile(ms[replans], 50),
            "replan_p99": np.percentile(ms[replans], 99), "step_p50": np.percentile(ms[~replans], 50),
            "step_p99": np.percentile(ms[~replans], 99)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="cpu")
    parser.add_argument("--steps", type=int, default=400)
    parser.add_argument("--methods", nargs="+", default=["dp", "dp_tf", "foar"])
    parser.add_argument("--set", action="append", default=[], help="preset override dotted.key=value")
    parser.add_argument("--vision-weights", default=None, help="DINOv2-small weights when the preset uses it")
    args = parser.parse_args()
    torch.set_num_threads(1)
    preset = load_preset(args.preset, args.set)
    policy_cfg, camera = preset["policy"], preset["sim"]["camera"]
    print(f"preset {args.preset}: vision {policy_cfg['vision']['name']}, L {policy_cfg['horizon']}, "
          f"n {policy_cfg['execute']}, DDIM {preset['baselines']['dp']['inference_steps']} steps, 1 thread")
    for name in args.methods:
        policy = make_runtime(name, preset, args.vision_weights)
        params = sum(p.numel() for p in policy.model.parameters()) / 1e6
        r = measure(policy, args.steps, (camera["height"], camera["width"]))
        print(f"{name:6s} {params:5.2f}M  act {r['rate_hz']:6.1f} Hz amortised | re-plan p50 {r['replan_p50']:6.1f} ms "
              f"p99 {r['replan_p99']:6.1f} ms | other steps p50 {r['step_p50']:5.2f} ms p99 {r['step_p99']:5.2f} ms")


if __name__ == "__main__":
    main()
