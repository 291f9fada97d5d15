"""Helpers shared by the tests."""

from __future__ import annotations

import builtins
import contextlib
import errno
import io
import os
from pathlib import Path

import pytest

from tfs_cli.cli.app import main


def run(capsys, *argv):
    """(exit code, stdout, stderr) of `tfs argv...` run in-process."""
    try:
        main(list(argv))
        code = 0
    except SystemExit as exc:
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


def start_episode(sim_cfg: dict, name: str, seed: int):
    """A task setting's episode at frame 0: (task, cell, loop)."""
    from tfs_cli.sim.cell import Cell
    from tfs_cli.sim.loop import EpisodeLoop
    from tfs_cli.sim.registry import make_task
    from tfs_cli.sim.tasks.spec import load_task_spec

    task = make_task(load_task_spec(name), seed)
    cell = Cell.build(sim_cfg, task.add_objects)
    task.bind(cell)
    loop = EpisodeLoop(cell, sim_cfg, seed=seed)
    task.reset(loop)
    return task, cell, loop


def policy_preset(**sections) -> dict:
    """The test preset with some sections updated, e.g. train_policy={"steps": 5}."""
    from tfs_cli.config import load_preset

    cfg = load_preset("test")
    for name, values in sections.items():
        cfg[name].update(values)
    return cfg


def run_two_ranks(target, args: tuple, timeout: float) -> dict:
    """Spawn gloo ranks 0 and 1 as `target(rank, *args, port, digests)` on a free local port; assert
    both exit cleanly and return the `digests` dict they filled."""
    import socket

    import torch.multiprocessing as mp

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    context = mp.get_context("spawn")
    digests = context.Manager().dict()
    processes = [context.Process(target=target, args=(rank, *args, port, digests)) for rank in range(2)]
    for p in processes:
        p.start()
    for p in processes:
        p.join(timeout)
        assert p.exitcode == 0
    return dict(digests)


@contextlib.contextmanager
def locked_folder(folder: Path):
    """`folder` (made here) read-only for this process: mode 0o555 where permission bits bind; as root,
    who passes them, the calls that create, open for writing, rename or remove under it fail with EACCES
    as the kernel would fail them for another user. Restored (and writable) afterwards."""
    folder.mkdir()
    folder.chmod(0o555)
    try:
        with pytest.MonkeyPatch.context() as monkeypatch:
            if os.geteuid() == 0:
                _deny_writes_under(folder.resolve(), monkeypatch)
            yield folder
    finally:
        folder.chmod(0o755)


def _deny_writes_under(folder: Path, monkeypatch) -> None:
    def inside(path) -> bool:
        try:
            return Path(os.fsdecode(path)).resolve().is_relative_to(folder)
        except TypeError:                                  # a file descriptor
            return False

    def denied(path):
        raise PermissionError(errno.EACCES, "Permission denied", os.fsdecode(path))

    def guard(real, writes=lambda *a, **k: True, arg=0):
        def call(*args, **kwargs):
            if inside(args[arg]) and writes(*args, **kwargs):
                denied(args[arg])
            return real(*args, **kwargs)
        return call

    writing_flags = os.O_WRONLY | os.O_RDWR | os.O_CREAT
    monkeypatch.setattr(os, "open", guard(os.open, lambda p, flags, *a, **k: flags & writing_flags))
    opener = guard(io.open, lambda p, mode="r", *a, **k: any(c in mode for c in "wax+"))
    monkeypatch.setattr(io, "open", opener)
    monkeypatch.setattr(builtins, "open", opener)
    for name in ("mkdir", "unlink", "rmdir"):
        monkeypatch.setattr(os, name, guard(getattr(os, name)))
    for name in ("rename", "replace"):
        monkeypatch.setattr(os, name, guard(getattr(os, name), arg=1))
    real_access = os.access
    monkeypatch.setattr(os, "access", lambda p, mode, **k: not (inside(p) and mode & os.W_OK) and real_access(p, mode, **k))
