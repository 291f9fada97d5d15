"""A change checked on the benchmark: the same cells benched before and after it, trial by trial.

    python benchmarks/checks/paired_change.py BEFORE_RESULTS AFTER_RESULTS [BEFORE AFTER ...] [--json out.json]

Each argument pair is two results folders (`tfs bench --out`) of the same cells on the same bench
seeds, the first before the change and the second after. Per (method, setting) in both: the trials
paired by seed, the success rates and mean completion scores before and after, the mean score
difference (after − before) with its 95% bootstrap interval, the exact sign test on the per-trial
score differences and the sign-flip test on their mean. A cell is significantly worse when its
mean difference is negative with the sign test's p < 0.05.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from tfs_cli.report.stats import bootstrap, sign_flip_p, sign_test_p
from tfs_cli.trials import read_records
from tfs_cli.workspace import TRIALS


def by_cell(folder: Path) -> dict[tuple[str, str], dict[int, dict]]:
    records, _ = read_records(folder / TRIALS)
    cells: dict[tuple[str, str], dict[int, dict]] = {}
    for record in records:
        cells.setdefault((record["method"], record["setting"]), {})[record["seed"]] = record
    return cells


def compare(before: Path, after: Path) -> list[dict]:
    old, new = by_cell(before), by_cell(after)
    rows = []
    for cell in [c for c in old if c in new]:
        seeds = sorted(set(old[cell]) & set(new[cell]))
        a = 100 * np.array([old[cell][s]["score"] for s in seeds], float)          # completion score, %
        b = 100 * np.array([new[cell][s]["score"] for s in seeds], float)
        diff = b - a
        low, high = bootstrap(diff)
        rows.append({"method": cell[0], "setting": cell[1], "pairs": len(seeds),
                     "success_before": float(np.mean([old[cell][s]["success"] for s in seeds])),
                     "success_after": float(np.mean([new[cell][s]["success"] for s in seeds])),
                     "score_before": float(a.mean()), "score_after": float(b.mean()),
                     "difference": float(diff.mean()), "interval": [low, high],
                     "sign_test_p": sign_test_p(diff), "sign_flip_p": sign_flip_p(diff),
                     "before": str(before), "after": str(after)})
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", type=Path, nargs="+", help="BEFORE AFTER results folders, in pairs")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    if len(args.folders) % 2:
        parser.error("give the results folders in pairs: BEFORE AFTER")
    rows = [row for k in range(0, len(args.folders), 2) for row in compare(args.folders[k], args.folders[k + 1])]
    print("| method | setting | pairs | success before → after | score before → after | difference [95% CI] "
          "| sign test p | sign-flip p | worse? |")
    print("|---|---|---:|---|---|---|---:|---:|---|")
    for r in rows:
        worse = r["difference"] < 0 and r["sign_test_p"] < 0.05
        print(f"| {r['method']} | {r['setting']} | {r['pairs']} | {100 * r['success_before']:.0f}% → "
              f"{100 * r['success_after']:.0f}% | {r['score_before']:.1f} → {r['score_after']:.1f} | "
              f"{r['difference']:+.1f} [{r['interval'][0]:+.1f}, {r['interval'][1]:+.1f}] | {r['sign_test_p']:.3f} | "
              f"{r['sign_flip_p']:.3f} | {'**yes**' if worse else 'no'} |")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=2))


if __name__ == "__main__":
    main()
