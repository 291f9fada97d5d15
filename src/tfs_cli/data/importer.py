"""Import a user's own HDF5 episodes (e.g. a real xArm with Xense sensors) by a mapping file.

Every stream has its own timestamps and rate. The episode clock covers the span all streams
cover: frames at 30 Hz, wrench at 4 samples per frame (120 Hz). Images and tactile fields take
the latest sample at or before each tick (no invented images); wrench, state and action are
interpolated linearly. Each imported episode is written in schema 2, with an empty `estimate_error`
(no scripted demonstrator), and validated as it is written.

A re-run is idempotent, keyed by each source file's identity: its episode records `source_file`
(the resolved path) and `source_sha256`. A file whose content was imported already (under any
name) is skipped; a new one gets the next unused seed; a file whose content changed since it was
imported is refused before anything is written. The mapping is checked whole before anything
is created. See examples/real_xarm_mapping.yaml.
"""

from __future__ import annotations

import fnmatch
import hashlib
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from tfs_cli import __version__
from tfs_cli.atomic import atomic_path
from tfs_cli.config import parse_mapping
from tfs_cli.data.episode import ACTION_NAMES, SCHEMA_VERSION, Episode, read_attrs, write_episode
from tfs_cli.data.manifest import (
    EPISODES,
    MANIFEST,
    EpisodeEntry,
    Manifest,
    episode_name,
    remove_temporaries,
    scan,
)
from tfs_cli.data.schema import check_appendable
from tfs_cli.data.validate import validate_file
from tfs_cli.errors import TfsError

FRAME_HZ, WRENCH_PER_FRAME = 30, 4
REQUIRED_STREAMS = ("tactile", "wrench", "state", "action")
EXAMPLE = "see examples/real_xarm_mapping.yaml"
KEYS = {"task", "setting", "files", "time_unit", "streams", "attributes"}
STREAM_KEYS = {"rgb": {"key", "time"}, "tactile": {"key", "keys", "time", "scale"}, "wrench": {"key", "time"},
               "state": {"key", "time", "names"}, "action": {"key", "time"}}
ATTRIBUTES = {"success", "score"}          # ours, copied from the source's root attribute the mapping names
SHAPES = {                                 # what a source array must be: (its description, its check)
    "time": ("(N,) timestamps", lambda d: d.ndim == 1),
    "rgb": ("(N, H, W, 3) uint8", lambda d: d.ndim == 4 and d.shape[3] == 3 and d.dtype == np.uint8),
    "tactile": ("(N, 2, 35, 20, 3)", lambda d: d.shape[1:] == (2, 35, 20, 3)),
    "tactile keys": ("(N, 35, 20, 3) per finger", lambda d: d.shape[1:] == (35, 20, 3)),
    "wrench": ("(N, 6)", lambda d: d.shape[1:] == (6,)),
    "state": ("(N, D)", lambda d: d.ndim == 2),
    "action": ("(N, 7)", lambda d: d.shape[1:] == (7,)),
}


def load_mapping(path: Path) -> dict[str, Any]:
    """The mapping file, checked whole (`check_mapping`)."""
    if not path.is_file():
        raise TfsError(f"mapping file {path} does not exist: {EXAMPLE}")
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise TfsError(f"mapping {path} cannot be read as text ({exc.__class__.__name__}): give a YAML file, "
                       f"{EXAMPLE}") from None
    mapping = parse_mapping(text, f"mapping {path}")
    check_mapping(mapping, f"mapping {path}")
    return mapping


def check_mapping(mapping: dict[str, Any], where: str) -> None:
    """A TfsError naming the first unknown or ill-typed key and the fix; numbers given as text (YAML
    reads 1e-9 without a dot as text) become floats in place."""
    _known(mapping, KEYS, "", where)
    if not _text(mapping.get("task")):
        raise TfsError(f"{where}: `task` is {_shown(mapping.get('task'))}: name the task the episodes record, "
                       "e.g. `task: real_wiping`")
    for key, example in (("setting", "real robot"), ("files", '"*.hdf5"')):
        if key in mapping and not _text(mapping[key]):
            raise TfsError(f"{where}: `{key}` is {_shown(mapping[key])}, expected text, e.g. `{key}: {example}`")
    if "time_unit" in mapping:
        mapping["time_unit"] = _number(mapping["time_unit"], "time_unit", where, positive=True,
                                       fix="give the seconds per unit of the timestamps, e.g. 1.0e-9 for ns")
    streams = mapping.get("streams")
    if not isinstance(streams, dict) or not streams:
        raise TfsError(f"{where}: `streams` is {_shown(streams)}, expected a mapping of tactile, wrench, state, "
                       f"action (and rgb) to their keys: {EXAMPLE}")
    _known(streams, STREAM_KEYS, "streams.", where)
    missing = [s for s in REQUIRED_STREAMS if s not in streams]
    if missing:
        raise TfsError(f"{where} lacks streams {', '.join(missing)}: every episode needs tactile, wrench, state, action")
    for name, spec in streams.items():
        _check_stream(name, spec, where)
    attributes = mapping.get("attributes", {})
    if not isinstance(attributes, dict):
        raise TfsError(f"{where}: `attributes` is {_shown(attributes)}, expected a mapping such as "
                       "`attributes: {success: success}`")
    _known(attributes, ATTRIBUTES, "attributes.", where)
    for ours, theirs in attributes.items():
        if not _text(theirs):
            raise TfsError(f"{where}: `attributes.{ours}` is {_shown(theirs)}: name your files' root attribute")


def _check_stream(name: str, spec: Any, where: str) -> None:
    at = f"streams.{name}"
    if not isinstance(spec, dict):
        raise TfsError(f"{where}: `{at}` is {_shown(spec)}, expected a mapping with `key` and `time`: {EXAMPLE}")
    _known(spec, STREAM_KEYS[name], f"{at}.", where)
    if "keys" in spec:
        keys = spec["keys"]
        if "key" in spec or not (isinstance(keys, list) and len(keys) == 2 and all(map(_text, keys))):
            raise TfsError(f"{where}: `{at}.keys` is {_shown(keys)}: give the two fingers' keys [left, right], "
                           "or one (N, 2, 35, 20, 3) `key`, not both")
    for key in ("time",) if "keys" in spec else ("key", "time"):
        if not _text(spec.get(key)):
            what = "its timestamps" if key == "time" else "its array"
            raise TfsError(f"{where}: `{at}.{key}` is {_shown(spec.get(key))}: give the path of {what} in your files")
    if "scale" in spec:
        spec["scale"] = _number(spec["scale"], f"{at}.scale", where, fix="give the factor to mm, e.g. 1.0")
    names = spec.get("names", [])
    if not (isinstance(names, list) and all(map(_text, names))):
        raise TfsError(f"{where}: `{at}.names` is {_shown(names)}: give a list with one name per state column")


def _known(section: dict, allowed: Any, prefix: str, where: str) -> None:
    unknown = [k for k in section if k not in allowed]
    if unknown:
        raise TfsError(f"{where}: unknown key {prefix + str(unknown[0])!r}: use {', '.join(sorted(allowed))}")


def _text(value: Any) -> bool:
    return isinstance(value, str) and value.strip() != ""


def _number(value: Any, key: str, where: str, fix: str, positive: bool = False) -> float:
    """`value` (a number, or text such as "1e-9") as a finite float; else a TfsError naming `key`."""
    try:
        number = math.nan if isinstance(value, bool) else float(value)
    except (TypeError, ValueError):
        number = math.nan
    if not math.isfinite(number) or (positive and number <= 0):
        raise TfsError(f"{where}: `{key}` is {_shown(value)}, expected a {'positive' if positive else 'finite'} "
                       f"number: {fix}")
    return number


def _shown(value: Any) -> str:
    """A short repr of a user's value (its type when long), never cut mid-way."""
    if value is None:
        return "missing"
    text = repr(value)
    return text if len(text) <= 40 else f"a {type(value).__name__}"


def _read(f: h5py.File, key: str, where: str, stream: str, shape: str) -> np.ndarray:
    """The non-empty numeric dataset `key` of `f`, checked against SHAPES[shape]."""
    item = f.get(key)
    if item is None:
        raise TfsError(f"{where} has no {key!r}: fix the key in the mapping file")
    what, fits = SHAPES[shape]
    if not isinstance(item, h5py.Dataset) or item.dtype.kind not in "biuf" or item.ndim == 0 or not fits(item):
        found = f"{item.dtype} {item.shape}" if isinstance(item, h5py.Dataset) else "a group"
        raise TfsError(f"{where}: {key!r} is {found}, expected {what} for streams.{stream}: map the stream's array")
    if len(item) == 0:
        raise TfsError(f"{where}: {key!r} is empty: map a stream with samples")
    return item[()]


def hold(times: np.ndarray, values: np.ndarray, ticks: np.ndarray) -> np.ndarray:
    """The latest sample at or before each tick."""
    index = np.clip(np.searchsorted(times, ticks, side="right") - 1, 0, len(times) - 1)
    return values[index]


def linear(times: np.ndarray, values: np.ndarray, ticks: np.ndarray) -> np.ndarray:
    """Per-column linear interpolation of values (N, ...) at ticks."""
    flat = values.reshape(len(values), -1).astype(np.float64)
    out = np.stack([np.interp(ticks, times, flat[:, c]) for c in range(flat.shape[1])], 1)
    return out.reshape((len(ticks),) + values.shape[1:])


def _streams(f: h5py.File, mapping: dict[str, Any], where: str) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Each stream's (times s from the earliest sample of any stream, values (N, ...))."""
    unit, streams = float(mapping.get("time_unit", 1.0)), mapping["streams"]
    stamps = {name: _read(f, spec["time"], where, name, "time") for name, spec in streams.items()}
    origin = min(s[0] for s in stamps.values())       # subtract before scaling: ns since 1970 lose µs in float64
    raw = {}
    for name, spec in streams.items():
        times = (stamps[name] - origin).astype(np.float64) * unit
        if "keys" in spec:
            values = np.stack([_read(f, k, where, name, "tactile keys") for k in spec["keys"]], axis=1)
        else:
            values = _read(f, spec["key"], where, name, name)
        if len(times) != len(values):
            raise TfsError(f"{where}: {spec.get('key', spec.get('keys'))} has {len(values)} rows but {len(times)} timestamps")
        if np.any(np.diff(times) <= 0):
            raise TfsError(f"{where}: timestamps {spec['time']!r} are not strictly increasing")
        if not np.isfinite(values).all():
            raise TfsError(f"{where}: streams.{name} holds NaN or inf values: fix or drop the file")
        raw[name] = (times, values * spec.get("scale", 1.0) if name == "tactile" else values)
    return raw


def _copied(f: h5py.File, mapping: dict[str, Any], where: str) -> dict[str, Any]:
    """Our attributes (success, score) from the source's root attributes the mapping names."""
    copied = {}
    for ours, theirs in mapping.get("attributes", {}).items():
        if theirs in f.attrs:
            value = np.asarray(f.attrs[theirs])
            if value.shape != () or value.dtype.kind not in "biuf" or not np.isfinite(value):
                raise TfsError(f"{where}: attribute {theirs!r} is not a number: fix it or `attributes.{ours}`")
            copied[ours] = value.item()
    return copied


def import_file(path: Path, mapping: dict[str, Any], seed: int, sha256: str = "") -> Episode:
    """One foreign file → one tfs Episode on the 30 Hz / 120 Hz clock; `sha256` (hex) of the file is recorded."""
    streams, where = mapping["streams"], str(path)
    try:
        with h5py.File(path, "r") as f:
            raw, attrs = _streams(f, mapping, where), _copied(f, mapping, where)
    except OSError as exc:
        raise TfsError(f"{where} is not a readable HDF5 file ({str(exc).splitlines()[0]}): remove it from the folder "
                       "or narrow `files:` in the mapping") from None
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
                     "frames": frames, "duration_s": frames / FRAME_HZ, "source_file": str(path.resolve()),
                     "source_sha256": sha256, "expert_finished": True, "failure": "", "estimate_error": {}}
    if len(state_names) != arrays["obs/state"].shape[1]:
        raise TfsError(f"mapping names {len(state_names)} state columns, {where} has {arrays['obs/state'].shape[1]}: "
                       "give one name per column in streams.state.names")
    return Episode(arrays, episode_attrs, {"obs/state": list(state_names), "action": ACTION_NAMES,
                                           "obs/wrench": ["fx", "fy", "fz", "tx", "ty", "tz"]})


def file_sha256(path: Path) -> str:
    """The hex sha256 of a file's bytes."""
    try:
        with path.open("rb") as f:
            return hashlib.file_digest(f, "sha256").hexdigest()
    except OSError as exc:
        raise TfsError(f"{path} cannot be read ({exc.strerror}): fix its permissions or move it away") from None


def source_files(source: Path, pattern: str) -> list[Path]:
    files = sorted(p for p in source.iterdir() if p.is_file() and fnmatch.fnmatch(p.name, pattern))
    if not files:
        raise TfsError(f"{source} holds no files matching {pattern!r}: fix `files:` in the mapping")
    return files


def _held(out: Path, manifest: Manifest) -> dict[str, dict[str, Any]]:
    """Root attributes of each episode of `out` by file, in manifest order, once `manifest` lists exactly the
    episode files (a kill between an episode's rename and the manifest's leaves one unlisted; saved when it
    changed); a TfsError for a file it cannot read, whose source is then unknown."""
    before = [e.file for e in manifest.episodes]
    manifest, unreadable = scan(out, manifest)
    if unreadable:
        path, why = next(iter(unreadable.items()))
        raise TfsError(f"{path} is not a readable episode ({why}), so which source it holds is unknown: move it "
                       f"out of {out / EPISODES} and run again")
    manifest.episodes.sort(key=lambda e: e.file)
    if [e.file for e in manifest.episodes] != before:
        manifest.save(out)
    return {e.file: read_attrs(out / e.file) for e in manifest.episodes}


def _new_sources(files: list[Path], attrs: dict[str, dict[str, Any]], out: Path) -> list[tuple[Path, str]]:
    """(file, sha256) of each of `files` whose content no episode of `out` holds, in order; a TfsError
    for a file whose content changed since it was imported under the same path."""
    held = {a["source_sha256"] for a in attrs.values() if a.get("source_sha256")}
    by_path = {str(Path(a["source_file"]).resolve()): (index, name, a.get("source_sha256"))
               for index, (name, a) in enumerate(attrs.items()) if "source_file" in a}
    new = []
    for path in files:
        digest = file_sha256(path)
        if digest in held:
            continue
        index, name, old = by_path.get(str(path.resolve()), (0, "", None))
        if old:
            raise TfsError(f"{path} changed since it was imported as {name} (sha256 {old[:12]}…, now "
                           f"{digest[:12]}…): restore it, or drop that episode (`tfs dataset drop {out} --index "
                           f"{index}`) and run again to import the new content")
        if not name:                          # else imported before hashes were recorded: kept as it is
            held.add(digest)
            new.append((path, digest))
    return new


def _next_seed(out: Path, manifest: Manifest) -> int:
    """The seed after every one the dataset uses whose episode file name is free."""
    seed = max(manifest.used_seeds, default=-1) + 1
    while (out / EPISODES / episode_name(seed)).exists():
        seed += 1
    return seed


def import_folder(source: Path, mapping: dict[str, Any], out: Path,
                  progress: Callable[[int, int], None] | None = None) -> tuple[Manifest, int]:
    """Import every mapped file of `source` whose content `out` does not hold yet into the dataset folder
    `out` (created with its first episode) by `mapping` (from `load_mapping`); returns the manifest and the
    number of new episodes. `progress(done, total)` is called with the files handled so far."""
    files = source_files(source, mapping.get("files", "*.h*5"))
    remove_temporaries(out)                   # of a killed import
    manifest = Manifest.load(out) if (out / MANIFEST).exists() else Manifest(
        task=mapping["task"], setting=mapping.get("setting", "imported"), preset="imported", rgb="rgb" in mapping["streams"],
        base_seed=0, task_spec={"mapping": mapping, "source": str(source)}, sim={})
    new = _new_sources(files, _held(out, manifest), out)
    if new:
        check_appendable(out, manifest.schema_version, "import into a new folder (another --out)")
    done = len(files) - len(new)
    for path, digest in new:
        if progress is not None:
            progress(done, len(files))
        seed = _next_seed(out, manifest)
        episode = import_file(path, mapping, seed, digest)
        target = out / EPISODES / episode_name(seed)
        with atomic_path(target) as tmp:
            try:
                write_episode(tmp, episode)
            except ValueError as exc:
                raise TfsError(f"{path} does not import ({exc}): check the mapping's keys and scale") from None
            problems = validate_file(tmp)
            if problems:
                raise TfsError(f"{path} imports with problems: {problems[0].check}: {problems[0].message}")
        manifest.episodes.append(EpisodeEntry.from_attrs(f"{EPISODES}/{target.name}", episode.attrs))
        manifest.save(out)
        done += 1
    if progress is not None:
        progress(done, len(files))
    return manifest, len(new)
