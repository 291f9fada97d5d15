"""`tfs convert`: episodes → the training store, LeRobot v3.0, robomimic HDF5, or a Diffusion Policy zarr buffer."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

from tfs_cli.data.convert import FORMATS
from tfs_cli.errors import TfsError


def convert(
    sources: Annotated[list[Path], typer.Argument(help="Dataset folders (from `tfs collect`).")],
    *,
    to: Annotated[str, typer.Option("--to",
                                    help=f"Target format: {', '.join(FORMATS)} (episodes with --from).")] = "episodes",
    source_format: Annotated[str, typer.Option("--from",
                                               help="Import foreign files instead: hdf5 (needs --map).")] = None,
    mapping: Annotated[Path, typer.Option("--map",
                                          help="Mapping of the foreign keys and rates to ours (YAML).")] = None,
    out: Annotated[Path, typer.Option("--out",
                                      help="Output: store .h5, LeRobot folder, robomimic .hdf5, zarr folder .zarr.")],
    valid_ratio: Annotated[float, typer.Option("--valid-ratio", min=0.0, max=0.9,
                                               help="Episodes held out for validation.")] = 0.1,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the train/valid split.")] = 0,
) -> None:
    """Convert datasets to another format; written atomically."""
    from tfs_cli.data.convert import conversion_episodes, convert_datasets

    if source_format is not None:
        _import(sources, source_format, mapping, out)
        return
    total = conversion_episodes(sources, to, out)
    with Progress(TextColumn("converting"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn()) as bar:
        task = bar.add_task("", total=total)
        line = convert_datasets(sources, to, out, valid_ratio, seed, lambda: bar.advance(task))
    Console().print(line)


def _import(sources: list[Path], source_format: str, mapping: Path | None, out: Path) -> None:
    from tfs_cli.data.importer import import_folder, load_mapping
    from tfs_cli.data.paths import check_out

    if source_format != "hdf5":
        raise TfsError(f"unknown --from {source_format!r}: use hdf5")
    if mapping is None:
        raise TfsError("--from hdf5 needs --map mapping.yaml (see examples/real_xarm_mapping.yaml)")
    if len(sources) != 1 or not sources[0].is_dir():
        raise TfsError("--from hdf5 takes one folder of episode files")
    check_out(out, folder=True)
    spec = load_mapping(mapping)
    with Progress(TextColumn("importing"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn()) as bar:
        task = bar.add_task("", total=None)
        step = lambda done, total: bar.update(task, completed=done, total=total)  # noqa: E731
        manifest, new = import_folder(sources[0], spec, out, step)
    counts = manifest.counts()
    Console().print(f"wrote {out}: {new} new, {counts['episodes']} episodes, {counts['frames']} frames (validated)")
