"""`dataset.json`: the index of a dataset folder, rewritten atomically after every episode.

The episode files are the truth; the manifest lists exactly the complete ones. `reconcile`
repairs a folder after a crash: it deletes temporary files, drops entries whose file is gone
and adds complete files the manifest does not list yet.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from tfs_cli import __version__
from tfs_cli.atomic import write_json
from tfs_cli.data.episode import SCHEMA_VERSION, json_text, read_attrs

MANIFEST = "dataset.json"
EPISODES = "episodes"


def episode_name(seed: int) -> str:
    return f"episode_{seed:06d}.h5"


@dataclass
class EpisodeEntry:
    file: str                 # relative to the dataset folder
    seed: int
    success: bool
    score: float
    frames: int
    duration_s: float
    events: list[dict] = field(default_factory=list)
    estimate_error: dict = field(default_factory=dict)      # schema 2; {} for schema 1

    @classmethod
    def from_attrs(cls, file: str, attrs: dict[str, Any]) -> EpisodeEntry:
        return cls(file=file, seed=int(attrs["seed"]), success=bool(attrs["success"]), score=float(attrs["score"]),
                   frames=int(attrs["frames"]), duration_s=float(attrs["duration_s"]), events=list(attrs["events"]),
                   estimate_error=json.loads(json_text(attrs.get("estimate_error", {}))))


@dataclass
class Manifest:
    task: str
    setting: str
    preset: str
    rgb: bool
    base_seed: int
    task_spec: dict
    sim: dict
    episodes: list[EpisodeEntry] = field(default_factory=list)
    failed_seeds: list[int] = field(default_factory=list)
    schema_version: int = SCHEMA_VERSION          # of every episode listed (data/episode.py SCHEMAS)
    tfs_version: str = __version__

    @property
    def used_seeds(self) -> set[int]:
        return {e.seed for e in self.episodes} | set(self.failed_seeds)

    def counts(self) -> dict[str, Any]:
        attempts = len(self.episodes) + len(self.failed_seeds)
        successes = sum(e.success for e in self.episodes)
        return {"episodes": len(self.episodes), "successes": successes, "attempts": attempts,
                "frames": sum(e.frames for e in self.episodes),
                "success_rate": successes / attempts if attempts else None}

    def save(self, folder: Path) -> None:
        self.episodes.sort(key=lambda e: e.file)         # collect names files by seed
        data = asdict(self)
        data["counts"] = self.counts()
        data["updated"] = time.strftime("%Y-%m-%dT%H:%M:%S%z")
        write_json(folder / MANIFEST, data)

    @classmethod
    def load(cls, folder: Path) -> Manifest:
        data = json.loads((folder / MANIFEST).read_text())
        data.pop("counts", None)
        data.pop("updated", None)
        data["episodes"] = [EpisodeEntry(**e) for e in data["episodes"]]
        return cls(**data)


def reconcile(folder: Path, manifest: Manifest) -> Manifest:
    """Make `manifest` list exactly the complete episode files in `folder`; delete temporaries."""
    episodes = folder / EPISODES
    episodes.mkdir(parents=True, exist_ok=True)
    for tmp in episodes.glob(".*.tmp*"):
        tmp.unlink(missing_ok=True)
    on_disk = {p.name for p in episodes.glob("episode_*.h5")}
    manifest.episodes = [e for e in manifest.episodes if Path(e.file).name in on_disk]
    listed = {Path(e.file).name for e in manifest.episodes}
    for name in sorted(on_disk - listed):
        try:
            attrs = read_attrs(episodes / name)
        except OSError:                       # not a complete HDF5 file: never renamed by us
            (episodes / name).unlink()
            continue
        manifest.episodes.append(EpisodeEntry.from_attrs(f"{EPISODES}/{name}", attrs))
    return manifest
