"""The TacForceWM recipe: windows of H + Δ frames, the world-model loss, validation by the forecast
metrics, and the latents it writes beside the model for the policies."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from tfs_cli.atomic import atomic_path, exclusive, h5_writer
from tfs_cli.checkpoints import Run, checkpoint_hash, load_wm, read_config
from tfs_cli.data.store import TrainingStore
from tfs_cli.errors import TfsError
from tfs_cli.inputs import causal_wrench
from tfs_cli.metrics import forecast_metrics
from tfs_cli.nets.wm import TacForceWM
from tfs_cli.train.loop import pick_device, rank_and_world, rank_zero_first, train
from tfs_cli.train.windows import WindowSampler
from tfs_cli.vocabulary import STREAMED_CONDITIONS
from tfs_cli.workspace import LATENTS

CONDITION_STREAMS = {"wrench": "frames/obs/wrench", "state": "frames/obs/state", "rgb": "frames/obs/rgb"}


def window_streams(condition: str, latents: str | None = None) -> list[str]:
    """The store streams the windows of a world model conditioned on `condition` hold: the tactile
    frames (or `latents`, the key of a frozen tokenizer's z) and the stream its condition encodes."""
    stream = CONDITION_STREAMS.get(condition)
    return [latents or "frames/obs/tactile", *([stream] if stream else [])]


def train_wm(store_path: Path, preset: dict, condition: str, out: Path, resume: bool = False,
             on_step=None, device: str = "auto", tokenizer: Path | None = None,
             latents: bool = True) -> tuple[dict, TacForceWM]:
    """Train (or resume) a run; returns the final validation metrics and the trained model. With
    `tokenizer` (a world-model run folder) the run takes that run's tokenizer, frozen, and trains on
    the latents it wrote of this store (computed first when absent). `latents`: a wrench or none run
    writes its latents of the store for the policies when it ends (`tfs train policy` computes them
    on demand otherwise)."""
    wm_cfg, cfg = preset["wm"], preset["train_wm"]
    torch.manual_seed(cfg["seed"])
    if tokenizer is not None:
        frozen = shared_tokenizer(tokenizer, wm_cfg)
        prefix, latents_file = rank_zero_first(lambda: ensure_latents(store_path, tokenizer))
    store = TrainingStore(store_path)
    state_dim = int(store.file["frames/obs/state"].shape[1])
    model = TacForceWM(wm_cfg, condition, state_dim)
    config = {"model": "tacforcewm", "condition": condition, "state_dim": state_dim, "wm": wm_cfg, "train": cfg,
              "store": str(store_path)}
    frozen_z = None
    if tokenizer is not None:
        model.freeze_tokenizer(frozen)
        store.attach(prefix, latents_file)
        frozen_z = f"{prefix}/z"
        config["tokenizer"] = {"run": str(tokenizer), "checkpoint": checkpoint_hash(tokenizer)}
    length = wm_cfg["horizon"] + wm_cfg["offset"]
    keys = window_streams(condition, frozen_z)
    rank, _ = rank_and_world()
    budget = cfg["memory_gb"]
    train_windows = WindowSampler(store, "train", length, keys, cfg["seed"] + 7919 * rank, budget, cfg["batch"])
    valid_split = "valid" if len(store.split("valid")) else "train"
    valid_windows = WindowSampler(store, valid_split, length, keys, cfg["seed"] + 1, budget, cfg["batch"])
    run = Run(out)
    dev = pick_device(device)

    def step_loss(step: int):
        batch = {n: v.to(dev) for n, v in train_windows.batch(step, cfg["batch"]).items()}
        generator = torch.Generator().manual_seed(cfg["seed"] * 1_000_003 + step)
        return model.loss(batch, cfg["lambda_dyn"], cfg["lambda_sig"], cfg["slices"], generator)

    def validate() -> dict:
        return forecast_metrics(model, valid_windows, cfg["val_batches"], cfg["batch"], dev)

    try:
        train(model, step_loss, validate, cfg, run, config, resume, dev, on_step)
        final = validate()
    finally:
        store.close()
    if latents and condition in STREAMED_CONDITIONS and rank == 0:
        z = None
        if tokenizer is not None:                  # the frozen tokenizer's z of this store, as ensure_latents checked
            import h5py

            with h5py.File(latents_file, "r") as f:
                z = f["z"][()]
        write_latents(model.cpu(), store_path, out / LATENTS, checkpoint_hash(out), z=z)
    return final, model


def shared_tokenizer(folder: Path, wm_cfg: dict):
    """The tokenizer of the world-model run `folder`, checked to have this preset's sizes."""
    source = load_wm(folder)
    config = read_config(folder)["wm"]
    if config["dim"] != wm_cfg["dim"] or config["tokenizer"] != wm_cfg["tokenizer"]:
        raise TfsError(f"{folder}'s tokenizer (dim {config['dim']}, {config['tokenizer']}) differs from this "
                       f"preset's (dim {wm_cfg['dim']}, {wm_cfg['tokenizer']}): train it with the same preset")
    return source.tokenizer


@torch.no_grad()
def write_latents(model: TacForceWM, store_path: Path, out: Path, checkpoint: str = "", batch: int = 256,
                  z: np.ndarray | None = None) -> None:
    """Write the world model's view of every store frame t into the file `out` (the run folder's
    `latents.h5`; the store itself is never written after conversion, so any number of training
    processes can read it at once): `z` (N, D) float32, z_t; `zhat` (N, H, D) float16, the chunk
    forecast made at t (ẑ_{t−H+1+Δ .. t+Δ}) from what the run time has at t: the causal wrench
    windows, and chunks that reach before an episode's first frame repeating that frame — exactly
    what `StreamingWM` computes. `z` given (a run on a frozen tokenizer: that tokenizer's latents of
    this store) is written as it is instead of running the tokenizer over every frame again.
    Attributes: `checkpoint` (the model file's hash) and `store` (the store's fingerprint), to detect
    stale latents. Written to a temporary name and renamed."""
    model.eval()
    h = model.horizon
    store = TrainingStore(store_path)
    tactile, wrench = store.file["frames/obs/tactile"], store.file["frames/obs/wrench"]
    n, dim = tactile.shape[0], model.predictor.head.out_features
    if z is None:
        z = np.zeros((n, dim), np.float32)
        for start in range(0, n, batch):
            z[start: start + batch] = model.tokenizer(torch.from_numpy(tactile[start: start + batch])).numpy()
    elif z.shape != (n, dim):
        raise TfsError(f"the tokenizer's latents hold {z.shape[0]} frames of width {z.shape[1]}, the store "
                       f"{n} of width {dim}: they are of another store")
    zhat = np.zeros((n, h, dim), np.float16)
    starts, lengths = store.episodes["start"], store.episodes["length"]
    all_wrench = torch.from_numpy(causal_wrench(wrench[()], np.repeat(starts, lengths)))
    fingerprint = store.fingerprint
    store.close()
    for first, length in zip(starts, lengths, strict=True):
        frames = np.arange(first, first + length)
        for chunk in np.array_split(frames, max(1, len(frames) // batch + 1)):
            if len(chunk) == 0:
                continue
            rows = np.maximum(chunk[:, None] - np.arange(h - 1, -1, -1)[None, :], first)   # (B, H)
            zhat[chunk] = model.chunk_forecast(torch.from_numpy(z[rows]),
                                               all_wrench[rows].reshape(len(chunk), -1, 6)).numpy()
    with atomic_path(out) as tmp, h5_writer(tmp) as f:
        f.create_dataset("z", data=z, chunks=True, compression="lzf")
        f.create_dataset("zhat", data=zhat, chunks=(min(n, 256), h, dim), compression="lzf")
        f.attrs.update({"offset": model.offset, "horizon": h, "condition": model.condition,
                        "checkpoint": checkpoint, "store": fingerprint})


def latents_name(folder: Path) -> str:
    """The name of a run's latents in a policy's inputs (`features/wm/<name>/z`, `.../zhat`): its folder
    and parent, e.g. `wm-default` for runs/wm/default, so runs named alike in different folders differ."""
    folder = folder.resolve()
    return f"{folder.parent.name}-{folder.name}"


def ensure_latents(store_path: Path, wm_folder: Path) -> tuple[str, Path]:
    """(input key, file) of `wm_folder`'s latents of the store, computing them first when absent or
    stale (another checkpoint or another store). Two trainings that need the same latents at once
    (the pipeline runs two jobs) compute them once: the second waits for the first's file. Computing
    them leaves torch's random state as it was, so the caller's model starts from the same weights
    whether the file was there or not (a run continued on another machine trains the same model)."""
    import h5py

    path, digest = wm_folder / LATENTS, checkpoint_hash(wm_folder)
    with exclusive(path):
        fresh = False
        if path.exists():
            store = TrainingStore(store_path)
            fingerprint = store.fingerprint
            store.close()
            with h5py.File(path, "r") as f:
                fresh = f.attrs.get("checkpoint") == digest and f.attrs.get("store") == fingerprint
        if not fresh:
            with torch.random.fork_rng(devices=[]):          # building the model draws its initial weights
                write_latents(load_wm(wm_folder), store_path, path, digest)
    return f"features/wm/{latents_name(wm_folder)}", path
