"""A fingerprint of the toolkit's behaviour on fixed seeds, to show a restructuring changes none.

    python benchmarks/checks/behaviour.py --write benchmarks/checks/behaviour.json   # record the reference
    python benchmarks/checks/behaviour.py --check benchmarks/checks/behaviour.json   # compare; exit 1 on a difference

In a temporary folder, `test` preset, one thread: collect 3 Swiping demos (seeds 0–2, with the
camera), convert them to a store, train the world model and DP and TacForeSight for a few steps,
and bench the expert, DP and TacForeSight on 2 Swiping trials. The fingerprint holds the sha256
of every store array and attribute, of the world model's latents (its run folder's latents.h5),
the training metrics and the trial records, all without wall-clock fields (times, latencies,
versions). Re-recorded on 12-18 when the latents moved out of the store (issue 22): their z and
zhat digests equal the ones the store held before, and nothing else changed. Re-recorded on 12-25 (stop 41)
for two intended additions only: each record's `train_seed` and the policies' final-step metrics line (the
trainer now logs every checkpoint's step); every other digest unchanged. About two minutes on one core.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys
import tempfile
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MUJOCO_GL", "egl")

import h5py  # noqa: E402

from tfs_cli.cli.app import main  # noqa: E402
from tfs_cli.vocabulary import WRENCH  # noqa: E402
from tfs_cli.workspace import LATENTS, METRICS, TRIALS, Workspace  # noqa: E402

WALL_CLOCK = {"wall_seconds", "latency_ms", "replan_latency_ms", "tfs_version", "checkpoint", "time_s", "wall_s",
              "elapsed_s", "seconds"}
STEPS = ("--set", "train_wm.steps=6", "--set", "train_policy.steps=6")


def tfs(*argv: str) -> None:
    try:
        main(list(argv))
    except SystemExit as exc:
        if exc.code:
            raise RuntimeError(f"tfs {' '.join(argv)} exited {exc.code}") from None


def store_digest(path: Path, skip: tuple[str, ...] = ("sources",)) -> dict[str, str]:
    """sha256 of every dataset's bytes and of every attribute but `skip` (absolute temporary paths,
    digests of them), by HDF5 path."""
    out: dict[str, str] = {}
    with h5py.File(path, "r") as f:
        def visit(name: str, item) -> None:
            if isinstance(item, h5py.Dataset):
                out[name] = hashlib.sha256(item[()].tobytes()).hexdigest()
            for key, value in item.attrs.items():
                out[f"{name}@{key}"] = hashlib.sha256(repr(value).encode()).hexdigest()
        f.visititems(visit)
        for key, value in f.attrs.items():
            if key not in skip:
                out[f"@{key}"] = hashlib.sha256(repr(value).encode()).hexdigest()
    return out


def lines(path: Path) -> list[dict]:
    """JSON lines without wall-clock fields."""
    return [{k: v for k, v in json.loads(line).items() if k not in WALL_CLOCK}
            for line in path.read_text().splitlines() if line.strip()]


def fingerprint(work: Path) -> dict:
    data, store, runs = work / "data" / "swiping", work / "store.h5", Workspace(runs=work / "runs")
    tfs("collect", "--task", "swiping", "--episodes", "3", "--preset", "test", "--workers", "1", "--out", str(data))
    tfs("convert", str(data), "--to", "store", "--out", str(store), "--valid-ratio", "0.34")
    tfs("train", "wm", "--data", str(store), "--out", str(runs.wm_run(WRENCH)), "--preset", "test", *STEPS)
    for method in ("dp", "tacforesight"):
        tfs("train", "policy", "--method", method, "--task", "swiping", "--data", str(store), "--wm",
            str(runs.wm_run(WRENCH)), "--out", str(runs.policy_run(method, "swiping")), "--preset", "test",
            *STEPS)
    tfs("bench", "--methods", "expert,dp,tacforesight", "--tasks", "swiping", "--trials", "2", "--runs", str(runs.runs),
        "--out", str(work / "results"), "--workers", "1", "--preset", "test")
    return {"store": store_digest(store),
            "latents": store_digest(runs.wm_run(WRENCH) / LATENTS, skip=("store",)),
            "wm_metrics": lines(runs.wm_run(WRENCH) / METRICS),
            "policy_metrics": {m: lines(runs.policy_run(m, "swiping") / METRICS) for m in ("dp", "tacforesight")},
            "trials": sorted(lines(work / "results" / TRIALS), key=lambda r: (r["method"], r["trial"]))}


def differences(reference: dict, now: dict, prefix: str = "") -> list[str]:
    if isinstance(reference, dict) and isinstance(now, dict):
        found = []
        for key in sorted(set(reference) | set(now)):
            if key not in now or key not in reference:
                found.append(f"{prefix}{key}: only in the {'reference' if key in reference else 'new run'}")
            else:
                found += differences(reference[key], now[key], f"{prefix}{key}.")
        return found
    if isinstance(reference, list) and isinstance(now, list) and len(reference) == len(now):
        return [d for i, (a, b) in enumerate(zip(reference, now, strict=True)) for d in differences(a, b, f"{prefix}{i}.")]
    return [] if reference == now else [f"{prefix.rstrip('.')}: {reference!r} -> {now!r}"]


def run() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--write", type=Path, help="record the fingerprint here")
    group.add_argument("--check", type=Path, help="compare against this recorded fingerprint")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as work:
        now = fingerprint(Path(work))
    if args.write:
        args.write.write_text(json.dumps(now, indent=1, sort_keys=True) + "\n")
        print(f"wrote {args.write}: {len(now['store'])} store entries, {len(now['trials'])} trials")
        return 0
    found = differences(json.loads(args.check.read_text()), json.loads(json.dumps(now)))
    for line in found[:40]:
        print(line)
    print(f"{len(found)} difference(s) from {args.check}" if found else f"identical to {args.check}")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(run())
