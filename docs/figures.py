"""Regenerate the pictures in docs/img from the code: `make docs-figures`.

The cell and task renders come from `tfs sim render`, the probe figure from `tfs sim probe`,
and one tactile map per task from an expert episode (the frame with the most shear).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

from tfs_cli.config import load_preset  # noqa: E402
from tfs_cli.plots import tactile_pair  # noqa: E402
from tfs_cli.sim.episode import Recorder  # noqa: E402
from tfs_cli.sim.tasks.spec import load_task_spec  # noqa: E402

IMG = Path(__file__).parent / "img"
TASKS = ["wiping", "swiping", "locking", "insertion", "adjustment", "primitives"]


def tfs(*args: str) -> None:
    subprocess.run([sys.executable, "-m", "tfs_cli", *args], check=True)


def main() -> None:
    IMG.mkdir(exist_ok=True)
    tfs("sim", "render", "--out", str(IMG / "cell.png"))
    tfs("sim", "probe", "--out", str(IMG / "probe_run"))
    (IMG / "probe_run" / "probe.png").replace(IMG / "probe.png")
    for leftover in (IMG / "probe_run").iterdir():
        leftover.unlink()
    (IMG / "probe_run").rmdir()
    sim_cfg = load_preset("cpu")["sim"]
    for task in TASKS:
        tfs("sim", "render", "--task", task, "--seed", "3", "--out", str(IMG / f"task_{task}.png"))
        episode = Recorder(load_task_spec(task), sim_cfg, rgb=False).record(1)
        tactile = episode.arrays["obs/tactile"]
        shear = np.linalg.norm(tactile[..., :2], axis=-1).sum(axis=(1, 2, 3))
        k = int(np.argmax(shear))
        tactile_pair(tactile[k], f"{task}, seed 1, t = {k / 30:.2f} s", IMG / f"tactile_{task}.png")


if __name__ == "__main__":
    main()
