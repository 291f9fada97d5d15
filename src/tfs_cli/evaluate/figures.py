"""`tfs eval wm --figures` and `tfs eval policy`: Fig. 5 and Fig. 6 of a run, written as PNG, PDF and a
JSON summary, and the one-line descriptions the commands print."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tfs_cli.atomic import write_json
from tfs_cli.checkpoints import checkpoint_step, load_wm, read_config
from tfs_cli.data.store import TrainingStore
from tfs_cli.errors import TfsError
from tfs_cli.evaluate.drawing import gate_figure, timeline_figure, tsne_figure
from tfs_cli.evaluate.gate import gate_trace
from tfs_cli.evaluate.latents import MIN_HELD_OUT, latent_timelines, primitive_embeddings, silhouette, tsne_points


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
                              "all_episodes": {task: {"split": t[0]["split"], **lead_summary(t),
                                                      "leads_ms": [{"episode": e["episode"],
                                                                    "leads_ms": [_ms(v, hz) for v in e["leads"]]}
                                                                   for e in t]}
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
    config = read_config(folder)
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
