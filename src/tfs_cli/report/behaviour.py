"""How the trials went, drawn from the records alone (no checkpoint): the failure classes of every method
and setting as stacked bars, and the completion score over time of every method beside the expert's.

    failure_chart(trials, out_dir)   → failure_modes.png/.pdf: one panel per setting, a bar per method,
                                       stacked fractions of its trials per class (tfs_cli.trials.failure_class)
    progress_chart(trials, out_dir)  → progress.png/.pdf: one panel per setting, the mean completion score
                                       over time of each method (a finished trial holds its final score to
                                       the horizon), the median perturbation time as a dotted line
"""

from __future__ import annotations

from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

from tfs_cli.plots import plt, save_figures
from tfs_cli.trials import FAILURE_CLASSES, TrialRecord
from tfs_cli.vocabulary import SETTINGS, TITLES, is_expert

CLASS_COLOURS = {"success": "#31a354", "error": "#252525", "no_contact": "#bdbdbd", "stalled_before_trigger": "#e6550d",
                 "lost_contact": "#9e9ac8", "stalled": "#fdae6b", "slow": "#6baed6", "timeout": "#f0f0f0"}


def _ordered(trials: list[TrialRecord]) -> tuple[list[str], list[str]]:
    """The settings (Table I's order, then any other) and methods (first seen) the trials hold."""
    settings = [s for s in SETTINGS if any(t.setting == s for t in trials)]
    settings += sorted({t.setting for t in trials} - set(settings))
    return settings, list(dict.fromkeys(t.method for t in trials))


def failure_counts(trials: list[TrialRecord]) -> dict[tuple[str, str], Counter]:
    """(method, setting) → how many of its trials ended in each failure class."""
    counts: dict[tuple[str, str], Counter] = defaultdict(Counter)
    for trial in trials:
        counts[trial.method, trial.setting][trial.failure_class] += 1
    return dict(counts)


def _grid(count: int) -> tuple[plt.Figure, np.ndarray]:
    cols = min(4, count)
    rows = -(-count // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols, 3.0 * rows), squeeze=False)
    for ax in axes.flat[count:]:
        ax.set_visible(False)
    return fig, axes.flat


def failure_chart(trials: list[TrialRecord], out_dir: Path, stem: str = "failure_modes") -> list[Path]:
    """Write `stem`.png/.pdf: per setting, each method's trials split into failure classes (fractions)."""
    settings, methods = _ordered(trials)
    counts = failure_counts(trials)
    present = [c for c in FAILURE_CLASSES if any(counter[c] for counter in counts.values())]
    fig, axes = _grid(len(settings))
    for ax, setting in zip(axes, settings, strict=False):
        shown = [m for m in methods if (m, setting) in counts]
        bottom = np.zeros(len(shown))
        for name in present:
            part = np.array([counts[m, setting][name] / sum(counts[m, setting].values()) for m in shown])
            ax.bar(range(len(shown)), part, bottom=bottom, color=CLASS_COLOURS[name], edgecolor="0.4", linewidth=0.4,
                   label=name.replace("_", " "))
            bottom += part
        ax.set_xticks(range(len(shown)), [TITLES.get(m, m) for m in shown], rotation=40, ha="right", fontsize=6)
        ax.set_ylim(0, 1)
        ax.set_title(SETTINGS.get(setting, setting), fontsize=9)
        ax.tick_params(axis="y", labelsize=7)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(present), fontsize=7, frameon=False,
               bbox_to_anchor=(0.5, -0.02))
    fig.suptitle("How the trials ended (fraction of trials per class)", fontsize=10)
    fig.tight_layout(rect=(0, 0.05, 1, 0.97))
    return save_figures(fig, out_dir, stem)


def mean_progress(trials: list[TrialRecord], horizon_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Times (s) and the mean completion score over `trials` (each with a timeline at one rate), a trial
    that ended before `horizon_s` holding its last score."""
    hz = trials[0].timeline["hz"]
    times = np.arange(1, int(round(horizon_s * hz)) + 1) / hz
    rows = []
    for trial in trials:
        progress = np.asarray(trial.timeline["progress"], float)[: len(times)]
        rows.append(np.r_[progress, np.full(len(times) - len(progress), progress[-1] if len(progress) else 0.0)])
    return times, np.mean(rows, axis=0)


def progress_chart(trials: list[TrialRecord], out_dir: Path, stem: str = "progress") -> list[Path] | None:
    """Write `stem`.png/.pdf of the mean completion score over time per method and setting; None when no
    record holds a timeline."""
    timed = [t for t in trials if t.timeline]
    if not timed:
        return None
    settings, methods = _ordered(timed)
    fig, axes = _grid(len(settings))
    colours = dict(zip(methods, plt.rcParams["axes.prop_cycle"].by_key()["color"] * 3, strict=False))
    for ax, setting in zip(axes, settings, strict=False):
        here = [t for t in timed if t.setting == setting]
        rates = {t.timeline["hz"] for t in here}
        horizon_s = max(len(t.timeline["progress"]) / t.timeline["hz"] for t in here)
        for method in methods:
            mine = [t for t in here if t.method == method]
            if not mine or len(rates) > 1:
                continue
            times, mean = mean_progress(mine, horizon_s)
            expert = is_expert(method)
            ax.plot(times, 100 * mean, color="black" if expert else colours[method], lw=1.8 if expert else 1.1,
                    ls="--" if expert else "-", label=f"{TITLES.get(method, method)} (n={len(mine)})")
        fired = [t.perturbation_time for t in here if t.perturbation_time is not None]
        if fired:
            ax.axvline(float(np.median(fired)), color="0.5", ls=":", lw=0.8)
        ax.set_title(SETTINGS.get(setting, setting), fontsize=9)
        ax.set_ylim(0, 102)
        ax.set_xlabel("time (s)", fontsize=7)
        ax.set_ylabel("mean completion (%)", fontsize=7)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=5.5, loc="upper left", frameon=False)
    perturbed = any(t.perturbation_time is not None for t in timed)
    fig.suptitle("Completion over time" + (" (dotted: median time the perturbation fired)" if perturbed else ""),
                 fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    return save_figures(fig, out_dir, stem)
