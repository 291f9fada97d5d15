"""The pipeline's estimate against the measured wall time of every stage that ran to its end.

    python benchmarks/checks/stage_estimates.py WORKDIR [--tolerance 0.2]

Reads WORKDIR/runs/pipeline_stage_times.jsonl (each run of a stage logs its wall seconds and the
estimate the plan made for what was left of it when it started) and prints a markdown table:
stage, estimate, wall, wall ÷ estimate, and whether the ratio is within the tolerance; then the
sums over the stages. Interrupted or failed runs and runs logged before estimates were recorded
are left out and counted. Last, the wall time of every logged run, interrupted ones included, summed
per kind of stage (collect, convert, world-model training, policy training, bench, ...): what the
whole run cost, sitting after sitting.
"""

from __future__ import annotations

import argparse
import json
from datetime import datetime
from pathlib import Path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("workdir", type=Path)
    parser.add_argument("--tolerance", type=float, default=0.2, help="allowed |wall ÷ estimate − 1|")
    args = parser.parse_args()
    log = args.workdir / "runs" / "pipeline_stage_times.jsonl"
    entries = [json.loads(line) for line in log.read_text().splitlines() if line.strip()]
    ran = [e for e in entries if e["status"] == "ran" and e.get("estimate_s")]
    print("| stage | estimate (s) | wall (s) | wall ÷ estimate | within |")
    print("|---|---:|---:|---:|---|")
    for e in ran:
        ratio = e["wall_s"] / e["estimate_s"]
        print(f"| {e['stage']} | {e['estimate_s']:.0f} | {e['wall_s']:.0f} | {ratio:.2f} | "
              f"{'yes' if abs(ratio - 1) <= args.tolerance else 'no'} |")
    if ran:
        estimate, wall = sum(e["estimate_s"] for e in ran), sum(e["wall_s"] for e in ran)
        inside = sum(abs(e["wall_s"] / e["estimate_s"] - 1) <= args.tolerance for e in ran)
        print(f"| **all {len(ran)} stages** | {estimate:.0f} | {wall:.0f} | {wall / estimate:.2f} | "
              f"{inside} of {len(ran)} |")
    print(f"\n{len(entries) - len(ran)} logged runs left out (interrupted, failed or without an estimate)")
    kinds: dict[str, list[float]] = {}
    for e in entries:
        kind = " ".join(e["stage"].split()[:2]) if e["stage"].startswith(("train", "eval")) else e["stage"].split()[0]
        kinds.setdefault(kind, []).append(e["wall_s"])
    print("\n| kind of stage | logged runs | wall (h) |\n|---|---:|---:|")
    for kind, walls in kinds.items():
        print(f"| {kind} | {len(walls)} | {sum(walls) / 3600:.2f} |")
    print(f"| **all** | {len(entries)} | {sum(e['wall_s'] for e in entries) / 3600:.2f} |")
    timed = [e for e in entries if "ended" in e]
    if timed:                                   # jobs ran side by side: the union of their spans is the wall time
        spans = sorted((datetime.fromisoformat(e["ended"]).timestamp() - e["wall_s"],
                        datetime.fromisoformat(e["ended"]).timestamp()) for e in timed)
        busy, (start, end) = 0.0, spans[0]
        for s, t in spans[1:]:
            if s > end:
                busy, start = busy + end - start, s
            end = max(end, t)
        busy += end - start
        print(f"\nwall time the pipeline was running, over the {len(timed)} runs that logged when they ended "
              f"(the union of their spans, pauses between sittings left out): {busy / 3600:.2f} h"
              + (f"; {len(entries) - len(timed)} earlier runs logged no end time" if len(timed) < len(entries) else ""))


if __name__ == "__main__":
    main()
