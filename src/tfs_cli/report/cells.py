"""Table cells as data: a mean with its interval and count, the paper's value, bold and few-trials flags."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tfs_cli.report import stats

PAPER_TRIALS = 20        # the paper's trials per cell: cells with fewer are flagged


@dataclass
class TableCell:
    """One table cell; `mean` None means no data. lo/hi: 95% interval, or mean ∓ std when interval is 'std'."""

    mean: float | None = None
    lo: float | None = None
    hi: float | None = None
    n: int = 0
    interval: str = ""           # wilson | bootstrap | std | "" (none)
    paper: float | None = None
    p: float | None = None       # paired test p-value
    p_exact: bool = True         # the p-value counts every sign pattern (False: Monte Carlo, printed p≈)
    bold: bool = False
    few: bool = False            # fewer trials than the paper's 20 (per training seed)
    seeds: int = 1               # training seeds pooled in the cell
    seed_sd: float | None = None  # sample std of the per-seed means (two seeds or more)


@dataclass(frozen=True)
class Column:
    """A column: `scale` turns stored values into shown units, `better` marks what bold picks."""

    key: str
    label: str
    unit: str = "%"
    scale: float = 100.0
    digits: int = 1
    group: str = ""
    better: str = "high"          # high | low | "" (no bold)
    show_n: bool = False
    signed: bool = False


@dataclass
class Row:
    key: str
    label: str
    cells: dict[str, TableCell]
    rule_above: bool = False
    ranked: bool = True           # takes part in bold-best


@dataclass
class Table:
    key: str
    title: str
    columns: list[Column]
    rows: list[Row]
    notes: list[str] = field(default_factory=list)
    row_header: str = "Method"


def outcome_cell(values: np.ndarray, flag_few: bool = True) -> TableCell:
    """Mean with a 95% interval: Wilson for 0/1 outcomes, percentile bootstrap otherwise."""
    if values.size == 0:
        return TableCell()
    mean = float(values.mean())
    if stats.is_binary(values):
        (lo, hi), kind = stats.wilson(int(values.sum()), values.size), "wilson"
    else:
        (lo, hi), kind = stats.bootstrap(values), "bootstrap"
    return TableCell(mean, lo, hi, int(values.size), kind, few=flag_few and values.size < PAPER_TRIALS)


def seeded_cell(groups: list[np.ndarray]) -> TableCell:
    """A cell of one or more training seeds (`groups`: each seed's trial values, seeds in any order). One seed:
    `outcome_cell`. Several: the mean of the seeds' means with the trial-noise interval of `average_cell` (the
    seeds as strata), the std of the seeds' means beside it, and `few` when a seed holds fewer than 20 trials."""
    groups = [g for g in groups if g.size]
    if len(groups) <= 1:
        return outcome_cell(groups[0] if groups else np.array([]))
    cell = average_cell(groups)
    cell.seeds, cell.seed_sd = len(groups), float(np.std([g.mean() for g in groups], ddof=1))
    cell.few = any(g.size < PAPER_TRIALS for g in groups)
    return cell


def average_cell(groups: list[np.ndarray]) -> TableCell:
    """Mean of the column means; empty unless every column has trials.

    Interval: Wilson on the pooled trials when every column holds 0/1 outcomes and the same number
    of trials (then the mean of means is the pooled rate), else a stratified bootstrap."""
    if not groups or any(g.size == 0 for g in groups):
        return TableCell()
    pooled = np.concatenate(groups)
    mean = float(np.mean([g.mean() for g in groups]))
    if len({g.size for g in groups}) == 1 and stats.is_binary(pooled):
        return TableCell(mean, *stats.wilson(int(pooled.sum()), pooled.size), int(pooled.size), "wilson")
    draws = np.mean([stats.bootstrap_means(g, seed=stats.SEED + i) for i, g in enumerate(groups)], axis=0)
    return TableCell(mean, *stats.percentile_interval(draws), int(pooled.size), "bootstrap")


def mark_best(table: Table) -> None:
    """Bold the best shown value of each column among the ranked rows; ties (as displayed) are all bold."""
    for column in table.columns:
        if not column.better:
            continue
        shown = {id(r): round(r.cells[column.key].mean * column.scale, column.digits) for r in table.rows
                 if r.ranked and column.key in r.cells and r.cells[column.key].mean is not None}
        if not shown:
            continue
        best = (max if column.better == "high" else min)(shown.values())
        for row in table.rows:
            if shown.get(id(row)) == best:
                row.cells[column.key].bold = True


def spread_cell(values: np.ndarray) -> TableCell:
    """Mean ± sample std (over training seeds); no spread for one value."""
    if values.size == 0:
        return TableCell()
    mean = float(values.mean())
    if values.size == 1:
        return TableCell(mean, n=1)
    std = float(values.std(ddof=1))
    return TableCell(mean, mean - std, mean + std, int(values.size), "std")


def note_few(table: Table) -> None:
    """A footnote naming the cells with fewer trials than the paper's 20, grouped by count."""
    filled = [(row, column, row.cells[column.key]) for row in table.rows for column in table.columns
              if column.key in row.cells and row.cells[column.key].mean is not None
              and not column.show_n and not column.key.startswith("avg_")]
    few = [(row, column, cell) for row, column, cell in filled if cell.few]
    counts = sorted({cell.n for _, _, cell in few})
    if not few:
        return
    if len(few) == len(filled) and len(counts) == 1:
        table.notes.append(f"† every cell holds n={counts[0]} (the paper ran {PAPER_TRIALS} trials per cell).")
        return
    parts = [f"n={n}: " + ", ".join(f"{r.label} {c.label}" for r, c, cell in few if cell.n == n) for n in counts]
    table.notes.append(f"† fewer than {PAPER_TRIALS} trials — " + "; ".join(parts) + ".")


def note_seeds(table: Table) -> None:
    """A footnote on how a cell of several training seeds is made, when the table has one."""
    if any(cell.seeds > 1 for row in table.rows for cell in row.cells.values()):
        table.notes.append("±s (k seeds): the cell pools k training seeds, 20 bench trials each: the mean of the "
                           "seeds' means, its 95% interval over the trials with the seeds as strata (trial noise "
                           "of these k policies), and ±s the std of the seeds' means (the training-seed spread).")
