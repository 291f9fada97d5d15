"""How fast training batches come out of a training store.

Builds nothing: point it at a store (`tfs convert data/* --to store --out store.h5`). Draws
random windows the way the world-model trainer will (tactile and wrench over H frames) and
the policy trainer will (RGB, state, action chunks), from the in-memory arrays, and reports
batches per second and the time of the one-off load.

    python benchmarks/performance/store_loading.py store.h5 [--batch 64] [--window 16] [--batches 200]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from tfs_cli.data.store import TrainingStore


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("store", type=Path)
    parser.add_argument("--batch", type=int, default=64)
    parser.add_argument("--window", type=int, default=16)
    parser.add_argument("--batches", type=int, default=200)
    args = parser.parse_args()
    store = TrainingStore(args.store)
    start = time.perf_counter()
    for key in store.streams:
        store.load(key)
    loaded = time.perf_counter() - start
    starts, lengths = store.episodes["start"], store.episodes["length"]
    train = store.split("train")
    rng = np.random.default_rng(0)
    for name, keys in (("world model (tactile + wrench)", ["obs/tactile", "obs/wrench"]),
                       ("policy (rgb + state + action)", [k for k in ("obs/rgb", "obs/state", "action") if k in store.streams])):
        begin = time.perf_counter()
        for _ in range(args.batches):
            episodes = rng.choice(train, args.batch)
            offsets = (rng.random(args.batch) * (lengths[episodes] - args.window)).astype(int)
            rows = starts[episodes] + offsets
            batch = {k: store.windows(k, rows, args.window) for k in keys}
        rate = args.batches / (time.perf_counter() - begin)
        size = sum(v.nbytes for v in batch.values()) / 1e6
        print(f"{name:<34} {rate:8.1f} batches/s of {args.batch} x {args.window} frames ({size:.1f} MB each)")
    print(f"one-off load of {len(store.streams)} streams: {loaded:.2f} s")


if __name__ == "__main__":
    main()
