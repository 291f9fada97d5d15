"""`dataset.json`: the index of a dataset folder, rewritten atomically after every episode.

The episode files are the truth; the manifest lists exactly the readable ones. `scan` makes a
loaded manifest agree with the folder (drops entries whose file is gone, adds readable files
it does not list yet, e.g. after a crash between the two renames) and names the files it cannot
read; it changes nothing on disk. Only `tfs collect --resume`, the repairing command, moves an
unreadable file aside (`quarantine`, never deleted); the commands that write a dataset folder
remove the temporaries a killed write left there (`remove_temporaries`).
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
import typing
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from tfs_cli import __version__
from tfs_cli.atomic import remove_stale, write_json
from tfs_cli.data.episode import SCHEMA_VERSION, json_text, read_attrs
from tfs_cli.errors import TfsError, first_line

MANIFEST = "dataset.json"
EPISODES = "episodes"
QUARANTINE = "quarantine"
JSON_TYPES = {dict: "an object", list: "a list", str: "a string", bool: "a boolean", int: "an integer",
              float: "a number"}


def episode_name(seed: int) -> str:
    return f"episode_{seed:06d}.h5"


def episode_paths(path: Path) -> list[Path]:
    """The episode files of a dataset folder (its episodes/) or of a folder of episodes, hidden temporaries excluded."""
    folder = path / EPISODES if (path / EPISODES).is_dir() else path
    return sorted(p for p in folder.glob("*.h5") if not p.name.startswith("."))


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
        """The manifest of `folder`; a TfsError naming the file and the fix when it is not a valid one."""
        try:
            data = manifest_data(folder)
        except ValueError as exc:
            raise TfsError(f"{folder / MANIFEST} is not a valid dataset manifest ({exc}): restore it from a copy, "
                           "or record the dataset again into a new folder") from None
        data.pop("counts", None)
        data.pop("updated", None)
        data["episodes"] = [EpisodeEntry(**e) for e in data["episodes"]]
        return cls(**data)


def manifest_data(folder: Path) -> dict[str, Any]:
    """The parsed `dataset.json` of `folder`, checked against the Manifest's fields (`counts` and `updated`
    aside); a ValueError saying what is wrong when it is not a valid manifest."""
    try:
        data = json.loads((folder / MANIFEST).read_text())
    except OSError as exc:
        raise ValueError(f"unreadable: {first_line(exc)}") from None
    except ValueError as exc:                   # invalid JSON, or not UTF-8 text
        raise ValueError(f"invalid JSON: {first_line(exc)}") from None
    record = {k: v for k, v in data.items() if k not in ("counts", "updated")} if isinstance(data, dict) else data
    problem = _mismatch(record, Manifest, "it")
    if problem:
        raise ValueError(problem)
    return data


def _mismatch(value: Any, hint: Any, where: str) -> str | None:
    """What keeps parsed JSON `value` from being a `hint` (a type, list[...] or a record dataclass), or None."""
    if dataclasses.is_dataclass(hint):
        return _record_mismatch(value, hint, where)
    origin = typing.get_origin(hint) or hint
    number = origin is float and isinstance(value, int)
    if isinstance(value, bool) != (origin is bool) or not (isinstance(value, origin) or number):
        return f"{where} is {JSON_TYPES.get(type(value), 'null')}, expected {JSON_TYPES[origin]}"
    for i, item in enumerate(value if origin is list else []):
        problem = _mismatch(item, typing.get_args(hint)[0], f"{where}[{i}]")
        if problem:
            return problem
    return None


def _record_mismatch(value: Any, cls: type, where: str) -> str | None:
    """What keeps `value` from being the fields of the dataclass `cls` (all required ones, no others), or None."""
    if not isinstance(value, dict):
        return f"{where} is {JSON_TYPES.get(type(value), 'null')}, expected an object"
    fields = {f.name: f for f in dataclasses.fields(cls)}
    missing = [name for name, f in fields.items() if name not in value
               and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING]
    if missing:
        return f"{where} lacks {', '.join(missing)}"
    unknown = sorted(set(value) - set(fields))
    if unknown:
        return f"{where} has unknown keys ({', '.join(unknown)})"
    hints = typing.get_type_hints(cls)
    inner = "" if where == "it" else f"{where}."
    return next(filter(None, (_mismatch(v, hints[k], inner + k) for k, v in value.items())), None)


def read_entry(folder: Path, path: Path) -> EpisodeEntry:
    """The manifest entry of the episode file `path` from its attributes; ValueError (why) when it is not a
    readable episode (not HDF5, truncated, or without the episode attributes)."""
    try:
        return EpisodeEntry.from_attrs(path.relative_to(folder).as_posix(), read_attrs(path))
    except (OSError, RuntimeError, KeyError, ValueError, TypeError) as exc:
        raise ValueError(f"{type(exc).__name__}: {first_line(exc)}") from None


def scan(folder: Path, manifest: Manifest) -> tuple[Manifest, dict[Path, str]]:
    """`manifest` made to list exactly the readable episode files of `folder`, and each unreadable file with
    why; changes no file."""
    on_disk = {p.relative_to(folder).as_posix(): p for p in sorted((folder / EPISODES).glob("episode_*.h5"))}
    unreadable: dict[Path, str] = {}
    listed = [(entry, on_disk.pop(entry.file)) for entry in manifest.episodes if entry.file in on_disk]
    manifest.episodes = []
    for entry, path in listed + [(None, p) for p in on_disk.values()]:
        try:
            read = read_entry(folder, path)
        except ValueError as exc:
            unreadable[path] = str(exc)
            continue
        manifest.episodes.append(read if entry is None else entry)
    return manifest, unreadable


def quarantine(folder: Path, path: Path) -> Path:
    """Move `path` into `folder/quarantine/` (beside, never over, a file of that name there); returns where."""
    target_dir = folder / QUARANTINE
    target_dir.mkdir(exist_ok=True)
    target, n = target_dir / path.name, 0
    while target.exists():
        n += 1
        target = target_dir / f"{path.stem}.{n}{path.suffix}"
    path.rename(target)
    return target


def remove_temporaries(folder: Path) -> None:
    """Delete what a killed write left in a dataset folder: hidden temporaries of episodes and of the manifest."""
    remove_stale([*(folder / EPISODES).glob(".*.tmp*"), *folder.glob(f".{MANIFEST}.*.tmp*")])


def warn(message: str) -> None:
    """One `warning:` line on stderr."""
    print(f"warning: {message}", file=sys.stderr)
