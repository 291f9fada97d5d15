"""Recording throughput and dataset size of `tfs collect`, with RGB, on N workers.

For each task setting: collect a fresh dataset of `--episodes` expert episodes into a
temporary folder and report episode-seconds recorded per wall-second (worker start-up
included), the expert's success rate, and the file size per 30 s of episode.

    python benchmarks/performance/collect_throughput.py [--episodes 20] [--workers 2] [--tasks wiping,swiping]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

from tfs_cli.atomic import write_json
from tfs_cli.collect import CollectPlan, collect  # noqa: E402
from tfs_cli.config import load_preset  # noqa: E402
from tfs_cli.sim.tasks.spec import load_task_spec, task_names  # noqa: E402


def measure(task: str, episodes: int, workers: int, preset: str) -> dict:
    spec = load_task_spec(task)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / task
        plan = CollectPlan(spec=spec, sim_cfg=load_preset(preset)["sim"], preset=preset, out=out,
                           episodes=episodes, workers=workers, rgb=True, keep_failures=True)
        start = time.perf_counter()
        manifest = collect(plan)
        wall = time.perf_counter() - start
        sizes = [(out / e.file).stat().st_size / e.frames * 900 / 1e6 for e in manifest.episodes]
    seconds = sum(e.duration_s for e in manifest.episodes)
    counts = manifest.counts()
    return {"task": task, "episodes": counts["episodes"], "success_rate": counts["success_rate"],
            "episode_seconds": seconds, "wall_seconds": wall, "x_real_time": seconds / wall,
            "mb_per_30s_mean": sum(sizes) / len(sizes), "mb_per_30s_max": max(sizes)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--tasks", default=",".join(task_names()))
    parser.add_argument("--preset", default="cpu")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    rows = [measure(t, args.episodes, args.workers, args.preset) for t in args.tasks.split(",")]
    print(f"{'task':<11} {'episodes':>8} {'success':>8} {'× real time':>12} {'MB/30 s mean':>13} {'max':>6}")
    for r in rows:
        print(f"{r['task']:<11} {r['episodes']:>8} {r['success_rate']:>8.0%} {r['x_real_time']:>12.1f} "
              f"{r['mb_per_30s_mean']:>13.2f} {r['mb_per_30s_max']:>6.2f}")
    total = sum(r["episode_seconds"] for r in rows) / sum(r["wall_seconds"] for r in rows)
    print(f"all tasks: {total:.1f}x real time on {args.workers} workers with RGB")
    if args.json:
        write_json(args.json, rows)


if __name__ == "__main__":
    main()
