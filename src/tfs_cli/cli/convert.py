"""`tfs convert`: episodes → the training store, LeRobot v3.0, robomimic HDF5, or a Diffusion Policy zarr buffer."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

from tfs_cli.errors import TfsError

FORMATS = ("store", "lerobot", "robomimic", "zarr")
SUFFIXES = {"store": ".h5", "lerobot": "", "robomimic": ".hdf5", "zarr": ".zarr"}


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
    from tfs_cli.data.export import export_robomimic, export_zarr
    from tfs_cli.data.store import build_store, episode_files

    if source_format is not None:
        _import(sources, source_format, mapping, out)
        return
    if to not in FORMATS:
        raise TfsError(f"unknown format {to!r}: use one of {', '.join(FORMATS)}")
    for source in sources:
        if not source.is_dir():
            raise TfsError(f"{source} is not a dataset folder")
    if to == "lerobot" and out.suffix:
        raise TfsError(f"--out {out} must be a folder name without a suffix for --to lerobot")
    if to != "lerobot" and out.suffix != SUFFIXES[to]:
        raise TfsError(f"--out {out} must end in {SUFFIXES[to]} for --to {to}")
    check_out(out, folder=to in ("lerobot", "zarr"))
    total = sum(len(episode_files(s)) for s in sources)
    with Progress(TextColumn("converting"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn()) as bar:
        task = bar.add_task("", total=total)
        step = lambda: bar.advance(task)  # noqa: E731
        if to == "store":
            summary = build_store(sources, out, valid_ratio, seed, step)
        elif to == "lerobot":
            from tfs_cli.data.lerobot import export_lerobot

            summary = export_lerobot(sources, out, step)
        elif to == "robomimic":
            summary = export_robomimic(sources, out, valid_ratio, seed, step)
        else:
            summary = export_zarr(sources, out, step)
    Console().print(f"wrote {out}: " + ", ".join(f"{v} {k}" for k, v in summary.items()))


def _import(sources: list[Path], source_format: str, mapping: Path | None, out: Path) -> None:
    from tfs_cli.data.importer import import_folder, load_mapping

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


def check_out(out: Path, folder: bool) -> None:
    """A TfsError unless `out` can be written: not an existing file where a folder goes (`folder`) or the
    reverse, and its nearest existing parent a folder this process may write in (rename there)."""
    if out.exists() and out.is_dir() != folder:
        kind, wanted = ("file", "folder") if folder else ("folder", "file")
        raise TfsError(f"--out {out} is a {kind}, expected a {wanted}: remove it or choose another --out")
    parent = next(p for p in out.absolute().parents if p.exists())
    if not parent.is_dir():
        raise TfsError(f"--out {out} cannot be created: {parent} is a file, not a folder; choose another --out")
    for place in (parent, out) if folder and out.is_dir() else (parent,):
        if not os.access(place, os.W_OK | os.X_OK):
            raise TfsError(f"--out {out} cannot be written: {place} is read-only for this user; choose another --out")
