"""Peak memory of `tfs validate` and `tfs info` on a large dataset.

Makes a dataset of N episodes by copying one recorded episode file N times (same size and
content as real ones), then runs each command in a child process and reports its peak RSS
(resource.getrusage of the children) and wall time.

    python benchmarks/performance/data_tools_memory.py EPISODE.h5 [--episodes 500]
"""

from __future__ import annotations

import argparse
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def peak_rss_mb(cmd: list[str]) -> tuple[float, float, int]:
    start = time.perf_counter()
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    code = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode
    after = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return max(after, before) / 1024, time.perf_counter() - start, code


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("episode", type=Path)
    parser.add_argument("--episodes", type=int, default=500)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "episodes"
        folder.mkdir()
        for i in range(args.episodes):
            shutil.copy(args.episode, folder / f"episode_{i:06d}.h5")
        size = sum(p.stat().st_size for p in folder.iterdir()) / 1e9
        print(f"{args.episodes} episodes, {size:.2f} GB")
        for command in ("validate", "info"):
            rss, wall, code = peak_rss_mb([sys.executable, "-m", "tfs_cli", command, str(folder)])
            print(f"tfs {command:<9} peak RSS {rss:7.0f} MB   {wall:6.1f} s   exit {code}")


if __name__ == "__main__":
    main()
