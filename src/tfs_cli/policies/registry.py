"""Every learned method by name: how to build its network from a run's config, and whether it
reads the world model. The builders receive the preset and `meta` — the facts a run records in
its config.yaml (normaliser statistics, the store keys of cached latents and vision features,
the world model's latent width and horizon) — so `load_policy` rebuilds exactly what trained."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from tfs_cli.models.policy import VARIANTS, ChunkPolicy, TacForeSight
from tfs_cli.vocabulary import BASELINES


@dataclass(frozen=True)
class Method:
    name: str
    build: Callable[[dict, dict], ChunkPolicy]
    world_model: str = ""          # default --wm run ("" = reads no world model)
    runtime: type | None = None    # a ChunkRuntime subclass for methods with a reactive inner loop


def _tacforesight(variant: str) -> Callable[[dict, dict], ChunkPolicy]:
    def build(preset: dict, meta: dict) -> ChunkPolicy:
        return TacForeSight(preset["policy"], meta["stats"], variant, meta.get("latent_dim", 0),
                            meta.get("latents", ""), meta.get("wm_horizon") or preset["wm"]["horizon"],
                            meta.get("vision_key", ""), meta.get("vision_dim", 0), meta.get("vision_weights"))
    return build


METHODS: dict[str, Method] = {
    name: Method(name, _tacforesight(name),
                 "" if not uses_wm else ("runs/wm/none" if name == "no_force_condition" else "runs/wm/default"))
    for name, (_, _, uses_wm) in VARIANTS.items()
}


def register(method: Method) -> None:
    """Add a method (the baselines register themselves from their modules)."""
    METHODS[method.name] = method


def get_method(name: str) -> Method:
    """The method called `name`; a baseline's module (tfs_cli.policies.<name>) is imported on first
    use — lazily, since baselines pull in extra libraries — and registers itself."""
    from tfs_cli.errors import TfsError

    if name not in METHODS and name in BASELINES:
        import importlib

        importlib.import_module(f"tfs_cli.policies.{name}")
    if name not in METHODS:
        raise TfsError(f"unknown method {name!r}: use one of {', '.join(sorted({*METHODS, *BASELINES}))}")
    return METHODS[name]
