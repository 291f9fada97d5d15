"""The privileged row's runtime: the shared chunk runtime, its "vision" stream the objects' true poses,
read each frame from the rows' tasks (the bench hands them to a policy whose `privileged` is true, as it
does the scripted experts). Nothing is rendered."""

from __future__ import annotations

import numpy as np

from tfs_cli.inputs import POSE_OBJECTS
from tfs_cli.runtime.chunk import ChunkRuntime


def object_pose_features(tasks) -> np.ndarray:
    """(B, 7·POSE_OBJECTS) float32: the tasks' privileged poses in the store's layout (unused slots zero)."""
    rows = np.zeros((len(tasks), 7 * POSE_OBJECTS), np.float32)
    for b, task in enumerate(tasks):
        poses = task.privileged_poses().reshape(-1)
        rows[b, : len(poses)] = poses
    return rows


class PrivilegedRuntime(ChunkRuntime):
    privileged = True

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.needs_rgb, self.tasks = False, []

    def reset(self, seeds: list[int], tasks=None) -> None:
        if tasks is None or len(tasks) != len(seeds):
            raise ValueError("the privileged row reads the tasks' object poses: reset(seeds, tasks) with one task a seed")
        super().reset(seeds)
        self.tasks = list(tasks)

    def frame_values(self, observation: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        values = {k: observation[k] for k in ("state", "tactile", "wrench") if k in observation}
        values["vision"] = object_pose_features(self.tasks)
        return values
