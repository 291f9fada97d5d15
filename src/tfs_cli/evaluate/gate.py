"""The arrays behind the gate figure (paper Fig. 6): a policy's gate α at every frame of one episode
beside the contact signals; `drawing.py` draws them (docs/figures.md)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from tfs_cli.data.episode import read_attrs, read_episode
from tfs_cli.data.store import TrainingStore
from tfs_cli.errors import TfsError
from tfs_cli.evaluate.episodes import episode_file, pick_episodes
from tfs_cli.inputs import causal_wrench
from tfs_cli.methods.load import load_policy


def tactile_resultant(tactile: np.ndarray) -> np.ndarray:
    """(T, 2, 35, 20, 3) mm → (T,): ‖S_t − S_0‖ with S_t the marker field (dx, dy, dz) summed over
    every marker of both fingers, in mm — the load the grasp carries beyond the initial grip
    (the grip's normal fields stay nearly constant; contact loads show as summed shear)."""
    total = tactile.sum(axis=(1, 2, 3), dtype=np.float64)
    return np.linalg.norm(total - total[0], axis=1)


@torch.no_grad()
def gate_trace(policy_folder: Path, store_path: Path, task: str = "wiping_p") -> dict:
    """Fig. 6: the policy's gate α (T, d) at every frame of one `task` episode (held out, with a
    perturbation when one has), computed as the runtime would if it re-planned at that frame; its
    first principal component (T,); the tactile resultant (T,) mm; the wrist force norm (T,) N;
    the perturbation events of the episode file."""
    from sklearn.decomposition import PCA

    policy = load_policy(policy_folder)
    gate = getattr(policy.model, "gate", None)
    if gate is None or not gate.adaptive:
        raise TfsError(f"{policy_folder} is a {policy.name} run, which has no adaptive gate: Fig. 6 needs "
                       "tacforesight or an ablation that keeps the gate")
    store = TrainingStore(store_path)
    try:
        episodes, split = pick_episodes(store, task)
        if not len(episodes):
            raise TfsError(f"{store_path} holds no {task} episode: pass --task or a store with one")
        files = {int(i): episode_file(store, store_path, int(i)) for i in episodes}
        index = next((i for i, path in files.items() if read_attrs(path).get("events")), int(episodes[0]))
        keys = [k for k in ("rgb", "tactile", "wrench", "state") if f"frames/obs/{k}" in store.file]
        if policy.needs_rgb and "rgb" not in keys:
            raise TfsError(f"{store_path} holds no RGB frames, which {policy_folder} reads")
        obs = {k: store.episode(f"obs/{k}", index) for k in keys}
    finally:
        store.close()
    episode = read_episode(files[index], ["privileged/stage"])
    obs["wrench"] = causal_wrench(obs["wrench"], np.zeros(len(obs["wrench"]), int))
    policy.reset(seeds=[0])
    alpha = []
    for t in range(len(obs["state"])):
        policy.history.push(policy.frame_values({k: v[t: t + 1] for k, v in obs.items()}))
        inputs = policy.history.inputs()
        inputs["zhat"] = policy.wm.predict()
        policy.model.condition(inputs)
        alpha.append(policy.model.last_gate[0].numpy())
    alpha = np.stack(alpha)
    pca = PCA(1).fit(alpha)
    return {"task": task, "episode": index, "seed": int(episode.attrs.get("seed", -1)), "split": split,
            "method": policy.name, "frame_hz": float(episode.attrs.get("frame_hz", 30.0)),
            "events": episode.attrs.get("events", []), "stage": episode.arrays.get("privileged/stage"),
            "alpha": alpha, "gate": pca.transform(alpha)[:, 0],
            "explained_variance": float(pca.explained_variance_ratio_[0]),
            "resultant": tactile_resultant(obs["tactile"]), "force": np.linalg.norm(obs["wrench"][:, -1, :3], axis=1)}
