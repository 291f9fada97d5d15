"""`tfs convert` of dataset folders: to the training store, LeRobot v3.0, robomimic HDF5 or a Diffusion
Policy zarr buffer, each written atomically."""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from tfs_cli.data.paths import check_out
from tfs_cli.errors import TfsError


@dataclass(frozen=True)
class Format:
    """An output format of `tfs convert --to NAME`: where its writer lives and what `--out` looks like.
    The writer is `module:function(sources, out[, valid_ratio, seed], progress=step) -> {what: count}`,
    imported when used (some pull in pyarrow or zarr); only a format with a split takes its ratio and seed."""

    writer: str
    suffix: str                       # --out's suffix ("" for a folder without one)
    folder: bool                      # written as a folder (else one file)
    split: bool                       # holds a train/valid split (--valid-ratio)

    def write(self, sources: list[Path], out: Path, valid_ratio: float, seed: int, step) -> dict:
        module, function = self.writer.split(":")
        writer = getattr(importlib.import_module(module), function)
        return writer(sources, out, valid_ratio, seed, progress=step) if self.split else writer(sources, out, progress=step)


FORMATS = {                           # a new format: its writer module and one line here (docs/data.md)
    "store": Format("tfs_cli.data.store:build_store", ".h5", folder=False, split=True),
    "lerobot": Format("tfs_cli.data.lerobot:export_lerobot", "", folder=True, split=False),
    "robomimic": Format("tfs_cli.data.export:export_robomimic", ".hdf5", folder=False, split=True),
    "zarr": Format("tfs_cli.data.export:export_zarr", ".zarr", folder=True, split=False),
}


def conversion_episodes(sources: list[Path], to: str, out: Path) -> int:
    """Check a conversion of the dataset folders `sources` to format `to` at `out` (one TfsError line
    each) and count the episodes it converts."""
    from tfs_cli.data.store import episode_files

    if to not in FORMATS:
        raise TfsError(f"unknown format {to!r}: use one of {', '.join(FORMATS)}")
    for source in sources:
        if not source.is_dir():
            raise TfsError(f"{source} is not a dataset folder")
    form = FORMATS[to]
    if not form.suffix and out.suffix:
        raise TfsError(f"--out {out} must be a folder name without a suffix for --to {to}")
    if form.suffix and out.suffix != form.suffix:
        raise TfsError(f"--out {out} must end in {form.suffix} for --to {to}")
    check_out(out, folder=form.folder)
    return sum(len(episode_files(s)) for s in sources)


def convert_datasets(sources: list[Path], to: str, out: Path, valid_ratio: float = 0.1, seed: int = 0,
                     step: Callable[[], None] | None = None) -> str:
    """Convert every episode of `sources` to `to` at `out` (checked by `conversion_episodes`), calling
    `step()` after each episode, with a train/valid split of `valid_ratio` by `seed` where the format
    holds one; returns the line that says what it wrote."""
    summary = FORMATS[to].write(sources, out, valid_ratio, seed, step)
    return f"wrote {out}: " + ", ".join(f"{v} {k}" for k, v in summary.items())
