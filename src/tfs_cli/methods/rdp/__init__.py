"""The `rdp` method: Reactive Diffusion Policy's latent policy and decoder (`model.py`), run slow–fast
(`runtime.py`)."""

from __future__ import annotations

from tfs_cli.methods.rdp.model import RDP
from tfs_cli.methods.rdp.runtime import RDPRuntime
from tfs_cli.methods.registry import Method, register, vision_args


def build(preset: dict, meta: dict) -> RDP:
    return RDP(preset["policy"], preset["baselines"]["rdp"], meta["stats"], **vision_args(meta))


register(Method("rdp", build, runtime=RDPRuntime))
