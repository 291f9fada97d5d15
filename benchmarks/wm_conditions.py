"""The paper's Table II on our data: TacForceWM trained with each condition (none, rgb, state,
wrench) on the same store and split, evaluated on the held-out episodes.

    python benchmarks/wm_conditions.py STORE.h5 --preset cpu [--steps 3000] [--out runs/wm_conditions]

Prints a markdown table (MSE, relative MSE, cosine, symmetric KL) and writes it with the raw
numbers to OUT/results.json.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from tfs_cli.config import load_preset
from tfs_cli.train.wm import eval_wm, train_wm


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("store", type=Path)
    parser.add_argument("--preset", default="cpu")
    parser.add_argument("--steps", type=int)
    parser.add_argument("--out", type=Path, default=Path("runs/wm_conditions"))
    args = parser.parse_args()
    preset = load_preset(args.preset)
    if args.steps:
        preset["train_wm"]["steps"] = args.steps
    rows = {}
    for condition in ("none", "rgb", "state", "wrench"):
        folder = args.out / condition
        train_wm(args.store, preset, condition, folder, resume=(folder / "state.pt").exists())
        rows[condition] = eval_wm(folder, args.store, "valid")
        print(condition, {k: round(v, 4) for k, v in rows[condition].items() if isinstance(v, float)}, flush=True)
    lines = ["| condition | MSE | relative MSE | cosine | KL_sym |", "|---|---:|---:|---:|---:|"]
    for condition, m in rows.items():
        lines.append(f"| {condition} | {m['mse']:.4f} | {m['rel_mse']:.3f} | {m['cosine']:.3f} | {m['kl_sym']:.4f} |")
    print("\n".join(lines))
    (args.out / "results.json").write_text(json.dumps({"preset": args.preset, "steps": preset["train_wm"]["steps"],
                                                       "store": str(args.store), "rows": rows}, indent=2))


if __name__ == "__main__":
    main()
