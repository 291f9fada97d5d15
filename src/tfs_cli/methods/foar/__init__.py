"""The `foar` method: FoAR's network (`model.py`) and its reactive run-time rule (`runtime.py`)."""

from __future__ import annotations

from tfs_cli.methods.foar.model import FoAR
from tfs_cli.methods.foar.runtime import FoarRuntime
from tfs_cli.methods.registry import Method, register, vision_args


def build(preset: dict, meta: dict) -> FoAR:
    return FoAR(preset["policy"], preset["baselines"]["dp"], preset["baselines"]["foar"], meta["stats"],
                preset["wm"]["horizon"], **vision_args(meta))


register(Method("foar", build, runtime=FoarRuntime))
