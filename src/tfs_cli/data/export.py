"""Exports to the field's formats: robomimic HDF5 and the Diffusion Policy zarr replay buffer.

Both read the episode files directly (one at a time) and write under a temporary name that is
renamed when complete; the next run removes the temporary a killed one left. What each holds
is documented in docs/data.md.
"""

from __future__ import annotations

import glob
import json
import shutil
from collections.abc import Callable
from pathlib import Path

import h5py
import numpy as np

from tfs_cli.atomic import atomic_path, h5_writer, remove_stale
from tfs_cli.data.episode import read_episode
from tfs_cli.data.store import episode_files, valid_episodes

LOW_DIM = {"robot0_eef_pos": slice(0, 3), "robot0_eef_rot6d": slice(3, 9), "robot0_gripper_width": slice(9, 10),
           "robot0_joint_pos": slice(10, 17)}


def _episodes(sources: list[Path]):
    for source in sources:
        for path in episode_files(source):
            episode = read_episode(path)
            episode.arrays["obs/wrench"] = episode.arrays["obs/wrench"].reshape(episode.frames, -1, 6)
            yield path, episode


def export_robomimic(sources: list[Path], out: Path, valid_ratio: float = 0.1, seed: int = 0,
                     progress: Callable[[], None] | None = None) -> dict:
    """robomimic layout: data/demo_<i> (actions in [−1, 1], rewards, dones, states, obs/*), masks."""
    files = [p for s in sources for p in episode_files(s)]
    low, high = np.full(7, np.inf), np.full(7, -np.inf)
    for path in files:                                 # the action range first, for the scaling
        with h5py.File(path, "r") as f:
            actions = f["action"][()]
        low, high = np.minimum(low, actions.min(0)), np.maximum(high, actions.max(0))
    span = np.where(high > low, high - low, 1.0)
    valid = valid_episodes(len(files), valid_ratio, np.random.default_rng(seed))
    total, names = 0, {"train": [], "valid": []}
    remove_stale(out.parent.glob(f".{glob.escape(out.name)}.*.tmp{out.suffix}"))    # of a killed run
    with atomic_path(out) as tmp, h5_writer(tmp) as f:
        data = f.create_group("data")
        for index, (_, episode) in enumerate(_episodes(sources)):
            arrays, n = episode.arrays, episode.frames
            demo = data.create_group(f"demo_{index}")
            demo.attrs["num_samples"] = n
            demo["actions"] = (2 * (arrays["action"] - low) / span - 1).astype(np.float32)
            rewards = np.zeros(n, np.float32)
            rewards[-1] = float(episode.attrs.get("success", False))
            demo["rewards"] = rewards
            dones = np.zeros(n, np.int64)
            dones[-1] = 1
            demo["dones"] = dones
            # not replayable simulator states (robomimic's are robosuite's): robot state and object poses
            poses = arrays.get("privileged/object_poses", np.zeros((n, 0, 7)))
            demo["states"] = np.concatenate([arrays["obs/state"], poses.reshape(n, -1)], 1)
            obs = demo.create_group("obs")
            for name, part in LOW_DIM.items():
                obs[name] = arrays["obs/state"][:, part]
            obs["state"] = arrays["obs/state"]
            obs["tactile"] = arrays["obs/tactile"]
            obs["wrench"] = arrays["obs/wrench"]
            if "obs/rgb" in arrays:
                obs.create_dataset("wrist_image", data=arrays["obs/rgb"], chunks=(1,) + arrays["obs/rgb"].shape[1:],
                                   compression="gzip", compression_opts=4)
            demo.attrs["tfs_task"], demo.attrs["tfs_seed"] = str(episode.attrs.get("task")), int(episode.attrs.get("seed", -1))
            names["valid" if index in valid else "train"].append(f"demo_{index}")
            total += n
            if progress is not None:
                progress()
        data.attrs["total"] = total
        data.attrs["env_args"] = json.dumps({"env_name": f"tfs/{demo.attrs['tfs_task']}", "type": 0,
                                             "env_kwargs": {"note": "tfs simulation; not a robosuite environment"}})
        data.attrs["action_scale"] = json.dumps({"min": low.tolist(), "max": high.tolist(),
                                                 "mapping": "a_scaled = 2 (a - min) / (max - min) - 1"})
        for name, demos in names.items():
            f[f"mask/{name}"] = np.array([d.encode() for d in demos], dtype="S")
    return {"demos": len(files), "samples": total, "valid": len(names["valid"])}


def export_zarr(sources: list[Path], out: Path, progress: Callable[[], None] | None = None) -> dict:
    """Diffusion Policy replay buffer: data/<key> with all steps concatenated, meta/episode_ends."""
    import zarr

    tmp = out.with_name(f".{out.name}.tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    root = zarr.open_group(str(tmp), mode="w", zarr_format=2)
    keys = {"img": "obs/rgb", "state": "obs/state", "action": "action", "tactile": "obs/tactile", "wrench": "obs/wrench"}
    arrays: dict[str, zarr.Array] = {}
    ends, total = [], 0
    try:
        for _, episode in _episodes(sources):
            n = episode.frames
            for name, key in keys.items():
                if key not in episode.arrays:
                    continue
                data = episode.arrays[key]
                if name not in arrays:
                    chunks = (1,) + data.shape[1:] if name == "img" else (min(256, n),) + data.shape[1:]
                    arrays[name] = root.create_array(f"data/{name}", shape=(0,) + data.shape[1:], dtype=data.dtype,
                                                     chunks=chunks)
                arrays[name].resize((total + n,) + data.shape[1:])
                arrays[name][total: total + n] = data
            total += n
            ends.append(total)
            if progress is not None:
                progress()
        root.create_array("meta/episode_ends", data=np.asarray(ends, dtype=np.int64))
        shutil.rmtree(out, ignore_errors=True)
        tmp.rename(out)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return {"episodes": len(ends), "steps": total}
