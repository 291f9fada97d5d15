"""The HDF5 episode file, schema v2 (documented field by field in docs/data-format.md).

One file per episode, arrays chunked along time and gzip-compressed. The tactile field is
the one array with a codec: it is stored as frame-to-frame differences of 0.003 mm counts,
zigzag-mapped to uint16 (0, −1, 1, −2, … → 0, 1, 2, 3, …, so that small differences of either
sign share a zero high byte) — attributes `encoding = "delta-t zigzag uint16"`, `scale_mm`.
The sensor noise makes the raw floats nearly incompressible (13 MB per 30 s); the differences
compress 12x. The quantisation error (uniform, std 0.0009 mm) adds 4% to the noise variance.
`read_episode` returns the field as float32 mm. Files are written under a temporary name by the caller and renamed
when complete.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from tfs_cli.atomic import h5_writer

SCHEMA_VERSION = 2              # the schema this tfs writes
SCHEMAS = {                     # every schema tfs reads and validates, with what it is
    1: "first task suite",
    2: "task suite v2",         # root attribute `estimate_error` (the demonstrator's perception error); chamfered objects
}
TACTILE_SCALE_MM = 0.003        # one stored count of the tactile field (the sensor noise std)
TACTILE_ENCODING = "delta-t zigzag uint16"

# array → (dtype, compression keywords); shapes are checked by `validate_arrays`
LAYOUT: dict[str, tuple[str, dict]] = {
    "obs/rgb": ("uint8", {"compression": "gzip", "compression_opts": 6}),
    "obs/tactile": ("uint16", {"compression": "gzip", "compression_opts": 4, "shuffle": True}),
    "obs/wrench": ("float32", {"compression": "gzip", "compression_opts": 4, "shuffle": True}),
    "obs/state": ("float32", {"compression": "gzip", "compression_opts": 4, "shuffle": True}),
    "action": ("float32", {"compression": "gzip", "compression_opts": 4, "shuffle": True}),
    "action_abs": ("float32", {"compression": "gzip", "compression_opts": 4, "shuffle": True}),
    "time/frame": ("float64", {}),
    "time/wrench": ("float64", {}),
    "privileged/object_poses": ("float32", {"compression": "gzip", "compression_opts": 4, "shuffle": True}),
    "privileged/progress": ("float32", {}),
    "privileged/stage": ("int8", {}),
}
REQUIRED = ["obs/tactile", "obs/wrench", "obs/state", "action", "time/frame", "time/wrench"]   # the rest: sim or optional

ACTION_NAMES = ["d_pos_x", "d_pos_y", "d_pos_z", "d_rot_x", "d_rot_y", "d_rot_z", "gripper_width"]
ACTION_ABS_NAMES = ["pos_x", "pos_y", "pos_z"] + [f"rot6d_{i}" for i in range(6)] + ["gripper_width"]


@dataclass
class Episode:
    """An episode in memory: arrays by HDF5 path, root attributes, and per-array name lists."""

    arrays: dict[str, np.ndarray]
    attrs: dict[str, Any]
    names: dict[str, list[str]] = field(default_factory=dict)

    @property
    def frames(self) -> int:
        return len(self.arrays["time/frame"])


def write_episode(path: str | Path, episode: Episode) -> None:
    """Write `episode` to `path` (the caller renames it into place)."""
    validate_arrays(episode.arrays)
    with h5_writer(Path(path)) as f:
        for key, data in episode.arrays.items():
            dtype, options = LAYOUT[key]
            if key == "obs/tactile":
                data = encode_tactile(data)
            data = np.asarray(data, dtype=dtype)
            # 16 frames a chunk: deflate's 32 KB window then also finds the previous frame's pixels
            chunks = (min(len(data), 16 if key == "obs/rgb" else 32),) + data.shape[1:] if options else None
            dataset = f.create_dataset(key, data=data, chunks=chunks, **options)
            if key in episode.names:
                dataset.attrs["names"] = episode.names[key]
            if key == "obs/tactile":
                dataset.attrs.update({"encoding": TACTILE_ENCODING, "scale_mm": TACTILE_SCALE_MM, "units": "mm"})
        for key, value in episode.attrs.items():
            f.attrs[key] = json_text(value) if isinstance(value, (dict, list)) else value


def json_text(value: Any) -> str:
    """JSON text of an attribute value; numpy arrays and scalars in it become lists and numbers."""
    return json.dumps(value, default=_plain)


def _plain(value: Any) -> Any:
    if isinstance(value, (np.ndarray, np.generic)):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON serialisable")


def read_episode(path: str | Path, keys: list[str] | None = None) -> Episode:
    """Read every array (or `keys`) and the root attributes; JSON attributes are decoded."""
    with h5py.File(path, "r") as f:
        wanted = [k for k in (keys or LAYOUT) if k in f]
        arrays = {k: f[k][()] for k in wanted}
        if "obs/tactile" in arrays:
            arrays["obs/tactile"] = decode_tactile(arrays["obs/tactile"], f["obs/tactile"].attrs)
        names = {k: [str(n) for n in f[k].attrs["names"]] for k in wanted if "names" in f[k].attrs}
        attrs = {k: _decode(v) for k, v in f.attrs.items()}
    return Episode(arrays, attrs, names)


def read_attrs(path: str | Path) -> dict[str, Any]:
    """Root attributes only (cheap)."""
    with h5py.File(path, "r") as f:
        return {k: _decode(v) for k, v in f.attrs.items()}


def encode_tactile(field_mm: np.ndarray) -> np.ndarray:
    """float mm (T, ...) → zigzag uint16 of the differences along time of TACTILE_SCALE_MM counts."""
    counts = np.round(np.asarray(field_mm, dtype=np.float64) / TACTILE_SCALE_MM).astype(np.int32)
    deltas = np.diff(counts, axis=0, prepend=np.zeros_like(counts[:1]))
    if np.abs(deltas).max(initial=0) > np.iinfo(np.int16).max:
        raise ValueError("tactile field changes by more than 98 mm between frames")
    return ((deltas << 1) ^ (deltas >> 31)).astype(np.uint16)


def decode_tactile(stored: np.ndarray, attrs: Any) -> np.ndarray:
    """Inverse of `encode_tactile`: un-zigzag, cumulative sum along time, times the scale → float32 mm."""
    if attrs.get("encoding") != TACTILE_ENCODING:
        raise ValueError(f"unknown tactile encoding {attrs.get('encoding')!r}")
    zigzag = stored.astype(np.int32)
    deltas = (zigzag >> 1) ^ -(zigzag & 1)
    return (np.cumsum(deltas, axis=0, dtype=np.int32) * float(attrs["scale_mm"])).astype(np.float32)


def _decode(value: Any) -> Any:
    if isinstance(value, bytes):
        value = value.decode()
    if isinstance(value, str) and value[:1] in "[{":
        try:
            return json.loads(value)
        except json.JSONDecodeError:
            return value
    if isinstance(value, np.generic):
        return value.item()
    return value


def validate_arrays(arrays: dict[str, np.ndarray]) -> None:
    """Check the clock contract: T frames, n·T wrench samples, consistent leading dimensions."""
    missing = [k for k in REQUIRED if k not in arrays]
    if missing:
        raise ValueError(f"episode lacks {', '.join(missing)}")
    frames = len(arrays["time/frame"])
    per_frame = len(arrays["time/wrench"]) / max(frames, 1)
    if frames == 0 or per_frame != int(per_frame):
        raise ValueError(f"{len(arrays['time/wrench'])} wrench samples for {frames} frames: not a whole multiple")
    for key, data in arrays.items():
        expected = len(arrays["time/wrench"]) if key.endswith("wrench") else frames
        if len(data) != expected:
            raise ValueError(f"{key} has {len(data)} rows, expected {expected}")
    if arrays["obs/tactile"].shape[1:] != (2, 35, 20, 3):
        raise ValueError(f"obs/tactile has shape {arrays['obs/tactile'].shape}, expected (T, 2, 35, 20, 3)")
