"""The benchmark's task settings as Gymnasium environments (docs/envs.md).

Importing this package registers `tfs/<Setting>-v0` for the eight settings of Table I
(`tfs/Wiping-v0` … `tfs/Adjustment-P-v0`, the names of `tfs_cli.vocabulary.SETTINGS`):

    import gymnasium as gym
    import tfs_cli.envs  # noqa: F401

    env = gym.make("tfs/Wiping-P-v0", preset="cpu", rgb=False)
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")   # headless rendering unless the user chose a backend

from gymnasium.envs.registration import register, registry  # noqa: E402

from tfs_cli.envs.env import TfsEnv  # noqa: E402
from tfs_cli.envs.vector import TfsVectorEnv  # noqa: E402
from tfs_cli.vocabulary import SETTINGS  # noqa: E402

ENV_IDS = {setting: f"tfs/{title}-v0" for setting, title in SETTINGS.items()}    # setting → env id

for _setting, _id in ENV_IDS.items():
    if _id not in registry:
        register(_id, entry_point="tfs_cli.envs.env:TfsEnv", vector_entry_point="tfs_cli.envs.vector:TfsVectorEnv",
                 kwargs={"setting": _setting})

__all__ = ["ENV_IDS", "TfsEnv", "TfsVectorEnv"]
