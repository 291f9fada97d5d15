"""The arrays behind the latent figures (paper Fig. 5), made by running a trained world model over
episodes of a training store; `drawing.py` draws them (docs/figures.md explains how to read them).

Fig. 5(a) `latent_timelines`: over each held-out episode of a task, the current latent z_t and the
forecast made at t of z_{t+Δ} (the last element of the predictor's chunk, from what the run time
has at t), both projected on the first principal component of the episode's z; the contact-stage
transitions are the frames where `privileged/stage` changes. `anticipation_leads` measures, per transition,
how many frames earlier the forecast curve crosses halfway through its change than z does.
Fig. 5(b) `primitive_embeddings`: temporal max-pool of z over each primitive episode.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from tfs_cli.data.episode import read_attrs, read_episode
from tfs_cli.data.store import TrainingStore
from tfs_cli.errors import TfsError
from tfs_cli.evaluate.episodes import episode_file, pick_episodes
from tfs_cli.inputs import causal_wrench, history_rows
from tfs_cli.nets.wm import TacForceWM
from tfs_cli.train.wm import CONDITION_STREAMS

MIN_CHANGE = 0.1        # a transition counts when the current curve moves by this fraction of its episode range
MIN_HELD_OUT = 10       # held-out primitive episodes needed before Fig. 5(b) falls back to all of them


def condition_stream(model: TacForceWM) -> str | None:
    """The store stream (`obs/...`) the model's condition encodes; None for the unconditioned model."""
    stream = CONDITION_STREAMS.get(model.condition)
    return stream.removeprefix("frames/") if stream else None


@torch.no_grad()
def episode_z(model: TacForceWM, tactile: np.ndarray, batch: int = 256) -> np.ndarray:
    """One episode's tactile (T, 2, 35, 20, 3) mm → its latents z (T, D)."""
    model.eval()
    return torch.cat([model.tokenizer(torch.from_numpy(tactile[s: s + batch]))
                      for s in range(0, len(tactile), batch)]).numpy()


@torch.no_grad()
def episode_forecast(model: TacForceWM, z: np.ndarray, condition: np.ndarray | None, batch: int = 256) -> np.ndarray:
    """The forecast of z_{t+Δ} made at each frame t (T, D) from the episode's z (T, D) and the stream
    its condition encodes (`condition_stream`: store-layout wrench (T, 4, 6), state (T, S), RGB
    (T, h, w, 3) uint8; None for none), with only what the run time has at t: the last H frames,
    the first repeated before frame H — as `tfs_cli.train.wm.write_latents` and `StreamingWM` do."""
    model.eval()
    frames = len(z)
    z_t = torch.from_numpy(z)
    if model.condition == "wrench":
        stream = torch.from_numpy(causal_wrench(condition, np.zeros(frames, int)))
    elif model.condition in ("state", "rgb"):            # encoded frame by frame: once per frame, then gathered
        stream = torch.cat([model.encoder(torch.from_numpy(condition[s: s + batch])[None])[0]
                            for s in range(0, frames, batch)])
    ahead = []
    for start in range(0, frames, batch):
        t = np.arange(start, min(start + batch, frames))
        rows = history_rows(t, np.zeros_like(t), model.horizon)                   # (B, H), clamped to frame 0
        if model.condition in ("state", "rgb"):
            chunk = model.predictor(z_t[rows], stream[rows])
        else:
            chunk = model.chunk_forecast(z_t[rows], stream[rows].reshape(len(t), -1, 6) if model.condition == "wrench"
                                         else None)
        ahead.append(chunk[:, -1])
    return torch.cat(ahead).numpy()


def crossing_frame(curve: np.ndarray, start: int, stop: int, level: float, rising: bool) -> float | None:
    """The first (sub-)frame in [start, stop] where `curve` reaches `level` from below (`rising`)
    or above, linearly interpolated between frames; None when it never does."""
    segment = curve[start: stop + 1] if rising else -curve[start: stop + 1]
    target = level if rising else -level
    if segment[0] >= target:
        return float(start)
    reached = np.flatnonzero(segment >= target)
    if len(reached) == 0:
        return None
    k = int(reached[0])
    return float(start + k - 1 + (target - segment[k - 1]) / (segment[k] - segment[k - 1]))


def half_change(curve: np.ndarray, start: int, stop: int) -> tuple[float, float | None]:
    """A curve's change over frames [start, stop] — mean of the last quarter minus mean of the
    first — and the first (sub-)frame where it crosses halfway through that change."""
    quarter = max(1, (stop - start + 1) // 4)
    before, after = curve[start: start + quarter].mean(), curve[stop - quarter + 1: stop + 1].mean()
    return float(after - before), crossing_frame(curve, start, stop, (before + after) / 2, after > before)


def anticipation_leads(current: np.ndarray, predicted: np.ndarray, transitions: np.ndarray, window: int,
                       ) -> list[float | None]:
    """Per transition frame k: t½(current) − t½(predicted) in frames, positive when the forecast
    changes first. Each curve's change and halfway crossing t½ are taken over [k − w, k + w]
    (`half_change`; w = `window`, shortened to half the gap to a neighbouring transition). None
    where the current curve moves by less than MIN_CHANGE of its episode range there (PC 1 shows
    no transition) or a curve never crosses."""
    span = float(current.max() - current.min()) or 1.0
    edges = np.concatenate([[-2 * window], transitions, [len(current) - 1 + 2 * window]])
    leads: list[float | None] = []
    for i, k in enumerate(transitions):
        w = int(min(window, (k - edges[i]) // 2, (edges[i + 2] - k) // 2))
        start, stop = max(0, k - w), min(len(current) - 1, k + w)
        change, t_current = half_change(current, start, stop)
        _, t_predicted = half_change(predicted, start, stop)
        visible = abs(change) >= MIN_CHANGE * span and t_current is not None and t_predicted is not None
        leads.append(float(t_current - t_predicted) if visible else None)
    return leads


def stage_transitions(stage: np.ndarray) -> np.ndarray:
    """Frames (K,) at which the contact stage (T,) changes."""
    return np.flatnonzero(np.diff(stage.astype(int))) + 1


def latent_timelines(model: TacForceWM, store: TrainingStore, store_path: Path, task: str) -> list[dict]:
    """Fig. 5(a) for every held-out episode of `task` (its training episodes when none is held
    out; [] when it has none). Each: current, predicted, difference (T,) on PC 1 of the episode's z
    (the difference is predicted − current); transitions (K,) frames; leads (K,) frames or None."""
    from sklearn.decomposition import PCA

    episodes, split = pick_episodes(store, task)
    stream = condition_stream(model)
    timelines = []
    for index in map(int, episodes):
        episode = read_episode(episode_file(store, store_path, index), ["privileged/stage"])
        if "privileged/stage" not in episode.arrays:
            raise TfsError(f"{task} episode {index} has no privileged/stage: Fig. 5(a) marks the simulator's stages")
        z = episode_z(model, store.episode("obs/tactile", index))
        ahead = episode_forecast(model, z, store.episode(stream, index) if stream else None)
        pca = PCA(1).fit(z)
        current, predicted = pca.transform(z)[:, 0], pca.transform(ahead)[:, 0]
        frame_hz = float(episode.attrs.get("frame_hz", 30.0))
        transitions = stage_transitions(episode.arrays["privileged/stage"])
        timelines.append({"task": task, "episode": index, "seed": int(store.episodes["seed"][index]), "split": split,
                          "frame_hz": frame_hz, "explained_variance": float(pca.explained_variance_ratio_[0]),
                          "current": current, "predicted": predicted, "difference": predicted - current,
                          "transitions": transitions,
                          "leads": anticipation_leads(current, predicted, transitions, int(round(frame_hz)))})
    return timelines


def primitive_embeddings(model: TacForceWM, store: TrainingStore, store_path: Path) -> dict | None:
    """Fig. 5(b): embeddings (N, D) = max over time of z per primitives episode, their kinds
    (press / twist / slide) and whether they are the held-out ones; None without primitives."""
    episodes = store.task_episodes(["primitives"], "valid")
    held_out = len(episodes) >= MIN_HELD_OUT
    if not held_out:
        episodes = np.union1d(episodes, store.task_episodes(["primitives"], "train"))
    if not len(episodes):
        return None
    kinds = [str(read_attrs(episode_file(store, store_path, int(i))).get("primitive", "?")) for i in episodes]
    embeddings = np.stack([episode_z(model, store.episode("obs/tactile", int(i))).max(0) for i in episodes])
    return {"episodes": episodes, "kinds": kinds, "held_out": held_out, "embeddings": embeddings}


def tsne_points(embeddings: np.ndarray, seed: int = 0) -> np.ndarray:
    """(N, D) → (N, 2) t-SNE coordinates (perplexity ≤ 30, below N / 3)."""
    from sklearn.manifold import TSNE

    perplexity = float(min(30.0, max(1.0, (len(embeddings) - 1) / 3)))
    return TSNE(2, perplexity=perplexity, init="pca", random_state=seed).fit_transform(embeddings)


def silhouette(embeddings: np.ndarray, labels: list[str]) -> float | None:
    """Silhouette score (euclidean) of `labels` on `embeddings` (N, D); None with fewer than two kinds."""
    from sklearn.metrics import silhouette_score

    if not 2 <= len(set(labels)) < len(labels):
        return None
    return float(silhouette_score(embeddings, labels))
