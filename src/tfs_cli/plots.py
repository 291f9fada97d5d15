"""Figures people look at: tactile maps with shear arrows, wrench traces, side-by-side views."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from tfs_cli.atomic import atomic_path  # noqa: E402

FINGER_NAMES = ("left", "right")


def draw_tactile(ax: plt.Axes, field: np.ndarray, title: str = "", vmax: float | None = None,
                 shear: np.ndarray | None = None) -> None:
    """One finger's field (35, 20, 3) mm: dz as an image, shear (dx, dy) as arrows (pad frame,
    x to the right along columns, y up along rows). `shear` (35, 20, 2) replaces the arrows,
    e.g. with the change of shear between two frames."""
    dz = field[..., 2]
    arrows = field[..., :2] if shear is None else shear
    ax.imshow(dz, cmap="magma", origin="lower", vmin=0.0, vmax=vmax or max(float(dz.max()), 1e-3))
    rows, cols = np.mgrid[0:dz.shape[0], 0:dz.shape[1]]
    step = 2
    u, v = arrows[::step, ::step, 0], arrows[::step, ::step, 1]
    peak = float(np.hypot(u, v).max())
    ax.quiver(cols[::step, ::step], rows[::step, ::step], u, v, color="cyan", angles="xy", scale_units="xy",
              scale=max(peak, 1e-6) / (1.6 * step), width=0.008, headwidth=4, headlength=4, headaxislength=3.5)
    ax.set_title(f"{title}\nmax arrow {peak:.2f} mm", fontsize=8)
    ax.set_xticks([])
    ax.set_yticks([])


def save_figure(fig: plt.Figure, path: str | Path, dpi: int = 120) -> None:
    """Save atomically (PNG or PDF by suffix) and close the figure."""
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format=Path(path).suffix.lstrip(".") or "png", bbox_inches="tight")
    plt.close(fig)


def save_figures(fig: plt.Figure, out_dir: Path, stem: str, dpi: int = 150) -> list[Path]:
    """Write `stem`.png and `stem`.pdf into `out_dir` atomically and close the figure."""
    paths = [out_dir / f"{stem}.png", out_dir / f"{stem}.pdf"]
    for path in paths:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=dpi, format=path.suffix[1:], bbox_inches="tight")
    plt.close(fig)
    return paths


def side_by_side(images: list[np.ndarray], titles: list[str], path: str | Path) -> None:
    """Images (H, W, 3) uint8 in one row at a common height, titled, saved to `path`."""
    fig, axes = plt.subplots(1, len(images), figsize=(5 * len(images), 4),
                             gridspec_kw={"width_ratios": [im.shape[1] / im.shape[0] for im in images]})
    for ax, image, title in zip(np.atleast_1d(axes), images, titles, strict=False):
        ax.imshow(image, interpolation="nearest")
        ax.set_title(title, fontsize=10)
        ax.axis("off")
    save_figure(fig, path)


def probe_figure(results: dict, times: np.ndarray, wrench: np.ndarray, phases: list[tuple[float, str]],
                 path: str | Path) -> None:
    """Tactile maps of the probe's key moments for both fingers above the whole wrench trace."""
    slide, twist = results["slide"], results["twist"]
    moments = [("squeeze 20 N", results["squeeze"]["fields"][-1], None),
               ("post slides +x (Δ shear)", slide["+x"]["field"], slide["+x"]["delta"]),
               ("post slides −x (Δ shear)", slide["-x"]["field"], slide["-x"]["delta"]),
               (f"twist {twist['degrees']:g}° (Δ shear)", twist["field"], twist["delta"])]
    fig = plt.figure(figsize=(12, 9))
    grid = fig.add_gridspec(3, len(moments), height_ratios=[1.3, 1.3, 1.0])
    vmax = float(moments[0][1][..., 2].max())
    for col, (label, field, delta) in enumerate(moments):
        for finger in range(2):
            ax = fig.add_subplot(grid[finger, col])
            draw_tactile(ax, field[finger], f"{label} — {FINGER_NAMES[finger]}", vmax=vmax,
                         shear=None if delta is None else delta[finger, ..., :2])
    ax = fig.add_subplot(grid[2, :])
    for i, (name, color) in enumerate(zip(("Fx", "Fy", "Fz"), ("tab:red", "tab:green", "tab:blue"), strict=False)):
        ax.plot(times, wrench[:, i], color=color, lw=0.8, label=name)
    ax2 = ax.twinx()
    for i, (name, color) in enumerate(zip(("τx", "τy", "τz"), ("salmon", "yellowgreen", "skyblue"), strict=False)):
        ax2.plot(times, wrench[:, 3 + i], color=color, lw=0.6, ls="--", label=name)
    for start, name in phases:
        ax.axvline(start, color="0.85", lw=0.6, zorder=0)
        ax.text(start, 1.0, name, rotation=90, fontsize=6, va="top", ha="right",
                transform=ax.get_xaxis_transform(), color="0.4")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("force (N)")
    ax2.set_ylabel("torque (N·m)")
    ax.legend(loc="upper left", fontsize=7, ncol=3)
    ax2.legend(loc="upper right", fontsize=7, ncol=3)
    ax.set_title("wrist wrench (external, sensor frame, 120 Hz)", fontsize=9)
    save_figure(fig, path)


def tactile_pair(field: np.ndarray, title: str, path: str | Path) -> None:
    """Both fingers' fields (2, 35, 20, 3) mm side by side: dz as the image, shear as arrows."""
    fig, axes = plt.subplots(1, 2, figsize=(4.6, 4.2))
    vmax = max(float(field[..., 2].max()), 1e-3)
    for finger, ax in enumerate(axes):
        draw_tactile(ax, field[finger], FINGER_NAMES[finger], vmax=vmax)
    fig.suptitle(title, fontsize=9)
    save_figure(fig, path)
