"""`tfs convert`: episodes → the training store (and, later, LeRobot, robomimic, zarr)."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

from tfs_cli.errors import TfsError

FORMATS = ("store",)


def convert(
    sources: list[Path] = typer.Argument(..., help="Dataset folders (from `tfs collect`)."),
    to: str = typer.Option(..., "--to", help=f"Target format: {', '.join(FORMATS)}."),
    out: Path = typer.Option(..., "--out", help="Output file (store: .h5)."),
    valid_ratio: float = typer.Option(0.1, "--valid-ratio", min=0.0, max=0.9, help="Episodes held out for validation."),
    seed: int = typer.Option(0, "--seed", help="Seed of the train/valid split."),
) -> None:
    """Convert datasets to another format; written atomically."""
    from tfs_cli.data.store import build_store, episode_files

    if to not in FORMATS:
        raise TfsError(f"unknown format {to!r}: use one of {', '.join(FORMATS)}")
    for source in sources:
        if not source.is_dir():
            raise TfsError(f"{source} is not a dataset folder")
    if out.suffix != ".h5":
        raise TfsError(f"--out {out} must end in .h5 for the training store")
    total = sum(len(episode_files(s)) for s in sources)
    with Progress(TextColumn("converting"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn()) as bar:
        task = bar.add_task("", total=total)
        summary = build_store(sources, out, valid_ratio, seed, lambda: bar.advance(task))
    Console().print(f"wrote {out}: {summary['episodes']} episodes ({summary['valid']} valid), {summary['frames']} frames")
