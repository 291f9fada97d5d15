"""Write files so that a reader never sees a partial one: temporary name, then rename."""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

from tfs_cli.errors import NO_SPACE, file_error


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside `path`; on success rename it to `path`, else delete it.
    A full disk, a read-only folder or a file in the way is a TfsError naming `path` (raised once
    the temporary is gone)."""
    path = Path(path)
    with _named(path):
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp" + path.suffix, dir=path.parent)
        os.close(fd)
    tmp_path = Path(tmp)
    try:
        with _named(path, NO_SPACE):
            yield tmp_path
        with _named(path):
            umask = os.umask(0)
            os.umask(umask)
            tmp_path.chmod(0o666 & ~umask)         # mkstemp (and safetensors) create 0600; give the usual mode
            os.replace(tmp_path, path)
    finally:
        tmp_path.unlink(missing_ok=True)


@contextlib.contextmanager
def _named(path: Path, errnos: tuple[int, ...] | None = None) -> Iterator[None]:
    """Turn an OSError meaning "cannot write here" (of `errnos`, when given) into a TfsError naming `path`."""
    try:
        yield
    except OSError as exc:
        error = file_error(exc, path) if errnos is None or exc.errno in errnos else None
        if error is None:
            raise
        raise error from None


def write_json(path: str | Path, data: Any) -> None:
    """Atomically write `data` as indented JSON."""
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(data, indent=2) + "\n")


def remove_temporaries(folder: Path, names: Iterable[str] | None = None) -> list[Path]:
    """Delete what `atomic_path` left behind when killed: the temporaries of `names` in `folder`,
    or (None) every one under `folder`. Returns the files removed."""
    if not folder.is_dir():
        return []
    found = folder.rglob(".*.tmp*") if names is None else (p for n in names for p in folder.glob(f".{n}.*.tmp*"))
    return remove_stale(found)


def remove_stale(paths: Iterable[Path]) -> list[Path]:
    """Delete temporary files, except an HDF5 file a running writer holds open (its file lock).
    Returns the files removed."""
    import h5py

    removed = []
    for path in paths:
        if not path.is_file():
            continue
        try:
            h5py.File(path, "r").close()
        except BlockingIOError:
            continue
        except OSError:                     # not (yet) HDF5: a stale temporary all the same
            pass
        path.unlink(missing_ok=True)
        removed.append(path)
    return removed
