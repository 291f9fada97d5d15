"""Throughput of `tfs bench`: trials/s and the per-trial cost split (setup, simulation, inference).

Runs `--trials` trials of every task setting through the bench path (lockstep batches, worker
processes) for: the scripted experts (they stop at success), a zero-action policy without and
with the wrist camera (it holds still, so every trial runs to the task's horizon: the cost of
a failing policy), and, with `--policy FOLDER`, a trained checkpoint through the runtime.
Reports trials/s, the worker CPU time per trial, the split, and the time the 960 trials of
Table I (6 methods x 8 settings x 20) would take at each rate.

    python benchmarks/performance/bench_throughput.py [--trials 2] [--workers 1,2] [--tasks all] [--batch 10]
                                          [--policy runs/policy/tacforesight/wiping]
"""

from __future__ import annotations

import argparse
import os
import resource
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

from tfs_cli.atomic import write_json
from tfs_cli.bench.plan import BenchPlan  # noqa: E402
from tfs_cli.bench.run import run_bench  # noqa: E402
from tfs_cli.config import load_preset  # noqa: E402
from tfs_cli.sim.tasks.spec import load_task_spec  # noqa: E402
from tfs_cli.trials import read_records  # noqa: E402
from tfs_cli.vocabulary import SETTINGS  # noqa: E402
from tfs_cli.workspace import MODEL, TRIALS, Workspace  # noqa: E402

TABLE_I = 960


class ZeroPolicy:
    """Holds the TCP where it is (zero delta, gripper closed on the tool)."""

    def __init__(self, needs_rgb: bool):
        self.needs_rgb = needs_rgb
        self.last_latency = (0.0, False)

    def reset(self, seeds):
        self.rows = len(seeds)

    def act(self, observation):
        return np.zeros((self.rows, 7), np.float32)


def load(method: str, folder: Path, device: str, frame_hz: int):
    """The plan's loader: `zero`, `zero_rgb`, or the expert / a checkpoint as `tfs bench` loads them."""
    if method in ("zero", "zero_rgb"):
        return ZeroPolicy(method == "zero_rgb")
    from tfs_cli.bench.jobs import load_method

    return load_method(method, folder, device, frame_hz)


def children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def measure(mode: str, settings: list[str], trials: int, workers: int, preset: str, runs: Path,
            batch: int | None) -> dict:
    config = load_preset(preset)
    with tempfile.TemporaryDirectory() as tmp:
        if mode in ("zero", "zero_rgb"):                 # stand-in checkpoints for the check
            runs = Path(tmp) / "runs"
            for setting in settings:
                folder = Workspace(runs=runs).policy_run(mode, setting)
                folder.mkdir(parents=True)
                (folder / MODEL).write_bytes(b"zero")
        plan = BenchPlan(cells=[(mode, s) for s in settings], specs={s: load_task_spec(s) for s in settings},
                         preset_name=preset, preset=config, out=Path(tmp) / "r", runs=runs, trials=trials,
                         batch=batch or config["bench"]["batch"], workers=workers, loader=load)
        cpu, start = children_cpu(), time.perf_counter()
        stats = run_bench(plan)
        wall, cpu = time.perf_counter() - start, children_cpu() - cpu
        records = read_records(plan.out / TRIALS)[0]
    n = len(records)
    split = {k: v / n for k, v in stats.cost.items()}
    return {"mode": mode, "workers": workers, "batch": plan.batch, "trials": n, "wall_s": wall, "trials_per_s": n / wall,
            "cpu_s_per_trial": cpu / n, "frames_per_trial": float(np.mean([r.episode_frames for r in records])),
            "mean_score": float(np.mean([r.score for r in records])), **split,
            "table_i_min": TABLE_I / (n / wall) / 60}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=2, help="trials per setting")
    parser.add_argument("--workers", default="1,2")
    parser.add_argument("--tasks", default=",".join(SETTINGS))
    parser.add_argument("--modes", default="expert,zero,zero_rgb")
    parser.add_argument("--policy", type=Path, help="a checkpoint folder runs/policy/<method>/<setting>")
    parser.add_argument("--preset", default="cpu")
    parser.add_argument("--batch", type=int, help="trials per lockstep block [default: the preset's]")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    settings = args.tasks.split(",")
    modes, runs = args.modes.split(","), Workspace().runs
    if args.policy:
        runs = args.policy.parents[2]
        modes.append(args.policy.parent.name)
        settings = [args.policy.name]
    rows = [measure(m, settings, args.trials, int(w), args.preset, runs, args.batch)
            for w in args.workers.split(",") for m in modes]
    print(f"{'mode':<14}{'workers':>8}{'batch':>6}{'trials':>7}{'trials/s':>9}{'frames':>8}{'CPU s':>7}{'setup':>7}{'sim':>7}"
          f"{'infer':>7}{'960 trials':>12}")
    for r in rows:
        print(f"{r['mode']:<14}{r['workers']:>8}{r['batch']:>6}{r['trials']:>7}{r['trials_per_s']:>9.2f}{r['frames_per_trial']:>8.0f}"
              f"{r['cpu_s_per_trial']:>7.2f}{r['setup_s']:>7.2f}{r['sim_s']:>7.2f}{r['policy_s']:>7.2f}"
              f"{r['table_i_min']:>9.1f} min")
    if args.json:
        write_json(args.json, rows)


if __name__ == "__main__":
    main()
