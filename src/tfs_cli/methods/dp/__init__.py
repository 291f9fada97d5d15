"""The `dp` method: Diffusion Policy on wrist RGB and proprio (`model.py`), on the shared chunk runtime."""

from __future__ import annotations

from tfs_cli.methods.dp.model import DiffusionPolicy
from tfs_cli.methods.registry import Method, register, vision_args


def build(preset: dict, meta: dict) -> DiffusionPolicy:
    return DiffusionPolicy(preset["policy"], preset["baselines"]["dp"], meta["stats"], **vision_args(meta))


register(Method("dp", build))
