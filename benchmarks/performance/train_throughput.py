"""Training-step throughput per method and for the world model, beside a reference matmul.

    python benchmarks/performance/train_throughput.py [--preset cpu] [--methods wm,tacforesight,dp,...]
        [--steps 12] [--threads 1] [--top 6] [--set key=value ...] [--json out.json]

One step is what the trainer does (`tfs_cli.train.throughput`: forward, backward, gradient
clipping, AdamW on a synthetic batch of the method's input contract at the preset's batch size,
fresh weights; the world model with the wrench condition). For each method: parameters, ms/step (median over `--steps` after
two warm-up steps), GFLOP per step (torch.utils.flop_counter.FlopCounterMode, forward and backward),
achieved GFLOP/s, the step's cost in units of the reference (a 2048 x 2048 float32 matmul on the
same threads, timed before and after the methods: the median of both), and the profile's top
operators by self CPU time.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import statistics
import sys
import time
from pathlib import Path

import torch
from torch.utils.flop_counter import FlopCounterMode

from tfs_cli.atomic import write_json
from tfs_cli.config import load_preset
from tfs_cli.train.throughput import median_seconds, step_function, synthetic_run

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


@contextlib.contextmanager
def quiet_stderr():
    """File descriptor 2 to /dev/null: the profiler's C++ library logs a `USDT … profiler_start/stop` line there at
    each start and stop, which would interleave with the table."""
    sys.stderr.flush()
    saved = os.dup(2)
    with open(os.devnull, "w") as null:
        os.dup2(null.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)


def measure(preset: dict, method: str, steps: int, top: int) -> dict:
    torch.manual_seed(0)
    run = synthetic_run(preset, "wm:wrench" if method == "wm" else method)
    step = step_function(run)
    seconds = median_seconds(step, steps, warmup=2)
    counter = FlopCounterMode(display=False)
    with counter:
        loss, _ = run.loss()
        loss.backward()
    with quiet_stderr(), torch.profiler.profile(activities=[torch.profiler.ProfilerActivity.CPU]) as profile:
        for _ in range(3):
            step()
    events = sorted(profile.key_averages(), key=lambda e: e.self_cpu_time_total, reverse=True)
    total = sum(e.self_cpu_time_total for e in events)
    return {"method": method, "batch": run.batch, "parameters_m": sum(p.numel() for p in run.model.parameters()) / 1e6,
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
        write_json(args.json, {"preset": args.preset, "set": args.set, "threads": args.threads, "matmul_ms": matmul_ms,
                               "rows": rows})


if __name__ == "__main__":
    main()
