"""The checks of the paths a command reads and writes, each failing with one line that says the fix:
an output it may write, a training store it reads."""

from __future__ import annotations

import os
from pathlib import Path

from tfs_cli.errors import TfsError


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


def store_file(path: Path) -> Path:
    """`path` when it is a training store; else one line saying what it is and how to make one."""
    import h5py

    if not path.is_file():
        raise TfsError(f"{path} does not exist: build it with `tfs convert DATASETS --to store --out {path}`")
    try:
        with h5py.File(path, "r", locking=False) as f:
            store, episode = "episodes" in f and "frames" in f, "time/frame" in f
    except OSError:
        raise TfsError(f"{path} is not an HDF5 file: give a training store built with "
                       "`tfs convert DATASETS --to store --out store.h5`") from None
    if episode:
        dataset = path.parent.parent if path.parent.name == "episodes" else path.parent
        raise TfsError(f"{path} is an episode file, not a training store: build one with "
                       f"`tfs convert {dataset} --to store --out store.h5` and pass --data store.h5, "
                       f"or pass the dataset folder --data {dataset}")
    if not store:
        raise TfsError(f"{path} is not a training store: build one with `tfs convert DATASETS --to store --out {path}`")
    return path
