"""The arrays behind the latent and gate figures (paper Fig. 5 and Fig. 6), made by running a
trained world model or policy over episodes of a training store; `report/latent_figures.py`
plots them (docs/figures.md explains how to read them).

Fig. 5(a) `latent_timelines`: over each held-out episode of a task, the current latent z_t and the
forecast made at t of z_{t+Δ} (the last element of the predictor's chunk, from what the run time
has at t), both projected on the first principal component of the episode's z; the contact-stage
transitions are the frames where `privileged/stage` changes. `anticipation_leads` measures, per transition,
how many frames earlier the forecast curve crosses halfway through its change than z does.
Fig. 5(b) `primitive_embeddings`: temporal max-pool of z over each primitive episode.
Fig. 6 `gate_trace`: the policy's gate α at every frame of one episode, with the tactile resultant.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import torch

from tfs_cli.data.episode import read_attrs, read_episode
from tfs_cli.data.manifest import EPISODES, episode_name
from tfs_cli.data.store import TrainingStore
from tfs_cli.errors import TfsError
from tfs_cli.models.wm import TacForceWM
from tfs_cli.policies.inputs import causal_wrench, history_rows

MIN_CHANGE = 0.1        # a transition counts when the current curve moves by this fraction of its episode range
MIN_HELD_OUT = 10       # held-out primitive episodes needed before Fig. 5(b) falls back to all of them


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


@torch.no_grad()
def episode_latents(model: TacForceWM, tactile: np.ndarray, wrench: np.ndarray, batch: int = 256,
                    ) -> tuple[np.ndarray, np.ndarray]:
    """One episode's tactile (T, 2, 35, 20, 3) mm and store-layout wrench (T, 4, 6) → z (T, D) and
    the forecast of z_{t+Δ} made at each frame t (T, D), as `train.wm.write_latents` computes them."""
    if model.condition not in ("wrench", "none"):
        raise TfsError(f"the figures need a world model with --condition wrench or none, not {model.condition}")
    model.eval()
    frames = len(tactile)
    z = torch.cat([model.tokenizer(torch.from_numpy(tactile[s: s + batch])) for s in range(0, frames, batch)])
    causal = torch.from_numpy(causal_wrench(wrench, np.zeros(frames, int)))
    ahead = []
    for start in range(0, frames, batch):
        t = np.arange(start, min(start + batch, frames))
        rows = history_rows(t, np.zeros_like(t), model.horizon)                   # (B, H), clamped to frame 0
        if model.condition == "wrench":
            condition = model.encoder(causal[rows].reshape(len(t), -1, 6), causal_windows=True)
        else:
            condition = model.constant.expand(len(t), model.horizon, -1)
        ahead.append(model.predictor(z[rows], condition)[:, -1])
    return z.numpy(), torch.cat(ahead).numpy()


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
    timelines = []
    for index in map(int, episodes):
        episode = read_episode(episode_file(store, store_path, index), ["privileged/stage"])
        if "privileged/stage" not in episode.arrays:
            raise TfsError(f"{task} episode {index} has no privileged/stage: Fig. 5(a) marks the simulator's stages")
        z, ahead = episode_latents(model, store.episode("obs/tactile", index), store.episode("obs/wrench", index))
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
    embeddings = np.stack([episode_latents(model, store.episode("obs/tactile", int(i)),
                                           store.episode("obs/wrench", int(i)))[0].max(0) for i in episodes])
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

    from tfs_cli.policies.runtime import load_policy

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


def checkpoint_step(folder: Path) -> int | None:
    """The training step of a run folder's checkpoint (from its state.pt); None without one."""
    state = Path(folder) / "state.pt"
    return int(torch.load(state, weights_only=True)["step"]) if state.exists() else None


def _ms(frames: float | None, frame_hz: float) -> float | None:
    return None if frames is None else 1000.0 * frames / frame_hz


def timeline_summary(timeline: dict) -> dict:
    """The JSON-able part of one episode's timeline: each transition's time and lead (frames, ms)."""
    hz = timeline["frame_hz"]
    transitions = [{"frame": int(k), "time_s": k / hz, "lead_frames": lead, "lead_ms": _ms(lead, hz)}
                   for k, lead in zip(timeline["transitions"], timeline["leads"], strict=True)]
    keys = ("task", "episode", "seed", "split", "frame_hz", "explained_variance")
    return {**{k: timeline[k] for k in keys}, "transitions": transitions, **lead_summary([timeline])}


def lead_summary(timelines: list[dict]) -> dict:
    """Episodes, transitions, measured transitions and the mean and median lead (ms) over `timelines`."""
    leads = [_ms(lead, t["frame_hz"]) for t in timelines for lead in t["leads"]]
    measured = [lead for lead in leads if lead is not None]
    return {"n_episodes": len(timelines), "n_transitions": len(leads), "n_measured": len(measured),
            "mean_lead_ms": float(np.mean(measured)) if measured else None,
            "median_lead_ms": float(np.median(measured)) if measured else None}


def _correlation(a: np.ndarray, b: np.ndarray) -> float | None:
    value = np.corrcoef(a, b)[0, 1] if a.std() > 0 and b.std() > 0 else np.nan
    return None if not np.isfinite(value) else float(value)


def wm_figures(folder: Path, store_path: Path, out_dir: Path) -> dict:
    """Fig. 5(a) for one Locking and one Wiping episode and Fig. 5(b) over the primitives episodes of
    a store, written to out_dir as fig5a / fig5b .png, .pdf and .json; a figure whose episodes the
    store lacks is skipped (its summary is None). Returns {"fig5a": summary, "fig5b": summary}."""
    from tfs_cli.atomic import write_json
    from tfs_cli.report.latent_figures import timeline_figure, tsne_figure
    from tfs_cli.train.wm import load_wm

    model = load_wm(folder)
    store = TrainingStore(store_path)
    try:
        per_task = {task: latent_timelines(model, store, store_path, task) for task in ("locking", "wiping")}
        primitives = primitive_embeddings(model, store, store_path)
    finally:
        store.close()
    shown = [timelines[0] for timelines in per_task.values() if timelines]
    if not shown and primitives is None:
        raise TfsError(f"{store_path} holds no locking, wiping or primitives episodes, which Fig. 5 shows: record "
                       "them with `tfs collect --task locking|wiping|primitives` and rebuild the store")
    run = {"checkpoint": str(folder), "checkpoint_step": checkpoint_step(folder), "condition": model.condition,
           "store": str(store_path)}
    out_dir.mkdir(parents=True, exist_ok=True)
    summaries: dict = {"fig5a": None, "fig5b": None}
    if shown:
        hz = shown[0]["frame_hz"]
        summaries["fig5a"] = {**run, "offset_frames": model.offset, "perfect_forecast_lead_ms": _ms(model.offset, hz),
                              **lead_summary(shown), "episodes": [timeline_summary(t) for t in shown],
                              "all_episodes": {task: {"split": t[0]["split"], **lead_summary(t)}
                                               for task, t in per_task.items() if t}}
        panels = [{"title": f"{t['task']} (episode {t['episode']}, {t['split']}) · PC 1 of z explains "
                            f"{100 * t['explained_variance']:.0f}%", "time": np.arange(len(t["current"])) / hz,
                   "current": t["current"], "predicted": t["predicted"], "difference": t["difference"],
                   "transitions": t["transitions"] / hz, "leads_ms": [_ms(v, hz) for v in t["leads"]]}
                  for t in shown]
        timeline_figure(panels, out_dir)
        write_json(out_dir / "fig5a.json", summaries["fig5a"])
    if primitives is not None:
        points = tsne_points(primitives["embeddings"])
        score = silhouette(primitives["embeddings"], primitives["kinds"])
        kinds = primitives["kinds"]
        which = "held-out" if primitives["held_out"] else f"all (fewer than {MIN_HELD_OUT} held out)"
        summaries["fig5b"] = {**run, "episodes": [int(i) for i in primitives["episodes"]], "split": which,
                              "kinds": {k: kinds.count(k) for k in sorted(set(kinds))}, "silhouette": score,
                              "tsne_random_state": 0}
        tsne_figure(points, kinds, score, f"t-SNE of max-pooled z, {len(kinds)} {which} primitives episodes", out_dir)
        write_json(out_dir / "fig5b.json", summaries["fig5b"])
    return summaries


def policy_figure(folder: Path, store_path: Path, out_dir: Path, task: str = "wiping_p") -> dict:
    """Fig. 6 for one `task` episode, written to out_dir as fig6.png, .pdf and .json; returns the summary."""
    import yaml

    from tfs_cli.atomic import write_json
    from tfs_cli.report.latent_figures import gate_figure

    trace = gate_trace(folder, store_path, task)
    hz, gate = trace["frame_hz"], trace["gate"]
    time = np.arange(len(gate)) / hz
    spans = [(e["time"], e["time"] + e.get("recovery_time", 0.0)) for e in trace["events"]]
    phases = {}
    if trace["stage"] is not None:
        phases = {f"stage {s}": float(gate[trace["stage"] == s].mean()) for s in np.unique(trace["stage"])}
    for i, (start, end) in enumerate(spans):
        inside = (time >= start) & (time <= max(end, start + 1.0 / hz))
        phases[f"perturbation {i} ({start:.2f}–{end:.2f} s)"] = float(gate[inside].mean()) if inside.any() else None
    config = yaml.safe_load((Path(folder) / "config.yaml").read_text())
    keys = ("task", "episode", "seed", "split", "method", "explained_variance", "events")
    summary = {"checkpoint": str(folder), "checkpoint_step": checkpoint_step(folder),
               "configured_steps": config["preset"]["train_policy"]["steps"], "store": str(store_path),
               **{k: trace[k] for k in keys}, "frames": len(gate), "gate_channels": int(trace["alpha"].shape[1]),
               "alpha_mean": float(trace["alpha"].mean()), "alpha_std_over_time": float(trace["alpha"].std(0).mean()),
               "alpha_std_across_channels": float(trace["alpha"].mean(0).std()),
               "corr_gate_resultant": _correlation(gate, trace["resultant"]),
               "corr_gate_wrist_force": _correlation(gate, trace["force"]), "gate_pc1_mean_by_phase": phases}
    out_dir.mkdir(parents=True, exist_ok=True)
    title = (f"{trace['method']} gate on {task} episode {trace['episode']} ({trace['split']}) · PC 1 explains "
             f"{100 * trace['explained_variance']:.0f}% of α")
    gate_figure(time, trace["resultant"], gate, trace["force"], spans, title, out_dir)
    write_json(out_dir / "fig6.json", summary)
    return summary


def _fmt_ms(value: float | None) -> str:
    return "n/a" if value is None else f"{value:+.0f} ms"


def describe_wm_figures(summaries: dict, store_path: Path, out_dir: Path) -> list[str]:
    """One line per Fig. 5 panel: the anticipation leads and their mean, the silhouette, or why it was skipped."""
    lines = []
    timeline, tsne = summaries["fig5a"], summaries["fig5b"]
    if timeline is None:
        lines.append(f"fig5a: skipped, {store_path} holds no locking or wiping episode")
    else:
        leads = ", ".join(f"{e['task']} {t['time_s']:.2f} s " + ("no change on PC 1" if t["lead_ms"] is None
                                                               else f"{t['lead_ms']:+.0f} ms")
                          for e in timeline["episodes"] for t in e["transitions"])
        lines.append(f"fig5a: anticipation lead per transition: {leads or 'no transitions'}; mean "
                     f"{_fmt_ms(timeline['mean_lead_ms'])} (a perfect forecast leads by "
                     f"{timeline['perfect_forecast_lead_ms']:.0f} ms) → {out_dir}/fig5a.png")
        for task, agg in timeline["all_episodes"].items():
            lines.append(f"fig5a: {task}, all {agg['n_episodes']} {agg['split']} episodes: mean lead "
                         f"{_fmt_ms(agg['mean_lead_ms'])}, median {_fmt_ms(agg['median_lead_ms'])} over "
                         f"{agg['n_measured']} of {agg['n_transitions']} transitions")
    if tsne is None:
        lines.append(f"fig5b: skipped, {store_path} holds no primitives episode")
    else:
        score = "n/a" if tsne["silhouette"] is None else f"{tsne['silhouette']:.3f}"
        lines.append(f"fig5b: silhouette of the primitive kinds {score} over {len(tsne['episodes'])} {tsne['split']} "
                     f"episodes → {out_dir}/fig5b.png")
    return lines


def describe_policy_figure(summary: dict, out_dir: Path) -> str:
    """One line for Fig. 6: how much of α PC 1 explains and how it follows the contact signals."""
    def fmt(value: float | None) -> str:
        return "n/a" if value is None else f"{value:+.2f}"

    return (f"fig6: gate PC 1 ({100 * summary['explained_variance']:.0f}% of α's variance) over {summary['frames']} "
            f"frames of {summary['task']} episode {summary['episode']}; correlation with the tactile resultant "
            f"{fmt(summary['corr_gate_resultant'])}, with the wrist force {fmt(summary['corr_gate_wrist_force'])} "
            f"→ {out_dir}/fig6.png")
