"""How far a cell's outcomes move with the bench's batch size: the same checkpoint and seeds benched in
batches of 1, 4 and 10 (and row by row, `bench.row_wise`), each trial's score and success compared with
the batch-10 run's. Batch size changes a policy's arithmetic at the 1e-8 level only; what this measures
is how much the closed loop amplifies that (docs/benchmark.md#batch-size-spread).

    python benchmarks/checks/batch_spread.py --runs RUNS --method dp_tf --setting wiping --seed-base 300000 \\
        --trials 20 --out out/spread [--json out/spread.json]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

from tfs_cli.trials import read_records

VARIANTS = {"batch 10": ["bench.batch=10"], "batch 4": ["bench.batch=4"], "batch 1": ["bench.batch=1"],
            "row-wise, batch 10": ["bench.batch=10", "bench.row_wise=true"]}


def bench(args, name: str, sets: list[str]) -> dict[int, dict]:
    out = args.out / name.replace(" ", "").replace(",", "_")
    command = [sys.executable, "-m", "tfs_cli", "bench", "--methods", args.method, "--tasks", args.setting,
               "--trials", str(args.trials), "--seed-base", str(args.seed_base), "--runs", str(args.runs),
               "--out", str(out), "--workers", str(args.workers), "--preset", args.preset]
    command += [part for s in sets for part in ("--set", s)]
    command += ["--resume"] if (out / "trials.jsonl").exists() else []
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    return {r["trial"]: r for r in read_records(out / "trials.jsonl")[0]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=Path, required=True)
    parser.add_argument("--method", required=True)
    parser.add_argument("--setting", required=True)
    parser.add_argument("--seed-base", type=int, default=300000)
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--preset", default="cpu")
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    runs = {name: bench(args, name, sets) for name, sets in VARIANTS.items()}
    reference = runs["batch 10"]
    summary = {}
    for name, records in runs.items():
        moved = [k for k in reference if records[k]["success"] != reference[k]["success"]]
        delta = [abs(records[k]["score"] - reference[k]["score"]) for k in reference]
        summary[name] = {"mean_score": sum(r["score"] for r in records.values()) / len(records),
                         "successes": sum(r["success"] for r in records.values()),
                         "success_changed": len(moved), "score_changed": sum(d > 1e-9 for d in delta),
                         "mean_abs_score_change": sum(delta) / len(delta),
                         "wall_s_per_trial": sum(r["wall_seconds"] for r in records.values()) / len(records)}
        print(f"{name:>20}: mean score {summary[name]['mean_score']:.3f}, successes {summary[name]['successes']}, "
              f"vs batch 10: {len(moved)} successes and {summary[name]['score_changed']} scores changed, "
              f"mean |Δscore| {summary[name]['mean_abs_score_change']:.3f}")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"method": args.method, "setting": args.setting, "seed_base": args.seed_base,
                                         "trials": args.trials, "variants": summary}, indent=1))


if __name__ == "__main__":
    main()
