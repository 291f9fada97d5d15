"""The store episodes the figures show and their episode files, which hold what the store does not
(stages, events, primitive kinds)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from tfs_cli.data.manifest import EPISODES, episode_name
from tfs_cli.data.store import TrainingStore
from tfs_cli.errors import TfsError


def episode_file(store: TrainingStore, store_path: Path, index: int) -> Path:
    """The episode file of store episode `index`: <source>/episodes/episode_<seed>.h5, with the
    source as recorded or, when that moved, the folder of that name beside the store."""
    source = Path(json.loads(store.file.attrs["sources"])[int(store.episodes["source"][index])])
    name = episode_name(int(store.episodes["seed"][index]))
    for folder in (source, Path(store_path).parent / source.name):
        if (folder / EPISODES / name).exists():
            return folder / EPISODES / name
    raise TfsError(f"the episode file {source / EPISODES / name} of {store_path} is gone: the figures read stages, "
                   "events and primitive kinds from the dataset folders the store was built from")


def pick_episodes(store: TrainingStore, task: str) -> tuple[np.ndarray, str]:
    """The held-out episodes of `task`, else its training episodes; (indices, split name)."""
    for split in ("valid", "train"):
        episodes = store.task_episodes([task], split)
        if len(episodes):
            return episodes, split
    return np.array([], int), ""
