"""`tfs dataset merge|split|drop`: the edits users ask for most, each keeping the manifest true.

merge  copies the episodes of several datasets of one schema into a new one (files renumbered, each
       keeps its seed and task in its attributes; the manifest lists the sources);
split  records a train/valid split by episode in the manifest (`splits`), which the training
       store uses;
drop   deletes episodes by index (manifest order) or every failed one, file and entry.

An episode file none of them can read is named on stderr, left out and left in place; merge
changes nothing in its sources, split and drop only the manifest (and drop the files it drops).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from tfs_cli.data.manifest import EPISODES, MANIFEST, EpisodeEntry, Manifest, remove_temporaries, scan, warn
from tfs_cli.data.schema import one_schema, source_schemas
from tfs_cli.data.store import valid_episodes
from tfs_cli.errors import TfsError, file_error


def _open(folder: Path, left_out: str) -> Manifest:
    """The manifest of `folder` listing its readable episodes; each unreadable file is named on stderr."""
    if not (folder / MANIFEST).exists():
        raise TfsError(f"{folder} is not a tfs dataset (no {MANIFEST}): give a folder made by `tfs collect`")
    manifest, unreadable = scan(folder, Manifest.load(folder))
    for path, why in unreadable.items():
        warn(f"{path} is not a readable episode ({why}): {left_out}, left in place (`tfs validate {folder}`)")
    return manifest


def merge(sources: list[Path], out: Path) -> Manifest:
    if out.exists():
        raise TfsError(f"{out} exists: merge into a new folder")
    manifests = [_open(s, "not merged") for s in sources]
    schema = one_schema({s: source_schemas([s / e.file for e in m.episodes]) | {m.schema_version}
                         for s, m in zip(sources, manifests, strict=True)}, "be merged", "keep separate datasets")
    tmp = out.with_name(f".{out.name}.tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    try:
        (tmp / EPISODES).mkdir(parents=True)
    except OSError as exc:
        raise (file_error(exc, out) or exc) from None
    first = manifests[0]
    merged = Manifest(task="+".join(dict.fromkeys(m.task for m in manifests)),
                      setting="+".join(dict.fromkeys(m.setting for m in manifests)), preset=first.preset,
                      rgb=all(m.rgb for m in manifests), base_seed=0,
                      task_spec={"merged_from": [str(s) for s in sources]}, sim=first.sim, schema_version=schema)
    for source, manifest in zip(sources, manifests, strict=True):
        for entry in manifest.episodes:
            name = f"episode_{len(merged.episodes):06d}.h5"
            shutil.copy2(source / entry.file, tmp / EPISODES / name)
            merged.episodes.append(EpisodeEntry(**{**entry.__dict__, "file": f"{EPISODES}/{name}"}))
    merged.save(tmp)
    tmp.rename(out)
    return merged


def split(folder: Path, valid_ratio: float, seed: int) -> dict[str, list[str]]:
    manifest = _open(folder, "not in the split nor the manifest")
    remove_temporaries(folder)
    valid = valid_episodes(len(manifest.episodes), valid_ratio, np.random.default_rng(seed))
    splits = {"train": [e.file for i, e in enumerate(manifest.episodes) if i not in valid],
              "valid": [e.file for i, e in enumerate(manifest.episodes) if i in valid]}
    manifest.task_spec = {**manifest.task_spec, "splits": splits, "split_seed": seed}
    manifest.save(folder)
    return splits


def drop(folder: Path, indices: list[int] | None = None, failures: bool = False) -> list[str]:
    manifest = _open(folder, "not in the manifest")
    if indices is not None and any(not 0 <= i < len(manifest.episodes) for i in indices):
        raise TfsError(f"--index must be between 0 and {len(manifest.episodes) - 1}")
    remove_temporaries(folder)
    chosen = [e for i, e in enumerate(manifest.episodes)
              if (indices is not None and i in indices) or (failures and not e.success)]
    for entry in chosen:                 # manifest first: it never lists a file that is gone
        manifest.episodes.remove(entry)
    manifest.save(folder)
    for entry in chosen:
        (folder / entry.file).unlink(missing_ok=True)
    return [e.file for e in chosen]
