"""Every learned method by name: how to build its network from a run's config, the world model it
reads and its run-time class. Each method registers itself from its folder (`tfs_cli.methods.<name>`),
imported on first use, since some pull in extra libraries. The builders receive the preset and
`meta` — the facts a run records in its config.yaml (normaliser statistics, the store keys of cached
latents and vision features, the world model's latent width and horizon) — so `load_policy` rebuilds
exactly what trained."""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass

from tfs_cli.errors import TfsError
from tfs_cli.nets.chunk import ChunkPolicy
from tfs_cli.vocabulary import ABLATIONS, BASELINES, OURS, PRIVILEGED


@dataclass(frozen=True)
class Method:
    name: str
    build: Callable[[dict, dict], ChunkPolicy]
    wm_condition: str = ""         # the condition of the world model it reads ("" = none)
    runtime: type | None = None    # a ChunkRuntime subclass for methods with a reactive inner loop
    true_poses: bool = False       # it reads the objects' true poses (cached in the store) instead of a camera


METHODS: dict[str, Method] = {}
FOLDERS = {OURS: OURS, **dict.fromkeys(ABLATIONS, OURS), **{name: name for name in (*BASELINES, PRIVILEGED)}}   # → folder


def register(method: Method) -> None:
    """Add a method (its folder's __init__ calls this)."""
    METHODS[method.name] = method


def get_method(name: str) -> Method:
    """The method called `name`, its folder imported on first use."""
    if name not in METHODS and name in FOLDERS:
        importlib.import_module(f"tfs_cli.methods.{FOLDERS[name]}")
    if name not in METHODS:
        raise TfsError(f"unknown method {name!r}: use one of {', '.join(sorted({*METHODS, *FOLDERS}))}")
    return METHODS[name]


def build_policy(name: str, preset: dict, meta: dict) -> ChunkPolicy:
    """Method `name`'s network for a run's preset and meta, with the camera encoder's pose probe when
    `policy.vision.pose_weight` is above 0 (a run recorded before the key existed has none)."""
    model = get_method(name).build(preset, meta)
    weight = preset["policy"]["vision"].get("pose_weight", 0.0)
    if weight > 0:
        model.add_pose_probe(weight)
    return model


def vision_args(meta: dict) -> dict:
    """The vision keyword arguments of a model from a run's meta: the store key and width of a frozen
    encoder's cached features ("" and 0: the model trains the preset's encoder), the weights file."""
    return {"vision_key": meta.get("vision_key", ""), "vision_dim": meta.get("vision_dim", 0),
            "vision_weights": meta.get("vision_weights")}
