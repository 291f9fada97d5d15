"""Does a trained policy reproduce the demonstrated actions on the demonstrations themselves?
Feeds a run the observations of recorded episodes frame by frame (open loop: the robot follows
the demo, not the policy), re-planning every frame, and compares the action it would execute at
each frame with the demonstrated one over the first `--frames` frames: per translation axis the
correlation and the RMS error in mm, with the sampler's noise and with zero noise (the chunk the
sampler maps zero noise to, close to the conditional mean). Noise-driven lateral actions with no
correlation mean the policy has not learned to read where to go. Last, the image sensitivity: the
RMS change (mm) of the zero-noise actions when each episode is shown the images of the next
listed one — zero for a policy that ignores its camera.

    python benchmarks/probes/openloop_probe.py runs/policy/dp/locking data/locking --episodes 0,6,54 [--frames 60]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import h5py
import numpy as np
import torch

from tfs_cli.methods.load import load_policy


def actions_on(policy, path: Path, frames: int, zero_noise: bool, images: Path | None = None
               ) -> tuple[np.ndarray, np.ndarray]:
    """The policy's executed actions and the demo's (frames, 7) on episode file `path` (with the
    RGB of episode file `images` instead, when given)."""
    with h5py.File(path, "r") as f:
        frames = min(frames, len(f["action"]))
        observation = {"rgb": f["obs/rgb"][:frames], "state": f["obs/state"][:frames],
                       "tactile": f["obs/tactile"][:frames].astype(np.float32),
                       "wrench": f["obs/wrench"][:4 * frames].reshape(frames, 4, 6)}
        demo = f["action"][:frames]
    if images is not None:
        with h5py.File(images, "r") as f:
            frames = min(frames, len(f["obs/rgb"]))
            observation = {k: v[:frames] for k, v in observation.items()} | {"rgb": f["obs/rgb"][:frames]}
            demo = demo[:frames]
    policy.reset([0])
    policy.execute = 1                                  # re-plan at every frame: each action is a chunk's first
    if zero_noise:
        policy.noise = lambda: torch.zeros(1, policy.spec.actions, 7)
    executed = [policy.act({k: v[t: t + 1] for k, v in observation.items()})[0] for t in range(frames)]
    return np.array(executed), demo


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a `tfs train policy` run folder")
    parser.add_argument("data", type=Path, help="a dataset folder of the run's task (tfs collect)")
    parser.add_argument("--episodes", default="0,1,2", help="comma-separated indices into the sorted episode files")
    parser.add_argument("--frames", type=int, default=60, help="first frames of each episode")
    args = parser.parse_args()
    files = sorted((args.data / "episodes").glob("*.h5"))
    print(f"{args.run}: correlation (x, y, z) and RMS error (mm) of the executed actions against the demo's")
    episodes = [int(k) for k in args.episodes.split(",")]
    for index, other in zip(episodes, episodes[1:] + episodes[:1], strict=True):
        for zero in (False, True):
            executed, demo = actions_on(load_policy(args.run), files[index], args.frames, zero)
            corr = [np.corrcoef(executed[:, i], demo[:, i])[0, 1] for i in range(3)]
            rms = 1000 * np.sqrt(((executed[:, :3] - demo[:, :3]) ** 2).mean(0))
            print(f"  episode {index:3d} {'zero noise' if zero else 'sampled   '}: corr {np.round(corr, 2)}, "
                  f"RMS {np.round(rms, 1)} mm (demo std {np.round(1000 * demo[:, :3].std(0), 1)})")
        swapped, _ = actions_on(load_policy(args.run), files[index], args.frames, True, files[other])
        change = 1000 * np.sqrt(((swapped[:, :3] - executed[: len(swapped), :3]) ** 2).mean(0))
        print(f"  episode {index:3d} with episode {other}'s images: zero-noise actions change by "
              f"{np.round(change, 2)} mm RMS")


if __name__ == "__main__":
    main()
