"""TacForeSight (`tacforesight`) and its Table III ablations: one network (`model.py`), its variants
chosen by name, on the shared chunk runtime."""

from __future__ import annotations

from collections.abc import Callable

from tfs_cli.methods.registry import Method, register, vision_args
from tfs_cli.methods.tacforesight.model import VARIANTS, TacForeSight
from tfs_cli.vocabulary import ABLATIONS, OURS


def _builder(variant: str) -> Callable[[dict, dict], TacForeSight]:
    def build(preset: dict, meta: dict) -> TacForeSight:
        return TacForeSight(preset["policy"], preset["baselines"]["dp"], meta["stats"], variant,
                            meta.get("latent_dim", 0), meta.get("latents", ""),
                            meta.get("wm_horizon") or preset["wm"]["horizon"], **vision_args(meta))
    return build


for _name in (OURS, *ABLATIONS):
    register(Method(_name, _builder(_name), wm_condition=VARIANTS[_name][2]))
