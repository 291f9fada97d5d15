"""The Table I bar chart: one group of bars per column, one bar per policy, 95% intervals as error bars."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tfs_cli.plots import plt, save_figures
from tfs_cli.report.cells import Table

COLOURS = ("#9e9e9e", "#6baed6", "#74c476", "#fd8d3c", "#9e9ac8", "#d62728")
HATCHES = ("//", "..", "xx", "\\\\")     # the unranked rows (expert, references): white, hatched


def table_chart(table: Table, out_dir: Path, stem: str = "table1") -> list[Path]:
    """Write `stem`.png and `stem`.pdf of a percent table; paper values (when present) as black ticks."""
    columns, rows = table.columns, table.rows
    x = np.arange(len(columns), dtype=float)
    width = 0.8 / max(len(rows), 1)
    hatches = {id(row): HATCHES[k % len(HATCHES)] for k, row in enumerate(r for r in rows if not r.ranked)}
    fig, ax = plt.subplots(figsize=(max(8.0, 1.1 * len(columns)), 3.8))
    for i, row in enumerate(rows):
        cells = [row.cells[c.key] for c in columns]
        mean = np.array([np.nan if c.mean is None else c.mean * 100 for c in cells])
        lo = np.array([np.nan if c.lo is None else c.lo * 100 for c in cells])
        hi = np.array([np.nan if c.hi is None else c.hi * 100 for c in cells])
        pos = x - 0.4 + width * (i + 0.5)
        colour = COLOURS[i % len(COLOURS)] if row.ranked else "white"
        hatch = hatches.get(id(row))
        ax.bar(pos, np.nan_to_num(mean), width, color=colour, edgecolor="0.3", linewidth=0.5, hatch=hatch,
               label=row.label)
        ax.errorbar(pos, mean, yerr=[mean - lo, hi - mean], fmt="none", ecolor="0.15", elinewidth=0.8, capsize=1.5)
        published = np.array([np.nan if c.paper is None else c.paper * 100 for c in cells])
        if np.isfinite(published).any():
            ax.scatter(pos, published, marker="_", s=60, color="black", zorder=3,
                       label="paper" if i == 0 else None)
    groups = [c.label if not c.key.startswith("avg_") else f"Avg {c.label.lower()}" for c in columns]
    ax.set_xticks(x, groups, rotation=30, ha="right", fontsize=8)
    ax.set_ylim(0, 105)
    ax.set_ylabel("%")
    ax.set_title(table.title, fontsize=9)
    ax.legend(fontsize=7, ncol=4, loc="upper center", bbox_to_anchor=(0.5, -0.32), frameon=False)
    ax.grid(axis="y", color="0.9", lw=0.6)
    ax.set_axisbelow(True)
    return save_figures(fig, out_dir, stem)
