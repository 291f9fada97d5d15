"""Training throughput of TacForceWM and how much faster the data loader is than a step.

    python benchmarks/performance/wm_training.py STORE.h5 [--preset cpu] [--steps 20]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import torch

from tfs_cli.config import load_preset
from tfs_cli.data.store import TrainingStore
from tfs_cli.nets.wm import TacForceWM
from tfs_cli.train.windows import WindowSampler
from tfs_cli.train.wm import window_streams


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("store", type=Path)
    parser.add_argument("--preset", default="cpu")
    parser.add_argument("--steps", type=int, default=20)
    args = parser.parse_args()
    preset = load_preset(args.preset)
    wm_cfg, cfg = preset["wm"], preset["train_wm"]
    store = TrainingStore(args.store)
    sampler = WindowSampler(store, "train", wm_cfg["horizon"] + wm_cfg["offset"],
                            window_streams("wrench"), 0)
    model = TacForceWM(wm_cfg)
    optimizer = torch.optim.AdamW(model.parameters(), lr=cfg["lr"])
    loads, steps = [], []
    for k in range(args.steps):
        start = time.perf_counter()
        batch = sampler.batch(k, cfg["batch"])
        loaded = time.perf_counter()
        loss, _ = model.loss(batch, cfg["lambda_dyn"], cfg["lambda_sig"], cfg["slices"], torch.Generator().manual_seed(k))
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        loads.append(loaded - start)
        steps.append(time.perf_counter() - loaded)
    load, step = statistics.median(loads[2:]), statistics.median(steps[2:])
    print(f"preset {args.preset}, batch {cfg['batch']}, window {wm_cfg['horizon'] + wm_cfg['offset']} frames, "
          f"{torch.get_num_threads()} threads")
    print(f"training step {1000 * step:.0f} ms → {cfg['batch'] / step:.0f} windows/s; "
          f"loader {1000 * load:.1f} ms per batch ({step / load:.0f}x faster than the step)")


if __name__ == "__main__":
    main()
