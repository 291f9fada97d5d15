"""Fitting the reference methods `mean` and `replay` (`tfs train policy --method mean|replay --task S`):
without gradient steps, from the training episodes a learned method of the setting reads, into a run
folder: `config.yaml` (method, tasks, store, the episodes' seeds) and `model.safetensors`, as
`tfs_cli.methods.reference.runtime` reads them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml
from safetensors.numpy import save_file

from tfs_cli.atomic import atomic_path
from tfs_cli.data.store import TrainingStore
from tfs_cli.inputs import ACTION_DIM
from tfs_cli.train.policy import episode_split
from tfs_cli.vocabulary import MEAN
from tfs_cli.workspace import CONFIG, MODEL


def fit_reference(method: str, store_path: Path, tasks: list[str] | None) -> tuple[dict[str, np.ndarray], dict]:
    """(tensors, meta) of `mean` or `replay` over the store's training episodes of `tasks` (all
    when None), selected as `tfs train policy` selects them; the validation split is not read."""
    store = TrainingStore(store_path)
    try:
        episodes = episode_split(store, tasks)[0]
        demos = [store.episode("action", int(i)).astype(np.float32) for i in episodes]
        seeds = store.episodes["seed"][episodes]
    finally:
        store.close()
    if method == MEAN:
        tensors = {"mean": np.concatenate(demos).mean(0, dtype=np.float64).astype(np.float32)}
    else:
        lengths = np.array([len(d) for d in demos], np.int64)
        actions = np.zeros((len(demos), int(lengths.max()), ACTION_DIM), np.float32)
        for row, demo in zip(actions, demos, strict=True):
            row[: len(demo)] = demo
        tensors = {"actions": actions, "lengths": lengths}
    meta = {"tasks": tasks, "store": str(store_path), "episodes": {"train": len(demos), "valid": 0},
            "frames": int(sum(len(d) for d in demos)), "seeds": [int(s) for s in seeds]}
    return tensors, meta


def write_reference(method: str, store_path: Path, out: Path, tasks: list[str] | None) -> dict:
    """Fit `mean` or `replay` and write its run folder (config.yaml, then model.safetensors,
    each atomically); returns the config's meta."""
    tensors, meta = fit_reference(method, store_path, tasks)
    with atomic_path(out / CONFIG) as tmp:
        tmp.write_text(yaml.safe_dump({"model": method, "meta": meta}, sort_keys=False))
    with atomic_path(out / MODEL) as tmp:
        save_file(tensors, str(tmp))
    return meta
