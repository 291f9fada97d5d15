"""Can the wrist view localise the Locking socket? Regresses the bulb's horizontal offset from the
socket axis (dx, dy in mm, from the episodes' privileged object poses) from single wrist images of
the approach, with the policies' own trained encoder (the preset's `policy.vision`: small_cnn with
spatial-softmax pooling and random crops at the cpu preset) from scratch, and prints the R² and
RMSE on held-out episodes. A high R² says the image holds the socket's position, so a policy that
misses the socket fails to use it rather than to see it.

    python benchmarks/probes/locking_vision_probe.py data/locking [--frames 45] [--steps 1500]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import h5py
import numpy as np
import torch

from tfs_cli.config import load_preset
from tfs_cli.nets.vision import make_vision_encoder

SCALE_MM = 10.0      # regression targets in cm, so they are of order one


def load(folder: Path, frames: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """RGB (N, H, W, 3), offset (N, 2) mm and episode index (N,) of each demo's first `frames` frames."""
    images, offsets, episode = [], [], []
    for index, path in enumerate(sorted((folder / "episodes").glob("*.h5"))):
        with h5py.File(path, "r") as f:
            poses = f["privileged/object_poses"][:frames]          # (T, 2, 7): socket, bulb
            images.append(f["obs/rgb"][:frames])
            offsets.append(1000.0 * (poses[:, 1, :2] - poses[:, 0, :2]))
            episode += [index] * len(poses)
    return np.concatenate(images), np.concatenate(offsets).astype(np.float32), np.array(episode)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("data", type=Path, help="a Locking dataset folder (tfs collect --task locking)")
    parser.add_argument("--frames", type=int, default=45, help="first frames of each episode (the approach)")
    parser.add_argument("--steps", type=int, default=1500)
    parser.add_argument("--valid", type=float, default=0.15, help="fraction of episodes held out")
    parser.add_argument("--preset", default="cpu")
    args = parser.parse_args()
    torch.manual_seed(0)
    images, offsets, episode = load(args.data, args.frames)
    held_out = episode >= round((1 - args.valid) * (episode.max() + 1))
    cfg = load_preset(args.preset)["policy"]["vision"]
    encoder = make_vision_encoder(cfg)
    head = torch.nn.Sequential(torch.nn.GELU(), torch.nn.Linear(encoder.out_dim, 2))
    optimiser = torch.optim.AdamW([*encoder.parameters(), *head.parameters()], lr=1e-3)
    x, y = torch.from_numpy(images[~held_out]), torch.from_numpy(offsets[~held_out] / SCALE_MM)
    start = time.perf_counter()
    encoder.train()
    for _ in range(args.steps):
        batch = torch.randint(0, len(x), (64,))
        loss = (head(encoder(x[batch])) - y[batch]).square().mean()
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
    encoder.eval()
    with torch.no_grad():
        predicted = head(encoder(torch.from_numpy(images[held_out]))).numpy() * SCALE_MM
    truth = offsets[held_out]
    error = predicted - truth
    r2 = 1 - (error ** 2).mean(0) / truth.var(0)
    print(f"{cfg['name']} ({cfg.get('pool', 'avg')}), {args.steps} steps in {time.perf_counter() - start:.0f} s; "
          f"{int(held_out.sum())} held-out images of {len(set(episode[held_out]))} episodes, "
          f"offset std {truth.std(0).round(1)} mm")
    print(f"held-out R² dx {r2[0]:.3f}, dy {r2[1]:.3f}; RMSE {np.sqrt((error ** 2).mean(0)).round(2)} mm")


if __name__ == "__main__":
    main()
