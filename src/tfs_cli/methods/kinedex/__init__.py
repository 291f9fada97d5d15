"""The `kinedex` method: KineDex's diffusion policy with a force head (`model.py`) and its force loop at run
time (`runtime.py`)."""

from __future__ import annotations

from tfs_cli.methods.kinedex.model import KineDex
from tfs_cli.methods.kinedex.runtime import KineDexRuntime
from tfs_cli.methods.registry import Method, register, vision_args


def build(preset: dict, meta: dict) -> KineDex:
    return KineDex(preset["policy"], preset["baselines"]["kinedex"], meta["stats"], **vision_args(meta))


register(Method("kinedex", build, runtime=KineDexRuntime))
