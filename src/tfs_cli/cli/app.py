"""`tfs`: the entry point. Registers the command groups and turns errors into one line, exit 2."""

from __future__ import annotations

import os
import sys
from typing import Annotated

os.environ.setdefault("MUJOCO_GL", "egl")   # headless rendering unless the user chose a backend

import typer  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.markup import escape  # noqa: E402

from tfs_cli import __version__  # noqa: E402
from tfs_cli.cli import bench, collect, convert, data, doctor, evaluate, pipeline, report, sim, train  # noqa: E402
from tfs_cli.errors import TfsError, file_error  # noqa: E402

app = typer.Typer(
    name="tfs",
    help="TacForeSight in simulation: force-guided tactile world models for contact-rich manipulation.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)
app.add_typer(sim.app, name="sim", help="The simulated cell: render it, probe its sensors.")
app.add_typer(data.dataset_app, name="dataset", help="Edit datasets: merge, split, drop.")
app.add_typer(train.train_app, name="train", help="Train models: the tactile world model.")
app.add_typer(evaluate.eval_app, name="eval", help="Evaluate trained models.")
app.command("collect", help="Record scripted-expert episodes of a task into HDF5 files.")(collect.collect)
app.command("bench", help="Run the completion-score benchmark: methods x task settings x paired trials.")(bench.bench)
app.command("tasks", help="List the task settings.")(collect.tasks)
app.command("validate", help="Check episodes and manifests against the HDF5 schema.")(data.validate)
app.command("info", help="Summarise a dataset: episodes, success, scores, stream statistics.")(data.info)
app.command("convert", help="Convert datasets: training store, LeRobot v3.0, robomimic, Diffusion Policy zarr.")(convert.convert)
app.command("view", help="Video (or contact sheet) of an episode: RGB, tactile maps, wrench, events.")(data.view)
app.command("doctor", help="Check Python, torch, MuJoCo, rendering, CPU threads and GPUs.")(doctor.doctor)
app.command("pipeline", help="The whole chain (collect → train → bench → report), resuming where it stopped.")(
    pipeline.pipeline)
app.command("report", help="Tables I–III, inference rates and paired tests from benchmark results.")(report.report)
app.command("archive", help="Copy a working folder's records (trials, run configs and metrics, manifests, hashes; "
            "no weights) into a results folder.")(report.archive)


def _version(value: bool) -> None:
    if value:
        print(f"tfs {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[bool, typer.Option("--version", callback=_version, is_eager=True,
                                          help="Print the version.")] = False,
) -> None:
    """TacForeSight in simulation."""


def main(argv: list[str] | None = None) -> None:
    """Run the CLI; user errors print one line on stderr and exit with code 2."""
    err = Console(stderr=True, highlight=False, soft_wrap=True)
    try:
        code = app(args=argv, prog_name="tfs", standalone_mode=False)
        if isinstance(code, int) and code:          # click returns Exit's code outside standalone mode
            sys.exit(code)
    except TfsError as exc:
        _fail(err, str(exc))
    except OSError as exc:                          # a full disk, a read-only folder, a file in the way
        line = file_error(exc)
        if line is None:
            raise
        _fail(err, str(line))
    except typer.Exit as exc:
        sys.exit(exc.exit_code)
    except (typer.Abort, KeyboardInterrupt):
        err.print("interrupted")
        sys.exit(130)
    except Exception as exc:
        if not _is_usage_error(exc):
            raise
        if type(exc).__name__ == "NoArgsIsHelpError":     # help was printed: not an error
            sys.exit(0)
        message = " ".join(exc.format_message().split())
        err.print(f"[bold red]error:[/] {escape(message)} — run `tfs {_subcommand(exc)}--help`")
        sys.exit(2)


def _fail(err: Console, message: str) -> None:
    """Print `message` whole on one line (never wrapped or cut) and exit with code 2."""
    err.print(f"[bold red]error:[/] {escape(' '.join(message.split()))}")
    sys.exit(2)


def _is_usage_error(exc: Exception) -> bool:
    """Click's UsageError family (typer vendors click in newer releases, so match by name)."""
    return any(cls.__name__ == "UsageError" for cls in type(exc).__mro__)


def _subcommand(exc: Exception) -> str:
    ctx = getattr(exc, "ctx", None)
    if ctx is None or ctx.parent is None:
        return ""
    return " ".join(ctx.command_path.split()[1:]) + " "
