"""The training store every tfs trainer reads: all episodes of one or more datasets in one
chunked HDF5 file.

Layout (`store.h5`):
  frames/<stream>    all frames of all episodes, concatenated in episode order: obs/rgb (N, H, W, 3)
                     uint8, obs/tactile (N, 2, 35, 20, 3) float32 mm (decoded), obs/wrench
                     (N, 4, 6) float32 (the 120 Hz samples of each 30 Hz frame), obs/state,
                     action, action_abs, privileged/progress
  episodes/<field>   one row per episode: start (first frame's row), length, seed, source
                     (index into the `sources` attribute), success, score, split (0 train, 1 valid)
  stats/<stream>/<s> per-channel count, mean, std, min, max, q01, q99 over the train split
  features/          cached features of a frozen vision encoder (features/vision/<name>), added by
                     the first policy that needs them; world-model latents are not in the store but
                     in their run folder (`latents.h5`), attached when a policy trains
Root attributes: schema_version (of the store's layout), episode_schema (the episodes' schema; one
per store, absent from stores written before schema 2: read as 1), sources (JSON: dataset folders),
tasks (JSON: each source's task setting), valid_ratio, split_seed.
Written under a temporary name and renamed when complete; the next run removes the temporary a
killed one left beside the output.
"""

from __future__ import annotations

import glob
import hashlib
import json
from collections.abc import Callable
from pathlib import Path

import h5py
import numpy as np

from tfs_cli.atomic import atomic_path, h5_writer, remove_stale
from tfs_cli.data.episode import read_episode
from tfs_cli.data.manifest import MANIFEST, Manifest, episode_paths
from tfs_cli.data.schema import one_schema, source_schemas
from tfs_cli.errors import TfsError, first_line

STORE_SCHEMA = 1
STREAMS = ["obs/rgb", "obs/tactile", "obs/wrench", "obs/state", "action", "action_abs", "privileged/progress"]
STAT_STREAMS = ["obs/tactile", "obs/wrench", "obs/state", "action", "action_abs"]
QUANTILE_SAMPLE = 200_000       # rows per stream kept for the quantiles


def episode_files(source: Path) -> list[Path]:
    files = episode_paths(source)
    if not files:
        raise TfsError(f"{source} holds no episode files: give dataset folders made by `tfs collect`")
    return files


def _manifest(source: Path) -> Manifest | None:
    """The manifest of a dataset folder (a TfsError when it is not valid); None for a folder of episodes."""
    return Manifest.load(source) if (source / MANIFEST).exists() else None


def valid_episodes(count: int, valid_ratio: float, rng: np.random.Generator) -> set[int]:
    """Indices of the episodes held out for validation: a random `valid_ratio` of them."""
    return set(rng.permutation(count)[: int(round(valid_ratio * count))].tolist())


def _manifest_split(manifests: list[tuple[Path, Manifest | None]], files: list[tuple[int, Path]]) -> set[int] | None:
    """The valid episodes `tfs dataset split` recorded in every source's manifest, if all have one."""
    valid_files = set()
    for source, manifest in manifests:
        splits = None if manifest is None else manifest.task_spec.get("splits")
        if splits is None:
            return None
        valid = splits.get("valid") if isinstance(splits, dict) else None
        if not isinstance(valid, list) or not all(isinstance(f, str) for f in valid):
            raise TfsError(f"{source / MANIFEST}: task_spec.splits is not a recorded split: record it again with "
                           f"`tfs dataset split {source}`")
        valid_files |= {(source / f).resolve() for f in valid}
    return {i for i, (_, path) in enumerate(files) if path.resolve() in valid_files}


def build_store(sources: list[Path], out: Path, valid_ratio: float = 0.1, split_seed: int = 0,
                progress: Callable[[], None] | None = None) -> dict:
    """Convert every episode of `sources` (all of one schema) into one store file at `out`; returns a summary."""
    manifests = [(source, _manifest(source)) for source in sources]
    by_source = {source: episode_files(source) for source in sources}
    schema = one_schema({s: source_schemas(f) for s, f in by_source.items()}, "share a training store",
                        "build one store per schema")
    files = [(i, f) for i, source in enumerate(sources) for f in by_source[source]]
    rng = np.random.default_rng(split_seed)
    recorded = _manifest_split(manifests, files)          # an empty recorded valid split stays empty
    valid = valid_episodes(len(files), valid_ratio, rng) if recorded is None else recorded
    remove_stale(out.parent.glob(f".{glob.escape(out.name)}.*.tmp{out.suffix}"))    # of a killed run
    rows = {k: [] for k in ("start", "length", "seed", "source", "success", "score", "split")}
    sample = {k: [] for k in STAT_STREAMS}
    moments: dict[str, list[np.ndarray]] = {}
    with atomic_path(out) as tmp, h5_writer(tmp) as store:
        datasets: dict[str, h5py.Dataset] = {}
        total = 0
        for index, (source_id, path) in enumerate(files):
            try:
                episode = read_episode(path)
            except (OSError, KeyError, ValueError) as exc:
                raise TfsError(f"{path} cannot be read ({first_line(exc)}): run `tfs validate`") from None
            arrays = episode.arrays
            n = episode.frames
            arrays["obs/wrench"] = arrays["obs/wrench"].reshape(n, -1, 6)
            present = [k for k in STREAMS if k in arrays]
            if index and present != list(datasets):
                raise TfsError(f"{path} has streams {present}, earlier episodes {list(datasets)}: convert alike datasets")
            for key in present:
                data = arrays[key]
                if key not in datasets:
                    chunk = (64 if key != "obs/rgb" else 16,) + data.shape[1:]
                    datasets[key] = store.create_dataset(f"frames/{key}", shape=(0,) + data.shape[1:],
                                                         maxshape=(None,) + data.shape[1:], dtype=data.dtype,
                                                         chunks=chunk, compression="lzf")
                dataset = datasets[key]
                dataset.resize(total + n, axis=0)
                dataset[total: total + n] = data
            is_valid = index in valid
            for key in STAT_STREAMS:
                if is_valid or key not in arrays:
                    continue
                flat = _rows(arrays[key])
                moments.setdefault(key, []).append(np.stack([flat.sum(0), (flat.astype(np.float64) ** 2).sum(0),
                                                             flat.min(0), flat.max(0), np.full(flat.shape[1], len(flat))]))
                keep = rng.choice(len(flat), min(len(flat), QUANTILE_SAMPLE // max(len(files), 1) + 1), replace=False)
                sample[key].append(flat[keep])
            attrs = episode.attrs
            for field, value in (("start", total), ("length", n), ("seed", attrs.get("seed", -1)),
                                 ("source", source_id), ("success", bool(attrs.get("success"))),
                                 ("score", float(attrs.get("score", 0.0))), ("split", int(is_valid))):
                rows[field].append(value)
            total += n
            if progress is not None:
                progress()
        for field, values in rows.items():
            store[f"episodes/{field}"] = np.asarray(values)
        for key, parts in moments.items():
            _write_stats(store, key, np.stack(parts), np.concatenate(sample[key]))
        store.create_group("features")
        store.attrs.update({"schema_version": STORE_SCHEMA, "episode_schema": schema,
                            "sources": json.dumps([str(s) for s in sources]),
                            "tasks": json.dumps([s.name if m is None else m.task for s, m in manifests]),
                            "valid_ratio": valid_ratio, "split_seed": split_seed})
    return {"episodes": len(files), "frames": total, "valid": len(valid)}


def _rows(data: np.ndarray) -> np.ndarray:
    """A stream as (rows, channels): tactile by (dx, dy, dz), wrench by its six axes."""
    return data.reshape(-1, data.shape[-1])


def _write_stats(store: h5py.File, key: str, parts: np.ndarray, sample: np.ndarray) -> None:
    sums, squares, lows, highs, counts = parts[:, 0], parts[:, 1], parts[:, 2], parts[:, 3], parts[:, 4]
    count = counts.sum(0)
    mean = sums.sum(0) / count
    std = np.sqrt(np.maximum(squares.sum(0) / count - mean**2, 0.0))
    group = store.create_group(f"stats/{key}")
    for name, value in (("count", count), ("mean", mean), ("std", std), ("min", lows.min(0)), ("max", highs.max(0)),
                        ("q01", np.quantile(sample, 0.01, axis=0)), ("q99", np.quantile(sample, 0.99, axis=0))):
        group[name] = np.asarray(value, dtype=np.float64)


class TrainingStore:
    """Read side of a store: episode table, splits, statistics, frames (read lazily; the samplers copy what they use)."""

    def __init__(self, path: Path):
        try:
            self.file = h5py.File(path, "r")
        except BlockingIOError:
            raise TfsError(f"{path} is being written by another process (HDF5 file lock): wait for it to finish, "
                           "then run again") from None
        except OSError as exc:
            raise TfsError(f"{path} is not a readable training store ({exc.__class__.__name__}): rebuild it "
                           "with `tfs convert ... --to store`") from None
        if self.file.attrs.get("schema_version") != STORE_SCHEMA:
            raise TfsError(f"{path} is not a tfs training store of schema {STORE_SCHEMA}")
        self.episodes = {k: self.file[f"episodes/{k}"][()] for k in self.file["episodes"]}
        self._attached: dict[str, h5py.File] = {}

    def close(self) -> None:
        for file in self._attached.values():
            file.close()
        self.file.close()

    @property
    def fingerprint(self) -> str:
        """sha256 of the episode table, the streams' shapes and the root attributes but `sources` (the
        dataset folders, which may move): names this store's content in the files derived from it
        (world-model latents)."""
        digest = hashlib.sha256()
        for name in sorted(self.episodes):
            digest.update(name.encode() + np.ascontiguousarray(self.episodes[name]).tobytes())
        for key in self.streams:
            digest.update(f"{key}{self.file[f'frames/{key}'].shape}".encode())
        for name in sorted(set(self.file.attrs) - {"sources"}):
            digest.update(f"{name}={self.file.attrs[name]}".encode())
        return "sha256:" + digest.hexdigest()

    def attach(self, prefix: str, path: Path) -> None:
        """Read the datasets of the HDF5 file `path` as `prefix/<name>` (features kept outside the store)."""
        self._attached[prefix] = h5py.File(path, "r")

    def dataset(self, key: str) -> h5py.Dataset:
        """The dataset at `key`, in the store or in an attached file."""
        prefix, _, name = key.rpartition("/")
        return self._attached[prefix][name] if prefix in self._attached else self.file[key]

    def __contains__(self, key: str) -> bool:
        prefix, _, name = key.rpartition("/")
        return name in self._attached[prefix] if prefix in self._attached else key in self.file

    @property
    def streams(self) -> list[str]:
        return [k for k in STREAMS if f"frames/{k}" in self.file]

    @property
    def episode_schema(self) -> int:
        """The schema version of the episodes the store was built from (1 for stores before schema 2)."""
        return int(self.file.attrs.get("episode_schema", 1))

    @property
    def tasks(self) -> list[str]:
        """The task setting of each source dataset (index = episodes["source"])."""
        if "tasks" in self.file.attrs:
            return json.loads(self.file.attrs["tasks"])
        return [Path(s).name for s in json.loads(self.file.attrs["sources"])]

    def task_episodes(self, tasks: list[str], split: str) -> np.ndarray:
        """Episode indices of `split` whose dataset holds one of `tasks`."""
        sources = [i for i, task in enumerate(self.tasks) if task in tasks]
        return np.intersect1d(self.split(split), np.flatnonzero(np.isin(self.episodes["source"], sources)))

    def split(self, name: str) -> np.ndarray:
        """Episode indices of the `train` or `valid` split."""
        return np.flatnonzero(self.episodes["split"] == {"train": 0, "valid": 1}[name])

    def stats(self, key: str) -> dict[str, np.ndarray]:
        return {k: v[()] for k, v in self.file[f"stats/{key}"].items()}

    def episode(self, key: str, index: int) -> np.ndarray:
        start, length = int(self.episodes["start"][index]), int(self.episodes["length"][index])
        return self.file[f"frames/{key}"][start: start + length]
