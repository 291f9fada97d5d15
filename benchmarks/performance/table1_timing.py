"""Wall time of the full Table I through `tfs bench` (6 methods x 8 settings x 20 trials = 960).

Every cell runs the method's own checkpoint for the setting from `--runs` when one was trained.
A cell without one runs a stand-in: the same method's checkpoint of another setting, so the
cost of that method's encoders, heads and runtime is the real one. A stand-in policy fails
its foreign task and runs to the task's horizon — the most expensive trial there is — so the
measured wall time is an upper bound. Stand-in trials are timing only, never results: their
records are kept apart, and `OUT/results/trials.jsonl` holds the trials of real cells only,
for `tfs report`.

    python benchmarks/performance/table1_timing.py --runs runs --out out/table1 [--workers 2] [--trials 20]

Prints the wall time, trials/s, and the per-trial split (setup, simulation, inference) per method;
writes `OUT/timing.json`.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from collections import defaultdict
from pathlib import Path

from tfs_cli.vocabulary import SETTINGS, TABLE_I_METHODS
from tfs_cli.workspace import MODEL, PLAN, TRIALS, Workspace


def stand_in_runs(runs: Path, staged: Path) -> dict[str, str]:
    """Link every Table I cell under `staged/policy` to its checkpoint or a stand-in; returns
    {"method/setting": "own" | "stand-in: <the setting it was trained on>"}."""
    origin = {}
    for method in TABLE_I_METHODS:
        trained = [s for s in SETTINGS if (Workspace(runs=runs).policy_run(method, s) / MODEL).is_file()]
        if not trained:
            sys.exit(f"error: no checkpoint of {method} under {runs}/policy: train at least one setting "
                     f"(tfs train policy --method {method} --task wiping)")
        for setting in SETTINGS:
            source = setting if setting in trained else trained[0]
            link = Workspace(runs=staged).policy_run(method, setting)
            link.parent.mkdir(parents=True, exist_ok=True)
            link.symlink_to(Workspace(runs=runs).policy_run(method, source).resolve())
            origin[f"{method}/{setting}"] = "own" if source == setting else f"stand-in: {source}"
    return origin


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=Path, default=Workspace().runs)
    parser.add_argument("--out", type=Path, default=Path("out/table1"))
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--preset", default="cpu")
    args = parser.parse_args()
    if args.out.exists():
        sys.exit(f"error: {args.out} exists: give a new --out (the timing must start from nothing)")
    staged = args.out / "runs"
    origin = stand_in_runs(args.runs, staged)
    bench = args.out / "bench"
    command = ["tfs", "bench", "--methods", ",".join(TABLE_I_METHODS), "--tasks", ",".join(SETTINGS),
               "--trials", str(args.trials), "--runs", str(staged), "--out", str(bench),
               "--workers", str(args.workers), "--preset", args.preset]
    start = time.perf_counter()
    subprocess.run(command, check=True, env=os.environ | {"MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")})
    wall = time.perf_counter() - start

    records = [json.loads(line) for line in (bench / TRIALS).read_text().splitlines() if line.strip()]
    cost = json.loads((bench / PLAN).read_text())["cost"]
    per_method: dict[str, dict[str, float]] = defaultdict(lambda: defaultdict(float))
    for cell, parts in cost.items():
        method = cell.split("/")[0]
        for key, seconds in parts.items():
            per_method[method][key] += seconds
    for record in records:
        per_method[record["method"]]["frames"] += record["episode_frames"]
    real = [r for r in records if origin[f"{r['method']}/{r['setting']}"] == "own"]
    (args.out / "results").mkdir()
    (args.out / "results" / TRIALS).write_text("".join(json.dumps(r) + "\n" for r in real))

    print(f"\n{len(records)} trials in {wall / 60:.1f} min ({len(records) / wall:.2f} trials/s) on "
          f"{args.workers} workers; {len(real)} trials of {sum(v == 'own' for v in origin.values())} real cells")
    print(f"{'method':<14}{'trials':>7}{'frames':>8}{'setup s':>9}{'sim s':>8}{'infer s':>9}  (CPU s per trial)")
    for method in TABLE_I_METHODS:
        m = per_method[method]
        n = m["timed"]
        print(f"{method:<14}{n:>7.0f}{m['frames'] / m['trials']:>8.0f}{m['setup_s'] / n:>9.2f}{m['sim_s'] / n:>8.2f}"
              f"{m['policy_s'] / n:>9.2f}")
    summary = {"wall_s": wall, "workers": args.workers, "trials": len(records), "command": command,
               "cells": origin, "per_method": {k: dict(v) for k, v in per_method.items()}}
    (args.out / "timing.json").write_text(json.dumps(summary, indent=2) + "\n")


if __name__ == "__main__":
    main()
