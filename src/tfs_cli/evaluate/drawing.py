"""Fig. 5(a) latent timelines, Fig. 5(b) the primitive t-SNE and Fig. 6 the gate over the tactile
resultant, drawn from arrays (`latents.py` and `gate.py` compute them); each is written as PNG and PDF."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.collections import LineCollection

from tfs_cli.plots import plt, save_figures

KIND_COLOURS = {"press": "#1f77b4", "twist": "#d62728", "slide": "#2ca02c"}


def timeline_figure(panels: list[dict], out_dir: Path, stem: str = "fig5a") -> list[Path]:
    """One row per episode. Each panel: title; time (T,) s; current, predicted, difference (T,)
    on PC 1; transitions (K,) s; leads_ms (K,) floats or None, written beside each marker."""
    fig, axes = plt.subplots(len(panels), 1, figsize=(8.0, 2.6 * len(panels)), squeeze=False)
    for ax, panel in zip(axes[:, 0], panels, strict=True):
        time = panel["time"]
        ax.plot(time, panel["current"], color="#1f77b4", lw=1.2, label="current $z_t$")
        ax.plot(time, panel["predicted"], color="#d62728", lw=1.2, label=r"predicted $\hat z_{t+\Delta}$ (made at t)")
        ax.plot(time, panel["difference"], color="0.45", lw=0.9, ls="--", label="difference")
        for at, lead in zip(panel["transitions"], panel["leads_ms"], strict=True):
            ax.axvline(at, color="black", lw=0.7, ls=":")
            text = "no change on PC 1" if lead is None else f"lead {lead:+.0f} ms"
            ax.annotate(text, (at, 1.0), xycoords=("data", "axes fraction"), xytext=(3, -10),
                        textcoords="offset points", fontsize=7)
        ax.set_title(panel["title"], fontsize=9)
        ax.set_ylabel("PC 1")
        ax.grid(color="0.92", lw=0.6)
    axes[-1, 0].set_xlabel("time (s)")
    axes[0, 0].legend(fontsize=7, loc="lower left", frameon=False)
    fig.tight_layout()
    return save_figures(fig, out_dir, stem)


def tsne_figure(points: np.ndarray, kinds: list[str], score: float | None, title: str, out_dir: Path,
                stem: str = "fig5b") -> list[Path]:
    """Scatter of t-SNE `points` (N, 2), one colour per primitive kind, the silhouette in the title."""
    fig, ax = plt.subplots(figsize=(4.6, 4.2))
    labels = np.array(kinds)
    for kind in sorted(set(kinds)):
        chosen = labels == kind
        ax.scatter(points[chosen, 0], points[chosen, 1], s=22, color=KIND_COLOURS.get(kind, "0.5"),
                   edgecolor="white", linewidth=0.4, label=f"{kind} ({int(chosen.sum())})")
    silhouette = "n/a" if score is None else f"{score:.2f}"
    ax.set_title(f"{title}\nsilhouette {silhouette}", fontsize=9)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.legend(fontsize=7, frameon=False)
    return save_figures(fig, out_dir, stem)


def gate_figure(time: np.ndarray, resultant: np.ndarray, gate: np.ndarray, force: np.ndarray,
                events: list[tuple[float, float]], title: str, out_dir: Path, stem: str = "fig6") -> list[Path]:
    """Top: the tactile resultant (T,) mm over time (T,) s, coloured by the gate's PC 1 (T,).
    Bottom: the gate's PC 1 and the wrist force norm (T,) N. Perturbations: spans (start, end) s."""
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8.0, 4.8), sharex=True, height_ratios=[3, 2])
    segments = np.stack([np.column_stack([time[:-1], resultant[:-1]]), np.column_stack([time[1:], resultant[1:]])], 1)
    line = LineCollection(segments, cmap="viridis", linewidths=2.2)
    line.set_array(gate[:-1])
    top.add_collection(line)
    top.set_xlim(time[0], time[-1])
    top.set_ylim(resultant.min() - 0.05 * np.ptp(resultant) - 1e-6, resultant.max() + 0.05 * np.ptp(resultant) + 1e-6)
    bar = fig.colorbar(line, cax=top.inset_axes([0.8, 1.03, 0.2, 0.035]), orientation="horizontal")
    bar.ax.xaxis.set_ticks_position("top")
    bar.ax.tick_params(labelsize=6)
    bar.ax.text(-0.03, 0.5, "gate α, PC 1", transform=bar.ax.transAxes, ha="right", va="center", fontsize=7)
    top.set_ylabel("tactile resultant (mm)")
    top.set_title(title, fontsize=9, pad=24)
    bottom.plot(time, gate, color="#6a3d9a", lw=1.1, label="gate α, PC 1")
    bottom.set_ylabel("gate PC 1")
    twin = bottom.twinx()
    twin.plot(time, force, color="0.55", lw=0.9, label="wrist |F|")
    twin.set_ylabel("wrist |F| (N)", color="0.4")
    for ax in (top, bottom):
        for start, end in events:
            ax.axvspan(start, end, color="#fdae6b", alpha=0.35, lw=0)
            ax.axvline(start, color="#e6550d", lw=0.9)
        ax.grid(color="0.92", lw=0.6)
    bottom.set_xlabel("time (s)")
    handles = bottom.get_legend_handles_labels()[0] + twin.get_legend_handles_labels()[0]
    bottom.legend(handles, [h.get_label() for h in handles], fontsize=7, loc="upper left", frameon=False)
    return save_figures(fig, out_dir, stem)
