"""`tfs info`: what a dataset holds, computed one episode at a time (bounded memory)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tfs_cli.data.episode import read_attrs, read_episode
from tfs_cli.data.manifest import episode_paths
from tfs_cli.data.schema import file_schema
from tfs_cli.errors import TfsError, first_line

STREAMS = {"obs/wrench": "wrench", "obs/state": "state", "action": "action", "obs/tactile": "tactile", "obs/rgb": "rgb"}
CHANNELS = {"obs/tactile": ["dx (mm)", "dy (mm)", "dz (mm)"], "obs/rgb": ["r", "g", "b"]}


@dataclass
class RunningStats:
    """Per-channel count, min, max, mean and std over batches of rows (Chan's parallel update)."""

    count: int = 0
    mean: np.ndarray | None = None
    m2: np.ndarray | None = None
    lo: np.ndarray | None = None
    hi: np.ndarray | None = None

    def add(self, rows: np.ndarray) -> None:
        rows = rows.astype(np.float64)
        n, mean = len(rows), rows.mean(0)
        m2 = ((rows - mean) ** 2).sum(0)
        if self.count == 0:
            self.count, self.mean, self.m2, self.lo, self.hi = n, mean, m2, rows.min(0), rows.max(0)
            return
        total = self.count + n
        delta = mean - self.mean
        self.mean = self.mean + delta * n / total
        self.m2 = self.m2 + m2 + delta**2 * self.count * n / total
        self.count, self.lo, self.hi = total, np.minimum(self.lo, rows.min(0)), np.maximum(self.hi, rows.max(0))

    def summary(self) -> dict:
        std = np.sqrt(self.m2 / max(self.count, 1))
        return {"count": self.count, "min": self.lo.tolist(), "max": self.hi.tolist(),
                "mean": self.mean.tolist(), "std": std.tolist()}


@dataclass
class ByteStats:
    """Exact per-channel statistics of uint8 rows from 256-bin histograms (fast on images)."""

    counts: np.ndarray | None = None       # (channels, 256)

    def add(self, rows: np.ndarray) -> None:
        hist = np.stack([np.bincount(rows[:, c], minlength=256) for c in range(rows.shape[1])])
        self.counts = hist if self.counts is None else self.counts + hist

    def summary(self) -> dict:
        values = np.arange(256, dtype=np.float64)
        total = self.counts.sum(1)
        mean = self.counts @ values / total
        std = np.sqrt(np.maximum(self.counts @ values**2 / total - mean**2, 0.0))
        present = self.counts > 0
        lo = present.argmax(1)
        hi = 255 - present[:, ::-1].argmax(1)
        return {"count": int(total[0]), "min": lo.tolist(), "max": hi.tolist(), "mean": mean.tolist(),
                "std": std.tolist()}


@dataclass
class DatasetInfo:
    episodes: int = 0
    frames: int = 0
    seconds: float = 0.0
    bytes: int = 0
    settings: dict[str, int] = field(default_factory=dict)
    schemas: dict[int, int] = field(default_factory=dict)          # episodes per schema version
    successes: int = 0
    scores: list[float] = field(default_factory=list)
    primitives: dict[str, int] = field(default_factory=dict)
    streams: dict[str, RunningStats | ByteStats] = field(default_factory=dict)
    channels: dict[str, list[str]] = field(default_factory=dict)

    def as_dict(self) -> dict:
        scores = np.array(self.scores) if self.scores else np.zeros(1)
        return {"episodes": self.episodes, "frames": self.frames, "hours": self.seconds / 3600,
                "disk_mb": self.bytes / 1e6, "settings": self.settings, "schemas": self.schemas,
                "success_rate": self.successes / self.episodes if self.episodes else None,
                "score": {"mean": float(scores.mean()), "min": float(scores.min()),
                          "quartiles": np.percentile(scores, [25, 50, 75]).tolist(),
                          "histogram": np.histogram(scores, bins=4, range=(0, 1))[0].tolist()},
                "primitives": self.primitives,
                "streams": {k: {"channels": self.channels.get(k), **v.summary()} for k, v in self.streams.items()}}


def dataset_info(path: Path, progress=None) -> DatasetInfo:
    """Aggregate a dataset folder (or a folder of episode files)."""
    info = DatasetInfo()
    for file in episode_paths(path):
        try:
            attrs = read_attrs(file)
            episode = read_episode(file, [k for k in STREAMS] + ["time/frame"])
        except (OSError, KeyError, ValueError) as exc:
            raise TfsError(f"{file} cannot be read ({first_line(exc)}): run `tfs validate {path}`") from None
        info.episodes += 1
        info.frames += episode.frames
        info.seconds += episode.frames / attrs.get("frame_hz", 30)
        info.bytes += file.stat().st_size
        setting = f"{attrs.get('task')} ({attrs.get('setting')})"
        info.settings[setting] = info.settings.get(setting, 0) + 1
        schema = file_schema(attrs)
        info.schemas[schema] = info.schemas.get(schema, 0) + 1
        info.successes += bool(attrs.get("success"))
        info.scores.append(float(attrs.get("score", 0.0)))
        if attrs.get("primitive"):
            info.primitives[attrs["primitive"]] = info.primitives.get(attrs["primitive"], 0) + 1
        for key, data in episode.arrays.items():
            if key not in STREAMS:
                continue
            rows = data.reshape(-1, data.shape[-1]) if key in ("obs/tactile", "obs/rgb") else data
            info.streams.setdefault(key, ByteStats() if data.dtype == np.uint8 else RunningStats()).add(rows)
            info.channels.setdefault(key, CHANNELS.get(key) or episode.names.get(key) or
                                     [str(i) for i in range(rows.shape[1])])
        if progress is not None:
            progress()
    return info


def to_json(info: DatasetInfo) -> str:
    return json.dumps(info.as_dict(), indent=2)
