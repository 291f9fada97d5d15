"""The one error type users see: a single line naming the problem and the fix."""

from __future__ import annotations

import errno
import os
import re

NO_SPACE = (errno.ENOSPC, errno.EDQUOT)
_HINTS = {
    errno.ENOSPC: "free space (or choose another folder), then run the command again; --resume continues where "
                  "a command has it",
    errno.EROFS: "choose a folder on a writable file system",
    errno.EACCES: "choose a folder you may write (or a file you may read)",
    errno.ENOTDIR: "a part of the path is a file: choose another path",
    errno.EEXIST: "a file is in the way of a folder on that path: choose another path",
    errno.EISDIR: "it is a folder: give a file name",
}
_HINTS[errno.EDQUOT] = _HINTS[errno.ENOSPC]
_HINTS[errno.EPERM] = _HINTS[errno.EACCES]


class TfsError(Exception):
    """A user-facing error; the CLI prints its message on one line and exits with code 2."""


def first_line(exc: BaseException) -> str:
    """The first line of an exception's message, whole (never cut), or its type's name."""
    return (str(exc).strip().splitlines() or [type(exc).__name__])[0]


def file_error(exc: OSError, path: str | os.PathLike | None = None) -> TfsError | None:
    """The one-line error of an OSError that means "cannot write here" (full disk, read-only file
    system, no permission, a file in the way), or None for any other."""
    if exc.errno not in _HINTS:
        return None
    name = path or exc.filename or _h5_name(str(exc)) or "a file"
    verb = "access" if exc.errno in (errno.EACCES, errno.EPERM) else "write"
    return TfsError(f"cannot {verb} {os.fspath(name)}: {os.strerror(exc.errno)} — {_HINTS[exc.errno]}")


def _h5_name(message: str) -> str | None:
    """The file h5py names in its message (its OSErrors carry no filename)."""
    found = re.search(r"name = '([^']*)'", message)
    return found.group(1) if found else None
