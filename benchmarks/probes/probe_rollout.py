"""Shared by the task probes: run `tfs bench`'s rollout of a checkpoint on the preset's
evaluation seeds, in the bench's blocks of `bench.batch` trials (a policy's floats shift with
the batch size, so other blocks can end a contact-rich trial differently), and call
`measure(row)` after every simulated frame of every trial, where the row's `task` gives the
simulator's privileged state. The outcomes are then the bench's records."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import torch  # noqa: E402

from tfs_cli.bench import rollout  # noqa: E402
from tfs_cli.bench.records import Outcome  # noqa: E402
from tfs_cli.config import load_preset  # noqa: E402
from tfs_cli.methods.load import load_policy  # noqa: E402
from tfs_cli.sim.tasks.spec import load_task_spec  # noqa: E402


def probe_rollout(policy: Path, setting: str, trials: int, preset: str, measure: Callable) -> list[Outcome]:
    """The outcomes of `trials` bench trials (seeds seed_base + k), sorted by seed."""
    cfg = load_preset(preset)
    torch.set_num_threads(1)                     # as a bench worker: thread counts change float reductions too
    step = rollout.Row.step

    def probed_step(row, action, policy_done):
        ended = step(row, action, policy_done)
        measure(row)
        return ended

    rollout.Row.step = probed_step
    outcomes: list[Outcome] = []
    base, block = cfg["bench"]["seed_base"], cfg["bench"]["batch"]
    loaded, spec = load_policy(policy), load_task_spec(setting)
    cameras = rollout.CameraPool(cfg["sim"]["camera"]["width"], cfg["sim"]["camera"]["height"])
    try:
        for first in range(0, trials, block):
            rollout.run_trials(loaded, spec, cfg["sim"], [(k, base + k) for k in range(first, min(first + block, trials))],
                               outcomes.append, cameras=cameras)
    finally:
        rollout.Row.step = step
    return sorted(outcomes, key=lambda o: o.result.seed)
