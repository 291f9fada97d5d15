"""World-model training on a store larger than the memory budget: peak memory and loader speed.

    python benchmarks/performance/store_budget.py [--gb 3] [--budget-gb 1] [--steps 40] [--out out/budget]

Writes a synthetic training store (the store's layout, lzf chunks; tactile fields of smooth random
blobs, wrench and state noise) of about `--gb` GiB of training streams, then trains the `cpu`
world model on it with `train_wm.memory_gb` = `--budget-gb` for `--steps` steps on one thread:
the training windows are read in blocks of episodes (`tfs_cli.train.blocks`). Prints the peak
resident memory of the process (before the store is read and at the end), the loader's time per
batch — block reads included, amortised over the batches a block serves — against the step's,
and the blocks read.
"""

from __future__ import annotations

import argparse
import json
import resource
import time
from pathlib import Path

import h5py
import numpy as np
import torch

from tfs_cli.config import load_preset
from tfs_cli.data.store import STORE_SCHEMA, TrainingStore
from tfs_cli.nets.wm import TacForceWM
from tfs_cli.train.blocks import GB
from tfs_cli.train.windows import WindowSampler
from tfs_cli.train.wm import window_streams

FRAMES = 450                     # frames per synthetic episode (15 s at 30 Hz)


def peak_gb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 / GB


def write_store(path: Path, gigabytes: float, seed: int = 0) -> int:
    """A synthetic store of about `gigabytes` GiB of tactile, wrench and state; returns its episodes."""
    per_frame = 2 * 35 * 20 * 3 * 4 + 4 * 6 * 4 + 17 * 4
    episodes = max(2, int(gigabytes * GB / per_frame / FRAMES))
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:35, 0:20]
    with h5py.File(path, "w") as f:
        tactile = f.create_dataset("frames/obs/tactile", (episodes * FRAMES, 2, 35, 20, 3), np.float32,
                                   chunks=(64, 2, 35, 20, 3), compression="lzf")
        wrench = f.create_dataset("frames/obs/wrench", (episodes * FRAMES, 4, 6), np.float32, chunks=(64, 4, 6),
                                  compression="lzf")
        state = f.create_dataset("frames/obs/state", (episodes * FRAMES, 17), np.float32, chunks=(64, 17),
                                 compression="lzf")
        for e in range(episodes):
            centre = rng.uniform([5, 3], [30, 17], size=(FRAMES, 1, 1, 2))
            depth = np.abs(np.sin(np.linspace(0, 3, FRAMES)))[:, None, None]
            blob = depth * np.exp(-((yy - centre[..., 0]) ** 2 + (xx - centre[..., 1]) ** 2) / 8.0)   # (T, 35, 20)
            field = np.stack([0.1 * blob, 0.1 * blob, blob], -1)[:, None].repeat(2, 1).astype(np.float32)
            rows = slice(e * FRAMES, (e + 1) * FRAMES)
            tactile[rows] = field
            wrench[rows] = rng.normal(0, 1, (FRAMES, 4, 6))
            state[rows] = rng.normal(0, 1, (FRAMES, 17))
        table = {"start": np.arange(episodes) * FRAMES, "length": np.full(episodes, FRAMES),
                 "seed": np.arange(episodes), "source": np.zeros(episodes, int), "success": np.ones(episodes, bool),
                 "score": np.ones(episodes), "split": np.zeros(episodes, int)}
        for name, values in table.items():
            f[f"episodes/{name}"] = values
        f.attrs.update({"schema_version": STORE_SCHEMA, "episode_schema": 2, "sources": json.dumps(["synthetic"]),
                        "tasks": json.dumps(["primitives"]), "valid_ratio": 0.0, "split_seed": 0})
    return episodes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gb", type=float, default=3.0)
    parser.add_argument("--budget-gb", type=float, default=1.0)
    parser.add_argument("--steps", type=int, default=40)
    parser.add_argument("--out", type=Path, default=Path("out/budget"))
    args = parser.parse_args()
    torch.set_num_threads(1)
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "store.h5"
    if not path.exists():
        start = time.perf_counter()
        episodes = write_store(path, args.gb)
        print(f"wrote {path}: {episodes} episodes of {FRAMES} frames in {time.perf_counter() - start:.0f} s")
    preset = load_preset("cpu", [f"train_wm.memory_gb={args.budget_gb}"])
    wm_cfg, cfg = preset["wm"], preset["train_wm"]
    store = TrainingStore(path)
    streams = sum(store.file[k].nbytes for k in window_streams("wrench")) / GB
    before = peak_gb()
    length = wm_cfg["horizon"] + wm_cfg["offset"]
    start = time.perf_counter()
    sampler = WindowSampler(store, "train", length, window_streams("wrench"), 0,
                            cfg["memory_gb"], cfg["batch"])
    first_block = time.perf_counter() - start
    model = TacForceWM(wm_cfg)
    optimizer = torch.optim.AdamW(model.parameters(), lr=cfg["lr"])
    per_block = sampler.blocks.batches_per_block
    jump = max(1, per_block // 4)                    # batch indices k·jump: a new block every ~4 steps
    reads, gathers, steps = [first_block], [], []
    for k in range(args.steps):
        start, current = time.perf_counter(), sampler.current
        batch = sampler.batch(k * jump, cfg["batch"])
        loaded = time.perf_counter()
        (reads if sampler.current != current else gathers).append(loaded - start)
        loss, _ = model.loss(batch, cfg["lambda_dyn"], cfg["lambda_sig"], cfg["slices"], torch.Generator().manual_seed(k))
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        steps.append(time.perf_counter() - loaded)
    gather_s = float(np.median(gathers))
    read_s = float(np.mean(reads))
    loader_s = gather_s + read_s / per_block          # a run reads a block once per `per_block` batches
    step_s = float(np.median(steps))
    print(f"store: {streams:.2f} GiB of training streams; budget {args.budget_gb} GiB "
          f"(blocks of ≤ {sampler.blocks.capacity} frames, {sampler.blocks.count} per dealing, {per_block} batches each)")
    print(f"peak resident memory: {before:.2f} GiB before reading the store, {peak_gb():.2f} GiB after "
          f"{args.steps} steps and {len(reads)} block reads")
    print(f"block read {read_s:.1f} s, window gather {1e3 * gather_s:.1f} ms; loader per batch in a run "
          f"{1e3 * loader_s:.1f} ms; training step {1e3 * step_s:.0f} ms → loader {step_s / loader_s:.0f}x the trainer")


if __name__ == "__main__":
    main()
