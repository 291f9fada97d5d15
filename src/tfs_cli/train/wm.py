"""The TacForceWM recipe: windows of H + Δ frames, the world-model loss, validation by the forecast
metrics, and the latents it caches in the store for the policies."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from tfs_cli.checkpoints import Run, checkpoint_hash, load_wm
from tfs_cli.data.store import TrainingStore
from tfs_cli.inputs import causal_wrench
from tfs_cli.metrics import forecast_metrics
from tfs_cli.nets.wm import TacForceWM
from tfs_cli.train.loop import pick_device, rank_and_world, train
from tfs_cli.train.windows import WindowSampler

STREAMS = ["obs/tactile", "obs/wrench", "obs/state", "obs/rgb"]


def window_streams(condition: str) -> list[str]:
    """The store streams the windows of a world model conditioned on `condition` hold."""
    return STREAMS if condition == "rgb" else STREAMS[:3]


def train_wm(store_path: Path, preset: dict, condition: str, out: Path, resume: bool = False,
             on_step=None, device: str = "auto") -> tuple[dict, TacForceWM]:
    """Train (or resume) a run; returns the final validation metrics and the trained model."""
    wm_cfg, cfg = preset["wm"], preset["train_wm"]
    torch.manual_seed(cfg["seed"])
    store = TrainingStore(store_path)
    length = wm_cfg["horizon"] + wm_cfg["offset"]
    keys = window_streams(condition)
    rank, _ = rank_and_world()
    train_windows = WindowSampler(store, "train", length, keys, cfg["seed"] + 7919 * rank)
    valid_split = "valid" if len(store.split("valid")) else "train"
    valid_windows = WindowSampler(store, valid_split, length, keys, cfg["seed"] + 1)
    state_dim = int(store.file["frames/obs/state"].shape[1])
    model = TacForceWM(wm_cfg, condition, state_dim)
    run = Run(out)
    config = {"model": "tacforcewm", "condition": condition, "state_dim": state_dim, "wm": wm_cfg, "train": cfg,
              "store": str(store_path)}
    dev = pick_device(device)

    def step_loss(step: int):
        batch = {n: v.to(dev) for n, v in train_windows.batch(step, cfg["batch"]).items()}
        generator = torch.Generator().manual_seed(cfg["seed"] * 1_000_003 + step)
        return model.loss(batch, cfg["lambda_dyn"], cfg["lambda_sig"], cfg["slices"], generator)

    def validate() -> dict:
        return forecast_metrics(model, valid_windows, cfg["val_batches"], cfg["batch"], dev)

    train(model, step_loss, validate, cfg, run, config, resume, dev, on_step)
    final = validate()
    store.close()
    _, world = rank_and_world()
    if world > 1:                          # every rank has closed the store before rank 0 writes to it
        import torch.distributed as dist

        dist.barrier()
    if condition in ("wrench", "none") and rank == 0:
        write_latents(model.cpu(), store_path, latents_name(out), checkpoint_hash(out))
    return final, model


@torch.no_grad()
def write_latents(model: TacForceWM, store_path: Path, name: str, checkpoint: str = "", batch: int = 256) -> None:
    """Store the world model's view of every frame t under features/wm/<name>: `z` (N, D) float32,
    z_t; `zhat` (N, H, D) float16, the chunk forecast made at t (ẑ_{t−H+1+Δ .. t+Δ}) from what the
    run time has at t: the causal wrench windows, and chunks that reach before an episode's first
    frame repeating that frame — exactly what `StreamingWM` computes.
    The group is written under a temporary name and renamed, so readers never see half of it;
    `checkpoint` (the model file's hash) is kept as an attribute to detect stale latents."""
    import h5py

    model.eval()
    h = model.horizon
    with h5py.File(store_path, "a") as f:
        tactile, wrench = f["frames/obs/tactile"], f["frames/obs/wrench"]
        n, dim = tactile.shape[0], model.predictor.head.out_features
        z = np.zeros((n, dim), np.float32)
        for start in range(0, n, batch):
            z[start: start + batch] = model.tokenizer(torch.from_numpy(tactile[start: start + batch])).numpy()
        zhat = np.zeros((n, h, dim), np.float16)
        starts, lengths = f["episodes/start"][()], f["episodes/length"][()]
        all_wrench = torch.from_numpy(causal_wrench(wrench[()], np.repeat(starts, lengths)))
        for first, length in zip(starts, lengths, strict=True):
            frames = np.arange(first, first + length)
            for chunk in np.array_split(frames, max(1, len(frames) // batch + 1)):
                if len(chunk) == 0:
                    continue
                rows = np.maximum(chunk[:, None] - np.arange(h - 1, -1, -1)[None, :], first)   # (B, H)
                if model.condition == "wrench":
                    condition = model.encoder(all_wrench[rows].reshape(len(chunk), -1, 6), causal_windows=True)
                else:
                    condition = model.constant.expand(len(chunk), h, -1)
                zhat[chunk] = model.predictor(torch.from_numpy(z[rows]), condition).numpy()
        group = f.require_group("features/wm")
        temporary = f"{name}.tmp"
        if temporary in group:
            del group[temporary]
        staging = group.create_group(temporary)
        staging.create_dataset("z", data=z, chunks=True, compression="lzf")
        staging.create_dataset("zhat", data=zhat, chunks=(min(n, 256), h, dim), compression="lzf")
        staging.attrs.update({"offset": model.offset, "horizon": h, "condition": model.condition,
                              "checkpoint": checkpoint})
        if name in group:
            del group[name]
        group.move(temporary, name)


def latents_name(folder: Path) -> str:
    """The store group name of a run's latents: its folder and parent, e.g. `wm-default` for
    runs/wm/default, so runs named alike in different folders do not overwrite each other."""
    folder = folder.resolve()
    return f"{folder.parent.name}-{folder.name}"


def ensure_latents(store_path: Path, wm_folder: Path) -> str:
    """The store key of `wm_folder`'s latents, computing them first when absent or stale."""
    import h5py

    name, digest = latents_name(wm_folder), checkpoint_hash(wm_folder)
    with h5py.File(store_path, "r") as f:
        group = f.get(f"features/wm/{name}")
        fresh = group is not None and group.attrs.get("checkpoint") == digest
    if not fresh:
        write_latents(load_wm(wm_folder), store_path, name, digest)
    return f"features/wm/{name}"
