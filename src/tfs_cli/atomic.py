"""Write files so that a reader never sees a partial one: temporary name, then rename."""

from __future__ import annotations

import contextlib
import errno
import fcntl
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
def exclusive(path: str | Path) -> Iterator[None]:
    """Hold the lock of `path` (the file `.<name>.lock` beside it) for the block, waiting for another
    process that holds it: one process at a time computes what `path` will hold, and the next finds
    it written. In a folder this process cannot write (nor, then, write `path`) the block runs unlocked."""
    path = Path(path)
    with _named(path):
        path.parent.mkdir(parents=True, exist_ok=True)
    try:
        handle = (path.parent / f".{path.name}.lock").open("a")
    except OSError as exc:
        if exc.errno not in (errno.EACCES, errno.EROFS, errno.EPERM):
            raise
        yield
        return
    with handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        yield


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


@contextlib.contextmanager
def h5_writer(path: Path) -> Iterator[Any]:
    """A new HDF5 file at `path`, written through a Python file object (locked as HDF5 locks its
    own). HDF5 cannot close a file whose write failed (a full disk) and then crashes the
    interpreter at exit; through `_Discarding` it never sees the failure and closes, and the
    failed write is raised afterwards as an OSError naming `path` (the file's content is garbage:
    the caller deletes it, as `atomic_path` does). A write that fails early is raised only when
    the writer is done."""
    import h5py

    with open(path, "w+b") as raw:
        fcntl.flock(raw, fcntl.LOCK_EX | fcntl.LOCK_NB)
        sink = _Discarding(raw)
        file = h5py.File(sink, "w")
        try:
            yield file
        finally:
            file.close()
        if sink.error is not None:
            raise OSError(sink.error.errno, sink.error.strerror, str(path))


class _Discarding:
    """A binary file for h5py that keeps its first failed write or resize (`error`) instead of
    raising it, and discards every write after it, so that HDF5 can always close."""

    def __init__(self, raw: Any):
        self.raw, self.error = raw, None

    def _guard(self, operation: str, *args: Any) -> Any:
        if self.error is None:
            try:
                return getattr(self.raw, operation)(*args)
            except OSError as exc:
                self.error = exc
        return len(args[0]) if operation == "write" else None

    def write(self, data: Any) -> int:
        return self._guard("write", data)

    def truncate(self, size: int | None = None) -> Any:
        return self._guard("truncate", size)

    def flush(self) -> None:
        self._guard("flush")

    def __getattr__(self, name: str) -> Any:          # read, readinto, seek, tell
        return getattr(self.raw, name)


def write_json(path: str | Path, data: Any, default: Any = None) -> None:
    """Atomically write `data` as indented JSON (its folder made if missing; `default` as json.dumps takes it)."""
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(data, indent=2, default=default) + "\n")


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
