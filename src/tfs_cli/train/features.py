"""Frozen vision features cached in the training store: features/vision/<name> (N, out_dim) float32, one
row per frame of frames/obs/rgb, so policy trainers need not run the encoder each step."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import h5py
import numpy as np
import torch

from tfs_cli.errors import TfsError, file_error
from tfs_cli.inputs import POSE_CHANNELS, POSE_OBJECTS, POSES_KEY
from tfs_cli.nets.vision import VisionEncoder
from tfs_cli.sim.actions import tcp_pose

POSITION_FLOOR, ROTATION_FLOOR = 1e-3, 1e-2   # m, and rotation-matrix units: the std below which a channel is not a label


def _open(store_path: Path, mode: str) -> h5py.File:
    try:
        return h5py.File(store_path, mode)
    except OSError as exc:
        if mode != "r" and (error := file_error(exc, store_path)) is not None:    # a read-only store or folder
            raise error from None
        raise TfsError(f"{store_path} is not a readable training store ({exc.__class__.__name__}): rebuild it "
                       "with `tfs convert ... --to store`") from None


def has_features(store_path: Path, key: str) -> bool:
    """Whether the store holds the complete cached features `features/<key>` (e.g. "vision/dinov2_small")."""
    with _open(store_path, "r") as f:
        return f"features/{key}" in f


@torch.no_grad()
def cache_vision_features(store_path: Path, encoder: VisionEncoder, name: str, batch: int = 64,
                          progress: Callable[[int], None] | None = None) -> None:
    """Write `encoder`'s eval-mode output for every frames/obs/rgb row as features/vision/<name> (N, out_dim)
    float32, with attrs encoder (its name) and out_dim. The dataset is filled under a temporary name and
    renamed when complete, so readers never see half of it. `progress(rows_done)` follows each batch."""
    device = encoder.scale.device
    was_training = encoder.training
    encoder.eval()
    try:
        with _open(store_path, "a") as f:
            if "frames/obs/rgb" not in f:
                raise TfsError(f"{store_path} has no RGB stream: collect the datasets with RGB and rebuild the store")
            rgb = f["frames/obs/rgb"]
            n = rgb.shape[0]
            group = f.require_group("features/vision")
            temporary = f"{name}.tmp"
            if temporary in group:
                del group[temporary]
            staging = group.create_dataset(temporary, shape=(n, encoder.out_dim), dtype=np.float32,
                                           chunks=(min(max(n, 1), 1024), encoder.out_dim), compression="lzf")
            for start in range(0, n, batch):
                images = torch.from_numpy(rgb[start: start + batch]).to(device)
                staging[start: start + len(images)] = encoder(images).float().cpu().numpy()
                if progress is not None:
                    progress(start + len(images))
            staging.attrs.update({"encoder": encoder.name, "out_dim": encoder.out_dim})
            if name in group:
                del group[name]
            group.move(temporary, name)
    finally:
        encoder.train(was_training)


def _episode_file(store_path: Path, source: str, seed: int) -> Path:
    """The episode file of `seed` in dataset folder `source` (as convert was given it: from the working folder,
    else beside the store's folder)."""
    name = Path("episodes") / f"episode_{seed:06d}.h5"
    for folder in (Path(source), store_path.parent.parent / source, store_path.parent / Path(source).name):
        if (folder / name).exists():
            return folder / name
    raise TfsError(f"{source}/{name} (an episode of {store_path}) is not there: the privileged poses are read from "
                   "the datasets the store was converted from; run from the folder convert ran in")


def object_poses(store_path: Path) -> np.ndarray:
    """(N, 7·POSE_OBJECTS) float32: every store frame's privileged poses (`Task.privileged_from` of its episode
    file's privileged/object_poses and task parameters: position m, quaternion wxyz per slot, `POSE_OBJECTS`
    slots, unused ones zero), read from the dataset folders the store was converted from."""
    import json

    from tfs_cli.sim.registry import TASK_TYPES

    with _open(store_path, "r") as f:
        sources, episodes = json.loads(f.attrs["sources"]), f["episodes"]
        poses = np.zeros((f["frames/obs/state"].shape[0], 7 * POSE_OBJECTS), np.float32)
        for start, length, seed, source in zip(episodes["start"][:], episodes["length"][:], episodes["seed"][:],
                                               episodes["source"][:], strict=True):
            with h5py.File(_episode_file(store_path, sources[source], int(seed)), "r") as episode:
                task = TASK_TYPES[str(episode.attrs["task_type"])][0]
                objects = task.privileged_from(episode["privileged/object_poses"][:],
                                               json.loads(episode.attrs["task_params"]))
            poses[start: start + length, : 7 * objects.shape[1]] = objects.reshape(len(objects), -1)[:length]
    return poses


def save_object_poses(store_path: Path, path: Path) -> None:
    """Write `object_poses` of every store frame to its own HDF5 file `path` (dataset `poses`, the layout of
    POSES_KEY), under a temporary name renamed when complete: the pose probe's labels live in the run folder, so
    trainings side by side never write into the store they all read."""
    from tfs_cli.atomic import atomic_path

    poses = object_poses(store_path)
    with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
        f.create_dataset(Path(POSES_KEY).name, data=poses, chunks=(min(len(poses), 4096), poses.shape[1]),
                         compression="lzf")


def cache_object_poses(store_path: Path) -> None:
    """Write `object_poses` of every frame as POSES_KEY (N, 7·POSE_OBJECTS) float32, filled under a temporary
    name and renamed when complete. Only the privileged reference row reads them."""
    poses = object_poses(store_path)
    with _open(store_path, "a") as f:
        group, name = f.require_group(str(Path(POSES_KEY).parent)), Path(POSES_KEY).name
        if f"{name}.tmp" in group:
            del group[f"{name}.tmp"]
        group.create_dataset(f"{name}.tmp", data=poses, chunks=(min(len(poses), 4096), poses.shape[1]), compression="lzf")
        if name in group:
            del group[name]
        group.move(f"{name}.tmp", name)


def pose_targets(poses: np.ndarray, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Privileged poses (N, 7·POSE_OBJECTS) and proprio states (N, 17) → each slot's position (m) and rotation
    columns in the TCP's frame, (N, 9·POSE_OBJECTS) float32, and whether each channel's slot is present (a zero
    quaternion marks an unused one), same shape, bool."""
    import mujoco

    tcp, rot = tcp_pose(state)
    slots = poses.reshape(len(poses), POSE_OBJECTS, 7).astype(float)
    present = np.abs(slots[..., 3:]).sum(-1) > 0
    mats = np.zeros((len(poses), POSE_OBJECTS, 9))
    for (i, k) in zip(*np.nonzero(present), strict=True):
        mujoco.mju_quat2Mat(mats[i, k], slots[i, k, 3:] / np.linalg.norm(slots[i, k, 3:]))
    local = np.swapaxes(rot, -1, -2)[:, None]                                  # R_tcpᵀ, (N, 1, 3, 3)
    position = (local @ (slots[..., :3] - tcp[:, None])[..., None])[..., 0]
    columns = (local @ mats.reshape(-1, POSE_OBJECTS, 3, 3))[..., :2].swapaxes(-1, -2).reshape(len(poses), POSE_OBJECTS, 6)
    targets = np.concatenate([position, columns], -1) * present[..., None]
    return targets.reshape(len(poses), -1).astype(np.float32), np.repeat(present, POSE_CHANNELS, axis=1)


def label_statistics(targets: np.ndarray, present: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pose labels (N, C) and their present mask → per channel the mean and std over the present rows, and
    whether it is learnt (float 0/1): a channel that varies less than its floor (a held tool's pose in the hand)
    is not, so its jitter is not learnt at unit scale; its std is then 1."""
    counts = present.sum(0)
    mean = np.where(counts > 0, (targets * present).sum(0) / np.maximum(counts, 1), 0.0)
    std = np.sqrt(np.where(counts > 0, ((targets - mean) ** 2 * present).sum(0) / np.maximum(counts, 1), 0.0))
    floor = np.tile(np.r_[np.full(3, POSITION_FLOOR), np.full(6, ROTATION_FLOOR)], POSE_OBJECTS)
    learnt = std > floor
    return mean.astype(np.float32), np.where(learnt, std, 1.0).astype(np.float32), learnt.astype(np.float32)
