"""The seconds each stage of the plan takes on this machine, from the rates measured there
(`tfs_cli.pipeline.calibration`), and the training steps those seconds are of."""

from __future__ import annotations

from pathlib import Path

from tfs_cli.methods.registry import get_method
from tfs_cli.sim.tasks.spec import load_task_spec
from tfs_cli.train.budget import expected_frames, policy_steps, training_tasks
from tfs_cli.vocabulary import WRENCH, is_expert


def training_s(rates: dict, steps: int, done: int, val_every: int, start_s: float) -> float:
    """Seconds for the steps left of a run: its process's start (`start_s`), the steps after the `done`
    ones and their validation passes, at the job's measured `rates` (step_s, validation_s)."""
    left = max(0, steps - done)
    return start_s + left * rates["step_s"] + (left // val_every + 1) * rates["validation_s"]


def bench_estimate_s(cfg: dict, rates: dict, cells: list[tuple[str, str]], trials_left: int,
                     workers: int | None = None) -> float:
    """Seconds for `trials_left` of the bench's trials (spread over its cells) on `workers` (default
    `pipeline.workers`):
    the expert runs its episode's frames, the other methods the setting's horizon, at the sim rate of
    the setting's expert episode, plus a chunk every `policy.execute` frames shared by a bench batch
    and, for methods that read a world model, its tokenizer on every frame."""
    frame_hz, execute, batch = cfg["sim"]["rates"]["frame_hz"], cfg["policy"]["execute"], cfg["bench"]["batch"]
    wm_rates = rates["train"].get(f"wm:{WRENCH}", {})
    total = 0.0
    for method, setting in cells:
        episode = rates["episode"][setting]
        frames = episode["frames"] if is_expert(method) else load_task_spec(setting)["horizon_s"] * frame_hz
        trial = frames * episode.get("sim_seconds", episode["seconds"]) / episode["frames"]
        model = rates["train"].get(method)
        if model is not None:
            trial += frames / execute * model["sample_s"] / batch
            if get_method(method).wm_condition:
                trial += frames * wm_rates.get("latents_s", 0.0)
        total += trial
    per_trial = total / max(1, len(cells))
    return trials_left * per_trial / (workers or cfg["pipeline"]["workers"])


def setting_steps(cfg: dict, rates: dict, store: Path) -> dict[str, int]:
    """The policy training steps of each setting (`tfs_cli.train.budget`): from the store's training frames once it
    exists, else from the frames the plan will collect."""
    pipe, policy_cfg = cfg["pipeline"], cfg["train_policy"]
    if policy_cfg["min_epochs"] == 0:
        return dict.fromkeys(pipe["settings"], policy_cfg["steps"])
    if store.exists():
        from tfs_cli.train.policy import planned_steps

        return {s: planned_steps(store, cfg, training_tasks(s)) for s in pipe["settings"]}
    return {s: policy_steps(policy_cfg, expected_frames(training_tasks(s), pipe, rates)) for s in pipe["settings"]}
