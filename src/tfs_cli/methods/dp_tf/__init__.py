"""The `dp_tf` method: Diffusion Policy with tactile and wrench features (`model.py`), on the shared chunk
runtime. Its wrench history spans H = `wm.horizon` frames, the window TacForeSight's force encoder reads."""

from __future__ import annotations

from tfs_cli.methods.dp_tf.model import TactileForceDP
from tfs_cli.methods.registry import Method, register, vision_args


def build(preset: dict, meta: dict) -> TactileForceDP:
    return TactileForceDP(preset["policy"], preset["baselines"]["dp"], meta["stats"], preset["wm"]["horizon"],
                          **vision_args(meta))


register(Method("dp_tf", build))
