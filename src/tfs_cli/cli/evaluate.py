"""`tfs eval wm` and `tfs eval policy`."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from tfs_cli.cli.common import store_file
from tfs_cli.errors import TfsError
from tfs_cli.workspace import MODEL

eval_app = typer.Typer(no_args_is_help=True, help="Evaluate trained models.")


@eval_app.command("wm", help="MSE, cosine and symmetric KL between predicted and target latents.")
def eval_wm(
    ckpt: Annotated[Path, typer.Option("--ckpt", help="A run folder from `tfs train wm`.")],
    data: Annotated[Path, typer.Option("--data", help="A training store (.h5).")],
    split: Annotated[str, typer.Option("--split", help="valid or train.")] = "valid",
    as_json: Annotated[Path, typer.Option("--json", help="Also write the metrics to this JSON file.")] = None,
    figures: Annotated[Path, typer.Option("--figures", help="Also write Fig. 5(a) (latent timelines of a Locking and "
                                          "a Wiping episode) and Fig. 5(b) (t-SNE of the primitives) into this "
                                          "folder.")] = None,
) -> None:
    from tfs_cli.atomic import write_json
    from tfs_cli.evaluate.wm import eval_wm as run_eval

    if not (ckpt / MODEL).exists():
        raise TfsError(f"{ckpt} holds no trained model ({MODEL}): train one with `tfs train wm`")
    if split not in ("valid", "train"):
        raise TfsError("--split must be valid or train")
    store_file(data)
    metrics = run_eval(ckpt, data, split)
    Console().print(json.dumps({k: v for k, v in metrics.items() if k != "window_mse"}, indent=2))
    if figures is not None:
        from tfs_cli.evaluate.figures import describe_wm_figures, wm_figures

        for line in describe_wm_figures(wm_figures(ckpt, data, figures), data, figures):
            Console().print(line)
    if as_json is not None:                      # last: the pipeline takes it for the evaluation's end
        write_json(as_json, metrics)


@eval_app.command("policy", help="Fig. 6: the policy's tactile-guided gate over one episode's tactile resultant.")
def eval_policy(
    ckpt: Annotated[Path, typer.Option("--ckpt",
                                       help="A run folder from `tfs train policy` (a method with the gate).")],
    data: Annotated[Path, typer.Option("--data", help="A training store (.h5) with the episode.")],
    figures: Annotated[Path, typer.Option("--figures", help="Folder for fig6.png, fig6.pdf and fig6.json.")],
    task: Annotated[str, typer.Option("--task",
                                      help="Task setting of the episode (held out when possible).")] = "wiping_p",
) -> None:
    from tfs_cli.evaluate.figures import describe_policy_figure, policy_figure

    store_file(data)
    Console().print(describe_policy_figure(policy_figure(ckpt, data, figures, task), figures))
