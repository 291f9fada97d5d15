"""Where a policy goes against the expert on the same seed: the TCP's x, y, z (mm) and the completion over
time for the scripted expert and one or more trained runs, through the bench's own rollout (one trial each).

    python benchmarks/probes/trajectory_probe.py wiping 300000 runs/policy/dp_tf/wiping [RUN ...] --out traj.png

On Wiping it showed the learned policies sweeping the vase's arc (y, z) like the expert but 55–140 mm off
along the vase's axis (x), where the marked strip is not: a contact made in the wrong place scores nothing
(docs/results.md).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from tfs_cli.bench.expert import ExpertPolicy
from tfs_cli.bench.rollout import CameraPool, run_trials
from tfs_cli.config import load_preset
from tfs_cli.methods.load import load_policy
from tfs_cli.plots import plt, save_figure
from tfs_cli.sim.tasks.spec import load_task_spec


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("setting")
    parser.add_argument("seed", type=int)
    parser.add_argument("runs", type=Path, nargs="+")
    parser.add_argument("--preset", default="cpu")
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()
    sim = load_preset(args.preset)["sim"]
    spec = load_task_spec(args.setting)
    cameras = CameraPool(sim["camera"]["width"], sim["camera"]["height"])
    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    for name, policy in [("expert", ExpertPolicy(sim["rates"]["frame_hz"]))] + [
            (f"{run.parent.name}/{run.name}", load_policy(run)) for run in args.runs]:
        found = []
        run_trials(policy, spec, sim, [(0, args.seed)], found.append, cameras, keep_frames=True)
        outcome = found[0]
        position, progress = outcome.episode.arrays["obs/state"][:, :3], outcome.episode.arrays["privileged/progress"]
        seconds = np.arange(len(position)) / sim["rates"]["frame_hz"]
        for axis in range(3):
            axes[axis].plot(seconds, 1000 * position[:, axis], label=name, lw=1.8 if name == "expert" else 1.1)
        axes[3].plot(seconds, 100 * progress, label=f"{name}: {100 * outcome.result.score:.0f}%")
        print(f"{name}: score {outcome.result.score:.3f}, {outcome.result.failure or 'success'}, {outcome.frames} frames")
    for axis, label in enumerate(("TCP x (mm)", "TCP y (mm)", "TCP z (mm)", "completion (%)")):
        axes[axis].set_ylabel(label)
    axes[0].legend(fontsize=7)
    axes[3].legend(fontsize=7)
    axes[3].set_xlabel("time (s)")
    fig.suptitle(f"{args.setting}, seed {args.seed}", fontsize=10)
    save_figure(fig, args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
