"""Throughput of the simulated cell with every sensor on, beside robosuite's Lift.

Workloads (one core: BLAS and OpenMP threads pinned to 1):
  contact  the whole sensor probe (squeeze, slides, twist, fingertip press, pick and set-down,
           free travel between them) with the 96 x 96 wrist camera rendering every frame;
  free     free-space reaching with the camera on (no contacts).
Reports frames/s of 30 Hz data (and × real time), the median of several repeats, and the split
of wall time into physics + control, tactile, wrench and rendering (measured by wrapping those
calls). Then runs robosuite's Lift (Panda, OSC_POSE, one 96 x 96 eye-in-hand camera) in its own
venv (benchmarks/performance/peers/setup_robosuite.sh) and prints the ratio; that row is skipped with a
message if robosuite cannot be installed.

    python benchmarks/performance/sim_throughput.py [--repeats 3] [--no-peer] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[var] = "1"
os.environ.setdefault("MUJOCO_GL", "egl")


from tfs_cli.atomic import write_json  # noqa: E402
from tfs_cli.config import load_preset  # noqa: E402
from tfs_cli.sim import probe  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


class Timed:
    """Wraps a bound method and accumulates its wall time."""

    def __init__(self, obj, name: str):
        self.obj, self.name, self.total = obj, name, 0.0
        self.inner = getattr(obj, name)
        setattr(obj, name, self)

    def __call__(self, *args, **kwargs):
        start = time.perf_counter()
        try:
            return self.inner(*args, **kwargs)
        finally:
            self.total += time.perf_counter() - start


def run_contact(sim_cfg: dict, camera: bool = True) -> dict:
    rig = probe.Rig.build(sim_cfg, wrist_camera=camera)
    return _timed(rig, lambda: probe.run_probe_on(rig))


def run_contact_no_camera(sim_cfg: dict) -> dict:
    return run_contact(sim_cfg, camera=False)


def run_free(sim_cfg: dict) -> dict:
    rig = probe.Rig.build(sim_cfg, wrist_camera=True)

    def reach():
        pos, rot = rig.home_pose
        for dx, dy, dz in ((0.1, 0.1, 0.1), (-0.1, 0.15, 0.05), (0.05, -0.15, 0.12), (0.0, 0.0, 0.1)):
            rig.move(pos + [dx, dy, dz], rot, 0.085, "reach", speed=0.2, settle=5)

    return _timed(rig, reach)


def _timed(rig: probe.Rig, work) -> dict:
    loop = rig.loop
    ft = loop.ft
    # the loop takes a frame's in-between wrench samples noise-free and adds their noise at once
    wrench = ([Timed(ft, "true_wrench"), Timed(ft, "add_noise")] if hasattr(ft, "add_noise")
              else [Timed(ft, "sample")])                     # (code before that change)
    parts = {"tactile": [Timed(loop.tactile, "sample")], "wrench": wrench}
    if loop.camera is not None:
        parts["rendering"] = [Timed(loop.camera, "render")]
    start_frames = len(rig.frames)
    start = time.perf_counter()
    work()
    wall = time.perf_counter() - start
    frames = len(rig.frames) - start_frames
    split = {name: sum(part.total for part in group) for name, group in parts.items()}
    split["physics+control"] = wall - sum(split.values())
    split.setdefault("rendering", 0.0)
    return {"frames": frames, "seconds": wall, "fps": frames / wall,
            "split": {k: v / wall for k, v in split.items()}}


def peer(camera: bool = True) -> dict | None:
    setup = subprocess.run(["bash", str(ROOT / "benchmarks/performance/peers/setup_robosuite.sh")], capture_output=True, text=True)
    if setup.returncode != 0:
        print(setup.stderr.strip() or "robosuite peer unavailable", file=sys.stderr)
        return None
    args = ["--frames", "300"] + (["--camera-size", "96"] if camera else ["--no-camera"])
    run = subprocess.run([str(ROOT / ".venv-robosuite/bin/python"), str(ROOT / "benchmarks/performance/peers/robosuite_lift.py"),
                          *args], capture_output=True, text=True, env={**os.environ, "MUJOCO_GL": "egl"})
    if run.returncode != 0:
        print(f"robosuite peer failed: {run.stderr.strip().splitlines()[-1:]}", file=sys.stderr)
        return None
    return json.loads(run.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--preset", default="cpu")
    parser.add_argument("--no-peer", action="store_true")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    sim_cfg = load_preset(args.preset)["sim"]
    frame_hz = sim_cfg["rates"]["frame_hz"]
    results = {}
    for name, run in (("contact", run_contact), ("free", run_free), ("contact, no camera", run_contact_no_camera)):
        runs = [run(sim_cfg) for _ in range(args.repeats)]
        best = sorted(runs, key=lambda r: r["fps"])[len(runs) // 2]
        results[name] = {**best, "fps_runs": [round(r["fps"], 1) for r in runs],
                         "fps_median": statistics.median(r["fps"] for r in runs)}
    print(f"{'workload':<20} {'frames':>7} {'frames/s':>9} {'× real time':>12}   split (physics+control / tactile / wrench / rendering)")
    for name, r in results.items():
        s = r["split"]
        print(f"{name:<20} {r['frames']:>7} {r['fps_median']:>9.0f} {r['fps_median'] / frame_hz:>12.1f}   "
              f"{100 * s['physics+control']:.0f}% / {100 * s['tactile']:.0f}% / {100 * s['wrench']:.0f}% / "
              f"{100 * s['rendering']:.0f}%")
    if not args.no_peer:
        for camera, ours in ((True, "contact"), (False, "contact, no camera")):
            other = peer(camera)
            if other is None:
                break
            label = "robosuite" if camera else "robosuite, no camera"
            results[label] = other
            ratio = results[ours]["fps_median"] / other["fps"]
            print(f"{label:<20} {other['frames']:>7} {other['fps']:>9.1f} {other['fps'] / other['control_hz']:>12.1f}"
                  f"   Lift, Panda, OSC_POSE, {'96x96 eye-in-hand camera' if camera else 'no camera'}, "
                  f"robosuite {other['robosuite']}, mujoco {other['mujoco']}")
            print(f"  tfs ({ours}) / {label} frames/s: {ratio:.1f}x")
            results[f"ratio {ours} / {label}"] = ratio
    if args.json:
        write_json(args.json, results, default=float)


if __name__ == "__main__":
    main()
