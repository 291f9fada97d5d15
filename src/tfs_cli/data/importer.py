"""Import a user's own HDF5 episodes (e.g. a real xArm with Xense sensors) by a mapping file.

Every stream has its own timestamps and rate. The episode clock covers the span all streams
cover: frames at 30 Hz, wrench at 4 samples per frame (120 Hz). Images and tactile fields take
the latest sample at or before each tick (no invented images); wrench, state and action are
interpolated linearly. Each imported episode is written in schema 2, with an empty `estimate_error`
(no scripted demonstrator), and validated as it is written.
See examples/real_xarm_mapping.yaml.
"""

from __future__ import annotations

import fnmatch
from collections.abc import Callable
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from tfs_cli import __version__
from tfs_cli.atomic import atomic_path
from tfs_cli.config import parse_mapping
from tfs_cli.data.episode import ACTION_NAMES, SCHEMA_VERSION, Episode, write_episode
from tfs_cli.data.manifest import EPISODES, EpisodeEntry, Manifest, episode_name
from tfs_cli.data.schema import check_appendable
from tfs_cli.data.validate import validate_file
from tfs_cli.errors import TfsError

FRAME_HZ, WRENCH_PER_FRAME = 30, 4
REQUIRED_STREAMS = ("tactile", "wrench", "state", "action")


def load_mapping(path: Path) -> dict[str, Any]:
    if not path.is_file():
        raise TfsError(f"mapping file {path} does not exist: see examples/real_xarm_mapping.yaml")
    mapping = parse_mapping(path.read_text(), f"mapping {path}")
    missing = [s for s in REQUIRED_STREAMS if s not in mapping.get("streams", {})]
    if missing:
        raise TfsError(f"mapping {path} lacks streams {', '.join(missing)}: every episode needs tactile, wrench, state, action")
    return mapping


def _read(f: h5py.File, key: str, where: str) -> np.ndarray:
    if key not in f:
        raise TfsError(f"{where} has no {key!r}: fix the key in the mapping file")
    return f[key][()]


def hold(times: np.ndarray, values: np.ndarray, ticks: np.ndarray) -> np.ndarray:
    """The latest sample at or before each tick."""
    index = np.clip(np.searchsorted(times, ticks, side="right") - 1, 0, len(times) - 1)
    return values[index]


def linear(times: np.ndarray, values: np.ndarray, ticks: np.ndarray) -> np.ndarray:
    """Per-column linear interpolation of values (N, ...) at ticks."""
    flat = values.reshape(len(values), -1).astype(np.float64)
    out = np.stack([np.interp(ticks, times, flat[:, c]) for c in range(flat.shape[1])], 1)
    return out.reshape((len(ticks),) + values.shape[1:])


def import_file(path: Path, mapping: dict[str, Any], seed: int) -> Episode:
    """One foreign file → one tfs Episode on the 30 Hz / 120 Hz clock."""
    unit, streams, where = float(mapping.get("time_unit", 1.0)), mapping["streams"], str(path)
    with h5py.File(path, "r") as f:
        stamps = {name: _read(f, spec["time"], where) for name, spec in streams.items()}
        origin = min(s[0] for s in stamps.values())       # subtract before scaling: ns since 1970 lose µs in float64
        raw = {}
        for name, spec in streams.items():
            times = (stamps[name] - origin).astype(np.float64) * unit
            if name == "tactile" and "keys" in spec:
                values = np.stack([_read(f, k, where) for k in spec["keys"]], axis=1)
            else:
                values = _read(f, spec["key"], where)
            if len(times) != len(values):
                raise TfsError(f"{where}: {spec.get('key', spec.get('keys'))} has {len(values)} rows but {len(times)} timestamps")
            if np.any(np.diff(times) <= 0):
                raise TfsError(f"{where}: timestamps {spec['time']!r} are not strictly increasing")
            raw[name] = (times, values * spec.get("scale", 1.0) if name == "tactile" else values)
        attrs = {ours: f.attrs[theirs] for ours, theirs in mapping.get("attributes", {}).items() if theirs in f.attrs}
    start = max(t[0] for t, _ in raw.values())
    end = min(t[-1] for t, _ in raw.values())
    frames = int(np.floor((end - start) * FRAME_HZ + 1e-4)) + 1          # ticks on [start, end]
    if frames < 2:
        raise TfsError(f"{where}: the streams overlap for {max(end - start, 0):.3f} s only")
    frame_t = np.arange(frames) / FRAME_HZ
    wrench_t = np.arange(frames * WRENCH_PER_FRAME) / (FRAME_HZ * WRENCH_PER_FRAME)
    state_names = streams["state"].get("names") or [f"state_{i}" for i in range(raw["state"][1].shape[1])]
    arrays = {
        "obs/tactile": hold(raw["tactile"][0], raw["tactile"][1], start + frame_t).astype(np.float32),
        "obs/wrench": linear(raw["wrench"][0], raw["wrench"][1], start + wrench_t).astype(np.float32),
        "obs/state": linear(raw["state"][0], raw["state"][1], start + frame_t).astype(np.float32),
        "action": linear(raw["action"][0], raw["action"][1], start + frame_t).astype(np.float32),
        "time/frame": frame_t, "time/wrench": wrench_t,
    }
    if "rgb" in raw:
        arrays["obs/rgb"] = hold(raw["rgb"][0], raw["rgb"][1], start + frame_t).astype(np.uint8)
    episode_attrs = {"schema_version": SCHEMA_VERSION, "tfs_version": __version__, "task": mapping["task"],
                     "task_type": "imported", "setting": mapping.get("setting", "imported"), "seed": seed,
                     "success": bool(attrs.get("success", True)), "score": float(attrs.get("score", 1.0)),
                     "stage": 0, "events": [], "frame_hz": FRAME_HZ, "wrench_hz": FRAME_HZ * WRENCH_PER_FRAME,
                     "frames": frames, "duration_s": frames / FRAME_HZ, "source_file": str(path),
                     "expert_finished": True, "failure": "", "estimate_error": {}}
    if len(state_names) != arrays["obs/state"].shape[1]:
        raise TfsError(f"mapping names {len(state_names)} state columns, {where} has {arrays['obs/state'].shape[1]}")
    return Episode(arrays, episode_attrs, {"obs/state": list(state_names), "action": ACTION_NAMES,
                                           "obs/wrench": ["fx", "fy", "fz", "tx", "ty", "tz"]})


def import_folder(source: Path, mapping_path: Path, out: Path, progress: Callable[[], None] | None = None) -> Manifest:
    """Import every mapped file of `source` into the dataset folder `out` (resumable)."""
    mapping = load_mapping(mapping_path)
    pattern = mapping.get("files", "*.h*5")
    files = sorted(p for p in source.iterdir() if fnmatch.fnmatch(p.name, pattern))
    if not files:
        raise TfsError(f"{source} holds no files matching {pattern!r}")
    (out / EPISODES).mkdir(parents=True, exist_ok=True)
    manifest = Manifest.load(out) if (out / "dataset.json").exists() else Manifest(
        task=mapping["task"], setting=mapping.get("setting", "imported"), preset="imported", rgb="rgb" in mapping["streams"],
        base_seed=0, task_spec={"mapping": mapping, "source": str(source)}, sim={})
    done = {e.seed for e in manifest.episodes}
    if any(seed not in done for seed in range(len(files))):
        check_appendable(out, manifest.schema_version, "import into a new folder (another --out)")
    for seed, path in enumerate(files):
        if seed in done:
            if progress is not None:
                progress()
            continue
        episode = import_file(path, mapping, seed)
        target = out / EPISODES / episode_name(seed)
        with atomic_path(target) as tmp:
            write_episode(tmp, episode)
            problems = validate_file(tmp)
            if problems:
                raise TfsError(f"{path} imports with problems: {problems[0].check}: {problems[0].message}")
        manifest.episodes.append(EpisodeEntry.from_attrs(f"{EPISODES}/{target.name}", episode.attrs))
        manifest.save(out)
        if progress is not None:
            progress()
    return manifest
