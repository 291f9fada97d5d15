"""The Gymnasium env's per-step overhead over the bench's own loop (docs/performance.md).

The same setting, seed and actions run as one `tfs bench` trial (`run_trials`, a policy that
replays the actions and ends the row after `--frames`) and as one episode of
`gymnasium.make("tfs/<Setting>-v0")` (its wrappers included); each is timed per step without its
setup (building the cell, the task's lead-in). Runs alternate, `--repeats` of each, without and
with the wrist image; the figure is the ratio of the medians.

    python benchmarks/performance/env_overhead.py [--setting swiping] [--frames 300] [--repeats 7] [--preset cpu]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ["OMP_NUM_THREADS"] = "1"             # as bench workers run

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

from tfs_cli.bench.rollout import CameraPool, run_trials  # noqa: E402
from tfs_cli.config import load_preset  # noqa: E402
from tfs_cli.envs import ENV_IDS  # noqa: E402
from tfs_cli.sim.tasks.spec import load_task_spec  # noqa: E402

SEED = 100000


class Replay:
    """Replays fixed actions (T, 7) on one row and declares it done after the last."""

    def __init__(self, actions: np.ndarray, needs_rgb: bool):
        self.actions, self.needs_rgb = actions, needs_rgb
        self.last_latency = (0.0, False)

    def reset(self, seeds):
        self.steps, self.done = 0, np.zeros(1, bool)

    def act(self, observation):
        action = self.actions[self.steps][None]
        self.steps += 1
        self.done[0] = self.steps >= len(self.actions)
        return action


def bench_step(spec: dict, sim_cfg: dict, actions: np.ndarray, rgb: bool, cameras: CameraPool | None) -> float:
    """Seconds per frame of one bench trial, its setup left out."""
    found = []
    start = time.perf_counter()
    run_trials(Replay(actions, rgb), spec, sim_cfg, [(0, SEED)], found.append, cameras)
    (outcome,) = found
    assert outcome.frames == len(actions), outcome.result.failure
    return (time.perf_counter() - start - outcome.setup_s) / outcome.frames


def env_step(env: gym.Env, actions: np.ndarray) -> float:
    """Seconds per step of one env episode, its reset left out."""
    env.reset(seed=SEED)
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        assert not (terminated or truncated)
    return (time.perf_counter() - start) / len(actions)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--setting", default="swiping")
    parser.add_argument("--frames", type=int, default=300)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--preset", default="cpu")
    args = parser.parse_args()
    sim_cfg, spec = load_preset(args.preset)["sim"], load_task_spec(args.setting)
    rng = np.random.default_rng(0)
    actions = np.zeros((args.frames, 7), np.float32)
    actions[:, :6] = rng.normal(0, [4e-3] * 3 + [2e-2] * 3, (args.frames, 6))    # a drift and a turn, no success
    for rgb in (False, True):
        camera = sim_cfg["camera"]
        cameras = CameraPool(camera["width"], camera["height"]) if rgb else None
        env = gym.make(ENV_IDS[args.setting], preset=args.preset, rgb=rgb)
        bench, envs = [], []
        for _ in range(args.repeats):
            bench.append(bench_step(spec, sim_cfg, actions, rgb, cameras))
            envs.append(env_step(env, actions))
        env.close()
        b, e = statistics.median(bench), statistics.median(envs)
        print(f"{args.setting}, rgb {'on ' if rgb else 'off'}: bench {1000 * b:.3f} ms/step, env {1000 * e:.3f} "
              f"ms/step, overhead {100 * (e / b - 1):+.1f}% (median of {args.repeats}, {args.frames} frames each)")


if __name__ == "__main__":
    main()
