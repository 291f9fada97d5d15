"""The policy recipe, shared by TacForeSight, its ablations and the baselines: pick the task's
episodes from the training store, make sure the frozen parts are cached (the world model's
latents in its run folder, frozen vision features in the store), train with EMA on the one loop, validate by sampling chunks
on held-out episodes."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import torch

from tfs_cli.atomic import atomic_path
from tfs_cli.checkpoints import Run, load_wm
from tfs_cli.data.store import TrainingStore
from tfs_cli.errors import TfsError
from tfs_cli.inputs import POSES_KEY, action_frame
from tfs_cli.methods.registry import build_policy, get_method
from tfs_cli.metrics import action_error, pose_error
from tfs_cli.nets.normalize import compute_stats
from tfs_cli.train.blocks import read_rows
from tfs_cli.train.budget import policy_steps, pose_weight
from tfs_cli.train.features import (
    cache_object_poses,
    cache_vision_features,
    has_features,
    label_statistics,
    save_object_poses,
)
from tfs_cli.train.loop import make_ema, pick_device, rank_and_world, rank_zero_first, train
from tfs_cli.train.sampler import PolicySampler, chunk_action_range, episode_rows
from tfs_cli.train.wm import ensure_latents
from tfs_cli.workspace import CONFIG, ENCODER, MODEL, POSES, VISION, WM, Workspace


def planned_steps(store_path: Path, preset: dict, tasks: list[str] | None) -> int:
    """The steps a policy of `tasks` trains on this store (`tfs_cli.train.budget.policy_steps`)."""
    store = TrainingStore(store_path)
    try:
        return policy_steps(preset["train_policy"], training_frames(store, tasks))
    finally:
        store.close()


def training_frames(store: TrainingStore, tasks: list[str] | None) -> int:
    return int(store.episodes["length"][episode_split(store, tasks)[0]].sum())


def prepare_meta(store_path: Path, preset: dict, method: str, tasks: list[str] | None, wm_folder: Path | None,
                 vision_weights: str | None, out: Path) -> dict:
    """Cache the frozen parts (world-model latents, frozen vision features), copy the world model into the run folder (out/wm, so
    the run is self-contained) and collect what the model needs to be rebuilt."""
    spec = get_method(method)
    meta: dict = {"tasks": tasks, "store": str(store_path), "vision_weights": vision_weights}
    if spec.wm_condition:
        wanted = spec.wm_condition
        if wm_folder is None or not (wm_folder / MODEL).exists():
            raise TfsError(f"{method} reads a world model but {wm_folder} holds none: train it with `tfs train wm "
                           f"--condition {wanted} --out {wm_folder}`")
        wm = load_wm(wm_folder)
        if wm.condition != wanted:
            raise TfsError(f"{method} needs a world model trained with --condition {wanted}, {wm_folder} has "
                           f"{wm.condition}: pass another --wm")
        latents, latents_file = rank_zero_first(lambda: ensure_latents(store_path, wm_folder))
        meta.update(latents=latents, latents_file=str(latents_file), latent_dim=int(wm.predictor.head.out_features), wm_horizon=wm.horizon,
                    wm=str(wm_folder))
        if rank_and_world()[0] == 0:
            for name in (CONFIG, MODEL):
                with atomic_path(out / WM / name) as tmp:
                    shutil.copyfile(wm_folder / name, tmp)
    vision = preset["policy"]["vision"]
    if spec.true_poses:                                          # the input, cached in the store
        rank_zero_first(lambda: has_features(store_path, POSES_KEY.removeprefix("features/"))
                        or cache_object_poses(store_path))
    elif vision.get("pose_weight", 0.0) > 0:                     # the probe's labels, in the run folder
        poses_file = out / POSES
        rank_zero_first(lambda: poses_file.exists() or save_object_poses(store_path, poses_file))
        meta["poses_file"] = str(poses_file)
    frozen = "" if spec.true_poses else vision["name"]            # a row on true poses reads no camera
    if frozen == "spatial_ae":
        from tfs_cli.nets.vision import make_vision_encoder
        from tfs_cli.train.vision import encoder_name

        weights = Path(vision_weights) if vision_weights else Workspace().vision_run() / ENCODER
        encoder, name = make_vision_encoder(vision, weights), encoder_name(weights)
        rank_zero_first(lambda: has_features(store_path, f"vision/{name}")
                        or cache_vision_features(store_path, encoder, name))
        meta.update(vision_key=f"features/vision/{name}", vision_dim=encoder.out_dim, vision_weights=str(weights))
        if rank_and_world()[0] == 0:             # the run keeps its copy: it stays self-contained
            with atomic_path(out / VISION / ENCODER) as tmp:
                shutil.copyfile(weights, tmp)
    elif frozen == "dinov2_small":
        from tfs_cli.nets.vision import make_vision_encoder

        key, encoder = "features/vision/dinov2_small", make_vision_encoder(vision, vision_weights)
        rank_zero_first(lambda: has_features(store_path, key) or cache_vision_features(store_path, encoder,
                                                                                        "dinov2_small"))
        meta.update(vision_key=key, vision_dim=encoder.out_dim)
    return meta


def episode_split(store: TrainingStore, tasks: list[str] | None) -> tuple[np.ndarray, np.ndarray]:
    """(train, valid) episode indices of `tasks` (all when None); valid falls back to train."""
    pick = (lambda split: store.task_episodes(tasks, split)) if tasks else store.split
    train_episodes, valid_episodes = pick("train"), pick("valid")
    if len(train_episodes) == 0:
        raise TfsError(f"the store holds no training episodes of {', '.join(tasks or ['any task'])}: "
                       f"collect them with `tfs collect --task {(tasks or ['TASK'])[0]}` and rebuild the store")
    return train_episodes, valid_episodes if len(valid_episodes) else train_episodes


def episode_stats(store: TrainingStore, episodes: np.ndarray, policy_cfg: dict) -> dict[str, list[float]]:
    """Normaliser statistics over the frames of `episodes` (sorted indices); with `action_frame`
    "chunk" the action range is that of the anchored chunks the policy learns."""
    rows = episode_rows(store, episodes)
    file = store.file
    state = read_rows(file["frames/obs/state"], rows)
    stats = compute_stats(read_rows(file["frames/action"], rows), state,
                          read_rows(file["frames/obs/wrench"], rows).reshape(-1, 6))
    if action_frame(policy_cfg) == "chunk":
        low, high = chunk_action_range(read_rows(file["frames/action_abs"], rows), state,
                                       store.episodes["length"][episodes], policy_cfg["horizon"])
        stats.update(action_min=low.tolist(), action_max=high.tolist())
    return stats


def train_policy(store_path: Path, preset: dict, method: str, out: Path, tasks: list[str] | None = None,
                 wm_folder: Path | None = None, resume: bool = False, on_step=None, device: str = "auto",
                 vision_weights: str | None = None) -> tuple[dict, torch.nn.Module]:
    """Train (or resume) one policy run; returns the final validation metrics and the EMA model."""
    torch.manual_seed(preset["train_policy"]["seed"])
    rank, _ = rank_and_world()
    weight = 0.0 if get_method(method).true_poses else pose_weight(preset["policy"]["vision"], tasks)
    vision = preset["policy"]["vision"] | {"pose_weight": weight}
    preset = preset | {"policy": preset["policy"] | {"vision": vision}}      # and the probe's weight it trains with
    meta = prepare_meta(store_path, preset, method, tasks, wm_folder, vision_weights, out)
    store = TrainingStore(store_path)
    if "latents_file" in meta:
        store.attach(meta["latents"], Path(meta["latents_file"]))
    if "poses_file" in meta:
        store.attach(str(Path(POSES_KEY).parent), Path(meta["poses_file"]))
    train_episodes, valid_episodes = episode_split(store, tasks)
    frames = training_frames(store, tasks)
    cfg = preset["train_policy"] | {"steps": policy_steps(preset["train_policy"], frames)}
    preset = preset | {"train_policy": cfg}                   # the run's config records the steps it trains
    meta["stats"] = episode_stats(store, train_episodes, preset["policy"])
    meta["episodes"] = {"train": len(train_episodes), "valid": len(valid_episodes), "train_frames": frames}
    model = build_policy(method, preset, meta)
    try:
        budget = cfg["memory_gb"]
        train_windows = PolicySampler(store, train_episodes, model.spec, cfg["seed"] + 7919 * rank, budget, cfg["batch"])
        valid_windows = PolicySampler(store, valid_episodes, model.spec, cfg["seed"] + 1, budget, cfg["batch"])
    except KeyError as exc:
        store.close()
        raise TfsError(f"{store_path} lacks {exc.args[0]}: collect with RGB or rebuild the store") from None
    if not (resume and Run(out).exists):       # a fresh run (`--resume` with nothing to resume included) fits them
        model.fit_data(train_windows)
        if model.pose_probe is not None:
            model.pose_probe.fit(*label_statistics(train_windows.data["pose_targets"], train_windows.data["pose_present"]))
    dev = pick_device(device)
    model.to(dev)
    ema = make_ema(model, cfg["ema"])
    config = {"model": method, "preset": {k: preset[k] for k in ("policy", "wm", "train_policy", "baselines")
                                          if k in preset}, "meta": meta, "sim": preset["sim"]}

    def step_loss(step: int):
        batch = {n: v.to(dev) for n, v in train_windows.batch(step, cfg["batch"]).items()}
        seed = cfg["seed"] * 1_000_003 + step
        torch.manual_seed(seed)                # augmentation draws from the global stream: a function of the step
        return model.training_loss(batch, torch.Generator(device=dev).manual_seed(seed))

    def validate() -> dict:
        metrics = action_error(ema.module, valid_windows, cfg["val_batches"], cfg["batch"], dev, 4242)
        if ema.module.pose_probe is not None:
            metrics["pose_mm"] = pose_error(ema.module, valid_windows, cfg["val_batches"], cfg["batch"], dev)
        return metrics

    try:                                   # the samplers read the store's next blocks above the memory budget
        train(model, step_loss, validate, cfg, Run(out), config, resume, dev, on_step, ema)
        return validate(), ema.module
    finally:
        store.close()
