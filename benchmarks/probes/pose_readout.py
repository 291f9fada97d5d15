"""How well does a trained policy's camera encoder say where the objects are? Runs the encoder of each given run
folder (eval mode: the centre crop the policy acts on) on frames of its setting's training and held-out episodes,
fits a ridge regression from its features to the objects' poses in the TCP's frame (the pose probe's labels,
`tfs_cli.train.features.pose_targets`, learnt channels only) on the training frames, and prints the held-out mean
position error in mm and the error of each object's x axis in degrees (for the reader and the socket: the yaw that
says where the slot or the channels run). A run trained with `policy.vision.pose_weight` also has its own probe's error printed (its
MLP head, the figure its validation logs). Same frames for every run of one setting, so the rows compare.

    python benchmarks/probes/pose_readout.py RUN [RUN ...] --store data/store.h5 [--frames 6000] [--json out.json]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch

from tfs_cli.atomic import write_json
from tfs_cli.checkpoints import read_config
from tfs_cli.data.store import TrainingStore
from tfs_cli.inputs import POSE_CHANNELS, POSE_OBJECTS, position_error_mm
from tfs_cli.methods.load import load_policy
from tfs_cli.train.features import label_statistics, object_poses, pose_targets
from tfs_cli.train.policy import episode_split
from tfs_cli.train.vision import read_frames, spread_rows

RIDGE = 1e-3          # ridge penalty, relative to the mean feature variance


@torch.no_grad()
def features(encoder, frames: np.ndarray) -> np.ndarray:
    return np.concatenate([encoder(torch.from_numpy(frames[i: i + 256])).numpy() for i in range(0, len(frames), 256)])


def readout(train_x, train_y, valid_x, valid_y, valid_present, learnt) -> tuple[float, float]:
    """Held-out mean position error (mm) and rotation error (deg, the angle between the object's predicted and true
    x axis in the TCP's frame) of a ridge regression x → the labels, over the present objects whose position
    (rotation) is learnt (a channel that does not vary, the held tool's, counts as known)."""
    mean, scale = train_x.mean(0), train_x.std(0) + 1e-6
    a, b = (train_x - mean) / scale, (valid_x - mean) / scale
    a, b = np.c_[a, np.ones(len(a))], np.c_[b, np.ones(len(b))]
    weights = np.linalg.solve(a.T @ a + RIDGE * len(a) * np.eye(a.shape[1]), a.T @ train_y)
    return errors(np.where(learnt, b @ weights, valid_y), valid_y, valid_present & learnt)


def errors(guess: np.ndarray, truth: np.ndarray, counted: np.ndarray) -> tuple[float, float]:
    """Mean position error (mm) and x-axis angle error (deg) over the counted objects of (N, 9·objects) labels."""
    shape = (len(truth), POSE_OBJECTS, POSE_CHANNELS)
    guess, truth, counted = guess.reshape(shape), truth.reshape(shape), counted.reshape(shape)
    millimetres = position_error_mm(guess, truth, counted)
    turned = counted[..., 3:6].any(-1)
    axis = guess[..., 3:6] / np.linalg.norm(guess[..., 3:6], axis=-1, keepdims=True).clip(1e-9)
    cosine = (axis * truth[..., 3:6]).sum(-1).clip(-1, 1)
    degrees = np.degrees(np.arccos(cosine))[turned].mean() if turned.any() else float("nan")
    return float(millimetres), float(degrees)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=Path)
    parser.add_argument("--store", type=Path, required=True)
    parser.add_argument("--frames", type=int, default=6000, help="training frames (held-out: a third of it)")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    torch.set_num_threads(1)
    poses = object_poses(args.store)
    cache: dict[str, tuple] = {}
    rows = []
    for run in args.runs:
        tasks = read_config(run)["meta"]["tasks"]
        key = ",".join(tasks)
        if key not in cache:
            store = TrainingStore(args.store)
            train, valid = episode_split(store, tasks)
            picked = spread_rows(store, train, args.frames), spread_rows(store, valid, args.frames // 3)
            states = store.dataset("frames/obs/state")
            data = [(read_frames(store, r), pose_targets(poses[r], states[r])) for r in picked]
            store.close()
            _, _, learnt = label_statistics(*data[0][1])
            cache[key] = (data, learnt.astype(bool))
        (train_frames, (train_y, _)), (valid_frames, (valid_y, valid_present)) = cache[key][0]
        learnt = cache[key][1]
        policy = load_policy(run)
        model = policy.model
        encoder = model.camera_encoder().eval()
        train_x, valid_x = features(encoder, train_frames), features(encoder, valid_frames)
        millimetres, degrees = readout(train_x, train_y, valid_x, valid_y, valid_present, learnt)
        row = {"run": str(run), "tasks": tasks, "features": int(train_x.shape[1]), "ridge_mm": millimetres,
               "ridge_deg": degrees}
        if model.pose_probe is not None:
            row["probe_mm"] = model.pose_probe.position_error_mm(torch.from_numpy(valid_x), torch.from_numpy(valid_y),
                                                                 torch.from_numpy(valid_present.astype(np.float32)))
        rows.append(row)
        print(f"{run}: {key}, {row['features']} features, ridge read-out {millimetres:.1f} mm, {degrees:.1f} deg held out"
              + (f", its own probe {row['probe_mm']:.1f} mm" if "probe_mm" in row else ""))
    if args.json:
        write_json(args.json, rows)


if __name__ == "__main__":
    main()
