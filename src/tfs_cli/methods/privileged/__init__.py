"""The `privileged` reference row: DP+Tactile+Force on the objects' true poses instead of the camera (`model.py`), its
runtime reading them from the simulator (`runtime.py`). An upper bound that tells perception from control."""

from __future__ import annotations

from tfs_cli.methods.privileged.model import PrivilegedDP
from tfs_cli.methods.privileged.runtime import PrivilegedRuntime
from tfs_cli.methods.registry import Method, register
from tfs_cli.vocabulary import PRIVILEGED


def build(preset: dict, meta: dict) -> PrivilegedDP:
    return PrivilegedDP(preset["policy"], preset["baselines"]["dp"], meta["stats"], preset["wm"]["horizon"])


register(Method(PRIVILEGED, build, runtime=PrivilegedRuntime, true_poses=True))
