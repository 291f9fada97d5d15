"""`tfs report` as one document, for the command and the pipeline's report: the tables of the records
of result folders and world-model evaluations, their figures, rendered in one format."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from tfs_cli.errors import TfsError
from tfs_cli.workspace import EVAL, TRIALS, Workspace

SUFFIXES = {".md": "markdown", ".tex": "latex", ".csv": "csv", ".html": "html", ".htm": "html"}


@dataclass
class Report:
    """A rendered report: its text in `fmt`, how many tables it holds, and its notes in order, each
    (whether it is a warning, its line): the records' warnings, then the figures' `wrote PNG, PDF`."""

    text: str
    fmt: str
    tables: int
    notes: list[tuple[bool, str]] = field(default_factory=list)


def report_format(fmt: str | None, out: Path | None) -> str:
    """`fmt`, checked; by default the one `out`'s suffix names, else markdown."""
    from tfs_cli.report.render import FORMATS

    if fmt is None:
        return SUFFIXES.get(out.suffix.lower(), "markdown") if out else "markdown"
    if fmt not in FORMATS:
        raise TfsError(f"--format {fmt} is not one of {', '.join(FORMATS)}")
    return fmt


def _archived_evals(sources: list[Path]) -> list[Path]:
    """The world-model evaluations a results folder archived (`tfs archive`: runs/wm/*/eval.json)."""
    return sorted(p for folder in sources for p in (folder / "runs" / "wm").glob(f"*/{EVAL}"))


def _sources(results: list[Path] | None, wm_eval: list[Path]) -> list[Path]:
    if results:
        return results
    latest = Workspace().latest
    if not latest.exists():
        if wm_eval:
            return []
        raise TfsError(f"{latest} does not exist: give result folders, e.g. `tfs report results/<name>`, "
                       "or run the benchmark first")
    return [latest]


def _tables(trials: list, evals: list, metric: str, with_paper: bool, paired: bool, failures: bool) -> tuple[list, object]:
    """Tables I–III with their perturbation and paired companions, the failures and the rates; and
    Table I (None without its records)."""
    from tfs_cli import vocabulary
    from tfs_cli.report import tables as t

    methods = {x.method for x in trials if x.setting in vocabulary.SETTINGS}
    tables, table1 = [], None
    if methods - set(vocabulary.ABLATIONS):                 # the Table I methods, expert, references, user policies
        table1 = t.table_one(trials, metric, with_paper)
        tables += [table1, t.table_perturbation(trials, table1)]
        tables += [t.table_paired(trials, table1, metric)] if paired else []
    if evals:
        tables.append(t.table_two(evals, with_paper))
        claims = t.table_two_paired(evals) if paired else None
        tables += [claims] if claims else []
    if methods & set(vocabulary.ABLATIONS):
        table3 = t.table_three(trials, metric, with_paper)
        tables += [table3, t.table_perturbation(trials, table3)]
        tables += [t.table_paired(trials, table3, metric)] if paired else []
    tables += [t.table_failures(trials)] if failures and trials else []
    rates = t.table_rates(trials, with_paper)
    return tables + ([rates] if rates else []), table1


def _figures(table1, trials: list, figures: Path, notes: list[tuple[bool, str]]) -> dict[str, bytes]:
    """Write the Table I bar chart, the failure classes and the completion over time into `figures`
    (PNG and PDF), noting each; returns the PNGs by the title they go under."""
    from tfs_cli.report.behaviour import failure_chart, progress_chart
    from tfs_cli.report.figures import table_chart

    images: dict[str, bytes] = {}
    if table1 is None:
        notes.append((True, "no Table I records, so no bar chart"))
    else:
        png, pdf = table_chart(table1, figures)
        images[table1.title] = png.read_bytes()
        notes.append((False, f"wrote {png}, {pdf}"))
    for title, paths in (("How the trials ended", failure_chart(trials, figures)),
                         ("Completion over time", progress_chart(trials, figures))):
        if paths is None:
            notes.append((True, "no record holds a timeline (benched before records carried one), so no progress plot"))
            continue
        images[title] = paths[0].read_bytes()
        notes.append((False, f"wrote {paths[0]}, {paths[1]}"))
    return images


def write_report(results: list[Path] | None = None, fmt: str | None = None, with_paper: bool = False,
                 paired: bool = False, out: Path | None = None, figures: Path | None = None,
                 wm_eval: list[Path] | None = None, metric: str = "score", failures: bool = False) -> Report:
    """The report of the trial records in `results` (default results/latest; a later folder's trial
    replaces an earlier one's) and the world-model evaluations `wm_eval` (default: those the folders
    archived), in `fmt` (`report_format`), with the paper's numbers (`with_paper`), paired tests
    (`paired`), the failure classes (`failures`) and the figures written into `figures`; written
    atomically to `out` when given."""
    from tfs_cli.atomic import atomic_path
    from tfs_cli.report import tables as t
    from tfs_cli.report.records import Records, load_records
    from tfs_cli.report.render import render
    from tfs_cli.report.wmeval import load_wm_evals

    fmt = report_format(fmt, out)
    if metric not in ("score", "success"):
        raise TfsError(f"--metric {metric} is not one of score, success")
    sources = _sources(results, wm_eval or [])
    wm_eval = wm_eval or _archived_evals(sources)
    with_trials = [s for s in sources if not (s.is_dir() and not (s / TRIALS).exists() and _archived_evals([s]))]
    records = load_records(with_trials) if with_trials else Records([], [])     # an archive may hold Table II only
    evals, wm_warnings = load_wm_evals(wm_eval)
    trials = records.trials
    if not trials and not evals:
        raise TfsError(f"{', '.join(map(str, sources))}: no trial records yet: let the benchmark finish a trial, "
                       "or give other result folders")
    tables, table1 = _tables(trials, evals, metric, with_paper, paired, failures)
    notes = [(True, w) for w in records.warnings + wm_warnings + t.unknown_names(trials)]
    images = _figures(table1, trials, figures, notes) if figures is not None else {}
    preamble = [f"{len(trials)} trials from {', '.join(map(str, sources))}" if sources else "no trial records"]
    preamble += [f"world-model evaluations: {', '.join(map(str, wm_eval))}"] if wm_eval else []
    report = Report(render(tables, fmt, preamble, images), fmt, len(tables), notes)
    if out is not None:
        with atomic_path(out) as tmp:
            tmp.write_text(report.text, encoding="utf-8")
    return report
