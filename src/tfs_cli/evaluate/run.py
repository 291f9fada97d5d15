"""`tfs eval wm` of a world-model run, for the command and the pipeline's evaluations: its options
checked (one TfsError line each), its forecast metrics, Fig. 5 and the metrics file."""

from __future__ import annotations

import json
from pathlib import Path

from tfs_cli.data.paths import store_file
from tfs_cli.errors import TfsError
from tfs_cli.workspace import MODEL


def evaluate_wm(ckpt: Path, data: Path, split: str = "valid", as_json: Path | None = None,
                figures: Path | None = None) -> list[str]:
    """MSE, cosine and symmetric KL of the run `ckpt`'s forecasts on the store `data`'s `split`, with
    `figures` Fig. 5(a) and (b) written into that folder, and the metrics written to `as_json` last
    (the pipeline takes that file for the evaluation's end); returns the lines that say what it found
    and wrote: the metrics as JSON (less the per-window MSE), then the figures'."""
    from tfs_cli.atomic import write_json
    from tfs_cli.evaluate.wm import eval_wm

    if not (ckpt / MODEL).exists():
        raise TfsError(f"{ckpt} holds no trained model ({MODEL}): train one with `tfs train wm`")
    if split not in ("valid", "train"):
        raise TfsError("--split must be valid or train")
    store_file(data)
    metrics = eval_wm(ckpt, data, split)
    lines = [json.dumps({k: v for k, v in metrics.items() if k != "window_mse"}, indent=2)]
    if figures is not None:
        from tfs_cli.evaluate.figures import describe_wm_figures, wm_figures

        lines += describe_wm_figures(wm_figures(ckpt, data, figures), data, figures)
    if as_json is not None:
        write_json(as_json, metrics)
    return lines
