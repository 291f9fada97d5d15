"""Task type → (task class, scripted expert class)."""

from __future__ import annotations

from tfs_cli.errors import TfsError
from tfs_cli.sim.experts.adjustment import AdjustmentExpert
from tfs_cli.sim.experts.insertion import InsertionExpert
from tfs_cli.sim.experts.locking import LockingExpert
from tfs_cli.sim.experts.primitives import PrimitivesExpert
from tfs_cli.sim.experts.swiping import SwipingExpert
from tfs_cli.sim.experts.wiping import WipingExpert
from tfs_cli.sim.tasks.adjustment import Adjustment
from tfs_cli.sim.tasks.base import Task
from tfs_cli.sim.tasks.insertion import Insertion
from tfs_cli.sim.tasks.locking import Locking
from tfs_cli.sim.tasks.primitives import Primitives
from tfs_cli.sim.tasks.swiping import Swiping
from tfs_cli.sim.tasks.wiping import Wiping

TASK_TYPES = {"wiping": (Wiping, WipingExpert), "swiping": (Swiping, SwipingExpert),
              "locking": (Locking, LockingExpert), "primitives": (Primitives, PrimitivesExpert),
              "insertion": (Insertion, InsertionExpert), "adjustment": (Adjustment, AdjustmentExpert)}


def make_task(spec: dict, seed: int) -> Task:
    """The task of `spec['type']` with its parameters drawn for `seed`."""
    if spec["type"] not in TASK_TYPES:
        raise TfsError(f"task type {spec['type']!r} is not known: use one of {', '.join(TASK_TYPES)}")
    return TASK_TYPES[spec["type"]][0](spec, seed)


def make_expert(task: Task, frame_hz: int):
    return TASK_TYPES[task.spec["type"]][1](task, frame_hz)
