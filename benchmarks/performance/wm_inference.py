"""World-model latency for one control step on one CPU core (StreamingWM: tokenize the newest
frame, reuse cached latents, encode the force condition, predict the chunk).

    python benchmarks/performance/wm_inference.py [--preset cpu] [--steps 300]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import torch  # noqa: E402

from tfs_cli.config import load_preset  # noqa: E402
from tfs_cli.nets.wm import StreamingWM, TacForceWM  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="cpu")
    parser.add_argument("--steps", type=int, default=300)
    args = parser.parse_args()
    torch.set_num_threads(1)
    model = TacForceWM(load_preset(args.preset)["wm"])
    stream = StreamingWM(model)
    times = []
    for k in range(args.steps):
        tactile, wrench = torch.randn(2, 35, 20, 3) * 0.2, torch.randn(4, 6)
        start = time.perf_counter()
        stream.step(tactile, wrench)
        if k >= 20:
            times.append(time.perf_counter() - start)
    params = sum(p.numel() for p in model.parameters()) / 1e6
    print(f"preset {args.preset} ({params:.2f}M parameters): median {1000 * statistics.median(times):.2f} ms, "
          f"p90 {1000 * sorted(times)[int(0.9 * len(times))]:.2f} ms per control step on 1 thread")


if __name__ == "__main__":
    main()
