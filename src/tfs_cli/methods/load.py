"""`load_policy`: the runtime policy (docs/interfaces.md) of a run folder, whichever method trained it."""

from __future__ import annotations

from pathlib import Path

from tfs_cli.checkpoints import load_weights, load_wm, read_config
from tfs_cli.errors import TfsError
from tfs_cli.methods.registry import build_policy, get_method
from tfs_cli.runtime.chunk import ChunkRuntime
from tfs_cli.vocabulary import is_reference
from tfs_cli.workspace import CONFIG, ENCODER, MODEL, VISION, WM


def load_policy(folder: Path, device: str = "cpu", vision_weights: str | None = None):
    """The runtime policy of a `tfs train policy` run folder (a reference method's included)."""
    folder = Path(folder)
    if not (folder / MODEL).exists() or not (folder / CONFIG).exists():
        raise TfsError(f"{folder} holds no trained policy: train one with `tfs train policy`")
    config = read_config(folder)
    if is_reference(config["model"]):
        from tfs_cli.methods.reference.runtime import load_reference

        return load_reference(config["model"], folder)
    method, preset, meta = get_method(config["model"]), config["preset"], config["meta"]
    model = build_policy(config["model"], preset, meta)
    load_weights(model, folder)
    model.to(device)
    wm = vision = None
    if meta.get("latents"):
        from tfs_cli.nets.wm import StreamingWM

        wm = StreamingWM(load_wm(folder / WM).to(device))
    if meta.get("vision_key", "").startswith("features/vision/"):      # a frozen camera encoder (not privileged poses)
        from tfs_cli.nets.vision import make_vision_encoder

        copied = folder / VISION / ENCODER                 # the frozen in-domain encoder the run trained on
        weights = vision_weights or (copied if copied.exists() else meta.get("vision_weights"))
        vision = make_vision_encoder(preset["policy"]["vision"], weights).to(device)
    runtime = method.runtime if method.runtime is not None else ChunkRuntime
    policy = runtime(model, preset["policy"]["execute"], wm, vision, device)
    policy.name = config["model"]
    return policy
