"""`tfs eval wm` and `tfs eval policy`."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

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
    from tfs_cli.evaluate.run import evaluate_wm

    for line in evaluate_wm(ckpt, data, split, as_json, figures):
        Console().print(line)


@eval_app.command("policy", help="Fig. 6: the policy's tactile-guided gate over one episode's tactile resultant.")
def eval_policy(
    ckpt: Annotated[Path, typer.Option("--ckpt",
                                       help="A run folder from `tfs train policy` (a method with the gate).")],
    data: Annotated[Path, typer.Option("--data", help="A training store (.h5) with the episode.")],
    figures: Annotated[Path, typer.Option("--figures", help="Folder for fig6.png, fig6.pdf and fig6.json.")],
    task: Annotated[str, typer.Option("--task",
                                      help="Task setting of the episode (held out when possible).")] = "wiping_p",
) -> None:
    from tfs_cli.data.paths import store_file
    from tfs_cli.evaluate.figures import describe_policy_figure, policy_figure

    store_file(data)
    Console().print(describe_policy_figure(policy_figure(ckpt, data, figures, task), figures))
