"""`tfs validate`: check episode files (and a dataset's manifest) against their schema (1 or 2).

Files are checked one at a time and arrays dataset by dataset, so memory stays bounded by the
largest array of one episode. A file that is not readable HDF5 (truncated, corrupt, not HDF5)
is one problem, never an exception. A dataset holds one schema: episodes (or a manifest) of
another are a problem.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from tfs_cli.data.episode import LAYOUT, REQUIRED, SCHEMAS, TACTILE_ENCODING
from tfs_cli.data.manifest import MANIFEST, episode_paths, manifest_data
from tfs_cli.data.schema import schemas_text
from tfs_cli.errors import first_line

JSON_ATTRS = ("events",)
ROW_SHAPES = {"obs/tactile": (2, 35, 20, 3), "obs/wrench": (6,), "action": (7,),
              "action_abs": (10,), "time/frame": (), "time/wrench": (), "privileged/progress": (),
              "privileged/stage": ()}


@dataclass
class Problem:
    file: str
    check: str
    message: str


def validate_file(path: Path) -> list[Problem]:
    """Every schema problem of one episode file (empty when clean)."""
    return _validate_file(path)[1]


def _validate_file(path: Path) -> tuple[int | None, list[Problem]]:
    """(the file's schema version, None when unknown or unreadable; its problems)."""
    name = str(path)
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        return None, [Problem(name, "readable", f"not a readable HDF5 file ({first_line(exc)})")]
    problems: list[Problem] = []
    schema = None

    def bad(check: str, message: str) -> None:
        problems.append(Problem(name, check, message))

    try:
        with f:
            version = f.attrs.get("schema_version")
            if isinstance(version, (int, np.integer)) and int(version) in SCHEMAS:
                schema = int(version)
            else:
                bad("schema", f"schema_version is {version!r}, expected one of {', '.join(map(str, SCHEMAS))}")
            if schema == 2:
                _check_estimate_error(f.attrs.get("estimate_error"), bad)
            for key in JSON_ATTRS:
                value = f.attrs.get(key)
                if value is None:
                    bad("attributes", f"attribute {key!r} is missing")
                    continue
                try:
                    json.loads(value)
                except (TypeError, ValueError):
                    bad("attributes", f"attribute {key!r} is not valid JSON")
            missing = [k for k in REQUIRED if k not in f]
            for key in missing:
                bad("presence", f"{key} is missing")
            frames = len(f["time/frame"]) if "time/frame" in f else None
            ratio = int(round(f.attrs.get("wrench_hz", 120) / f.attrs.get("frame_hz", 30)))
            for key in [k for k in LAYOUT if k in f]:
                _check_array(f, key, frames, ratio, bad)
            if "time/frame" in f and "time/wrench" in f:
                _check_clocks(f, bad)
    except (OSError, KeyError, ValueError, RuntimeError) as exc:   # damage found mid-read
        bad("readable", f"damaged while reading ({first_line(exc)})")
    return schema, problems


def _check_estimate_error(value: Any, bad) -> None:
    """Schema 2: `estimate_error` is a JSON object of numbers or lists of numbers ({} without an estimate)."""
    if value is None:
        bad("attributes", "attribute 'estimate_error' is missing: schema 2 episodes need it "
                          "(a JSON object, {} without a demonstrator estimate)")
        return
    try:
        data = json.loads(value)
    except (TypeError, ValueError):
        bad("attributes", "attribute 'estimate_error' is not valid JSON")
        return
    if not isinstance(data, dict):
        bad("attributes", f"attribute 'estimate_error' is a JSON {type(data).__name__}, expected an object")
        return
    wrong = [k for k, v in data.items() if not (all(map(_number, v)) if isinstance(v, list) else _number(v))]
    if wrong:
        bad("attributes", f"estimate_error {', '.join(wrong)}: expected finite numbers or lists of them")


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _check_array(f: h5py.File, key: str, frames: int | None, ratio: int, bad) -> None:
    dataset = f[key]
    expected_dtype = LAYOUT[key][0]
    if dataset.dtype != np.dtype(expected_dtype):
        bad("dtype", f"{key} is {dataset.dtype}, expected {expected_dtype}")
    shape = dataset.shape
    if key == "obs/rgb":
        if len(shape) != 4 or shape[3] != 3:
            bad("shape", f"obs/rgb has shape {shape}, expected (T, H, W, 3)")
    elif key in ROW_SHAPES and shape[1:] != ROW_SHAPES[key]:
        bad("shape", f"{key} has shape {shape}, expected (T, {', '.join(map(str, ROW_SHAPES[key]))})")
    elif key == "obs/state":
        names = dataset.attrs.get("names")
        if len(shape) != 2 or names is None or len(names) != shape[1]:
            bad("shape", f"obs/state has shape {shape} and {None if names is None else len(names)} names: "
                         "expected (T, D) with D names")
    if frames is not None and key != "time/wrench":          # time/wrench is checked with the clocks
        rows = frames * ratio if key == "obs/wrench" else frames
        if len(dataset) != rows:
            bad("frames", f"{key} has {len(dataset)} rows, expected {rows} for {frames} frames")
    if key == "obs/tactile" and dataset.attrs.get("encoding") != TACTILE_ENCODING:
        bad("encoding", f"obs/tactile encoding is {dataset.attrs.get('encoding')!r}, expected {TACTILE_ENCODING!r}")
    if dataset.dtype.kind == "f":
        data = dataset[()]
        if not np.isfinite(data).all():
            bad("finite", f"{key} holds {int((~np.isfinite(data)).sum())} NaN or inf values")


def _check_clocks(f: h5py.File, bad) -> None:
    frame_t, wrench_t = f["time/frame"][()], f["time/wrench"][()]
    if len(frame_t) == 0:
        bad("frames", "the episode has no frames")
        return
    frame_hz, wrench_hz = f.attrs.get("frame_hz", 30), f.attrs.get("wrench_hz", 120)
    ratio = int(round(wrench_hz / frame_hz))
    if len(wrench_t) != ratio * len(frame_t):
        bad("rates", f"{len(wrench_t)} wrench samples for {len(frame_t)} frames, expected {ratio}:1")
    for key, times, rate in (("time/frame", frame_t, frame_hz), ("time/wrench", wrench_t, wrench_hz)):
        steps = np.diff(times)
        if len(steps) and not (steps > 0).all():
            bad("timestamps", f"{key} is not strictly increasing ({int((steps <= 0).sum())} steps)")
        elif len(steps) and np.abs(steps - 1.0 / rate).max() > 0.25 / rate:
            bad("timestamps", f"{key} drifts from {rate:g} Hz (step {steps.min():.4f}-{steps.max():.4f} s)")


def validate_path(path: Path) -> tuple[list[Path], list[Problem], dict[int, int]]:
    """Validate one episode file, a folder of them, or a dataset folder (with its manifest);
    returns the files, the problems and the number of episodes of each schema."""
    files = [path] if path.is_file() else episode_paths(path)
    problems = [] if files else [Problem(str(path), "episodes", "holds no episode files")]
    schemas: dict[int, int] = {}
    for file in files:
        schema, found = _validate_file(file)
        problems += found
        if schema is not None:
            schemas[schema] = schemas.get(schema, 0) + 1
    schemas = dict(sorted(schemas.items()))
    if len(schemas) > 1:
        problems.append(Problem(str(path), "schema", f"episodes mix schemas {schemas_text(schemas)}: a dataset "
                                                     "holds one; collect the old episodes again into a new folder"))
    manifest = path / MANIFEST
    if manifest.exists():
        problems += _check_manifest(path, manifest, files, list(schemas))
    return files, problems, schemas


def _check_manifest(root: Path, manifest: Path, files: list[Path], schemas: list[int]) -> list[Problem]:
    try:
        data = manifest_data(root)
    except ValueError as exc:
        return [Problem(str(manifest), "manifest", f"not a valid dataset manifest ({exc})")]
    listed = {e["file"] for e in data["episodes"]}
    problems = []
    version = data.get("schema_version", 1)
    if schemas and schemas != [version]:
        problems.append(Problem(str(manifest), "schema", f"schema_version is {version!r}, its episodes are schema "
                                                         + " and ".join(map(str, sorted(schemas)))))
    on_disk = {str(f.relative_to(root)) for f in files}
    problems += [Problem(str(manifest), "manifest", f"lists {f}, which is not on disk") for f in sorted(listed - on_disk)]
    problems += [Problem(str(manifest), "manifest", f"does not list {f}") for f in sorted(on_disk - listed)]
    counts = data.get("counts")
    episodes = counts.get("episodes") if isinstance(counts, dict) else None
    if episodes not in (None, len(listed)):
        problems.append(Problem(str(manifest), "manifest", f"counts.episodes is {episodes}, it lists {len(listed)}"))
    return problems


def as_json(files: list[Path], problems: list[Problem], schemas: dict[int, int]) -> str:
    return json.dumps({"files": len(files), "clean": not problems, "schemas": schemas,
                       "problems": [asdict(p) for p in problems]}, indent=2)
