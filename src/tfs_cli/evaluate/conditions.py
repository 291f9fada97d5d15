"""The paper's Table II on our data: TacForceWM trained with each condition (none, rgb, state,
wrench) on the same store and split, evaluated on the held-out episodes.

    python -m tfs_cli.evaluate.conditions STORE.h5 --preset cpu [--steps 3000] [--seeds 1]
        [--set wm.offset=8 ...] [--conditions none,rgb,state,wrench] [--out runs/wm_conditions]

Prints a markdown table (MSE, relative MSE, cosine, symmetric KL, and skill = 1 − MSE / MSE of
copying the present latent; mean ± std over seeds) and writes it with the raw numbers to
OUT/results.json, which `tfs report --wm-eval` reads for Table II. Runs resume where they stopped.
With the preset's `pipeline.shared_tokenizer` (the default) every model but the wrench model of
seed 0 trains on that model's frozen tokenizer (`tfs train wm --tokenizer`; docs/models.md): the
seeds vary the condition encoder and the predictor in one latent space.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from tfs_cli.config import load_preset
from tfs_cli.evaluate.wm import eval_wm
from tfs_cli.train.wm import train_wm
from tfs_cli.vocabulary import WM_CONDITIONS, WRENCH
from tfs_cli.workspace import STATE, STUDY, Workspace

COLUMNS = (("mse", "MSE", 4), ("rel_mse", "relative MSE", 4), ("cosine", "cosine", 4), ("kl_sym", "KL_sym", 4),
           ("skill", "skill over copy", 3))


def mean_std(values: list[float], digits: int) -> str:
    if len(values) == 1:
        return f"{values[0]:.{digits}f}"
    return f"{np.mean(values):.{digits}f} ± {np.std(values, ddof=1):.{digits}f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("store", type=Path)
    parser.add_argument("--preset", default="cpu")
    parser.add_argument("--steps", type=int)
    parser.add_argument("--seeds", type=int, default=1, help="training seeds per condition (0, 1, ...)")
    parser.add_argument("--set", action="append", default=[], dest="overrides", help="dotted.key=value")
    parser.add_argument("--conditions", default=",".join(WM_CONDITIONS), help="comma-separated, trained in this order")
    parser.add_argument("--out", type=Path, default=Workspace().conditions_study)
    args = parser.parse_args()
    conditions = args.conditions.split(",")
    if not set(conditions) <= set(WM_CONDITIONS):
        parser.error(f"--conditions takes {', '.join(WM_CONDITIONS)}")
    shared = load_preset(args.preset, args.overrides)["pipeline"]["shared_tokenizer"] and WRENCH in conditions
    if shared:
        conditions = [WRENCH, *(c for c in conditions if c != WRENCH)]
    rows: dict[str, list[dict]] = {c: [] for c in conditions}
    for seed in range(args.seeds):
        preset = load_preset(args.preset, [*args.overrides, f"train_wm.seed={seed}"])
        if args.steps:
            preset["train_wm"]["steps"] = args.steps
        for condition in conditions:
            folder = args.out / condition / f"seed{seed}"
            tokenizer = args.out / WRENCH / "seed0" if shared and (condition != WRENCH or seed) else None
            train_wm(args.store, preset, condition, folder, resume=(folder / STATE).exists(), tokenizer=tokenizer,
                     latents=False)               # no policy reads them (a shared run computes its source's)
            rows[condition].append(eval_wm(folder, args.store, "valid"))
            shown = {k: round(v, 4) for k, v in rows[condition][-1].items() if isinstance(v, float)}
            print(condition, f"seed {seed}", shown, flush=True)
    lines = ["| condition | " + " | ".join(title for _, title, _ in COLUMNS) + " |",
             "|---|" + "---:|" * len(COLUMNS)]
    for condition, runs in rows.items():
        lines.append(f"| {condition} | " + " | ".join(mean_std([r[key] for r in runs], digits) for key, _, digits in COLUMNS)
                     + " |")
    print("\n".join(lines))
    (args.out / STUDY).write_text(json.dumps(
        {"preset": args.preset, "overrides": args.overrides, "steps": preset["train_wm"]["steps"],
         "seeds": args.seeds, "shared_tokenizer": shared, "store": str(args.store), "rows": rows}, indent=2))


if __name__ == "__main__":
    main()
