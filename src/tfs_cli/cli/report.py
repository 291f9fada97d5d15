"""`tfs report`: the paper's tables (I, II, III), inference rates and paired tests from benchmark records."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.markup import escape

from tfs_cli.errors import TfsError
from tfs_cli.workspace import EVAL, TRIALS, Workspace

DEFAULT_RESULTS = Workspace().latest
SUFFIXES = {".md": "markdown", ".tex": "latex", ".csv": "csv", ".html": "html", ".htm": "html"}


def _format(fmt: str | None, out: Path | None) -> str:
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
    if not DEFAULT_RESULTS.exists():
        if wm_eval:
            return []
        raise TfsError(f"{DEFAULT_RESULTS} does not exist: give result folders, e.g. `tfs report results/<name>`, "
                       "or run the benchmark first")
    return [DEFAULT_RESULTS]


def report(
    results: Annotated[list[Path], typer.Argument(metavar="RESULTS",
                                                  help="Result folders holding trials.jsonl (default results/latest); "
                                                       "a later folder's trial replaces an earlier one's.")] = None,
    fmt: Annotated[str, typer.Option("--format", help="markdown, latex, csv or html (default: from --out's suffix, "
                                                            "else markdown).")] = None,
    with_paper: Annotated[bool, typer.Option("--paper",
                                             help="Show the paper's published numbers beside ours.")] = False,
    paired: Annotated[bool, typer.Option("--paired",
                                         help="Add paired sign-flip tests of each method against Ours.")] = False,
    out: Annotated[Path, typer.Option("--out",
                                      help="Write the report to this file (default: standard output).")] = None,
    figures: Annotated[Path, typer.Option("--figures",
                                          help="Write the Table I bar chart, the failure classes and the "
                                                               "completion over time (PNG and PDF) into this folder.")] = None,
    wm_eval: Annotated[list[Path], typer.Option("--wm-eval", metavar="JSON",
                                                help="A `tfs eval wm --json` file or the results.json of "
                                                     "python -m tfs_cli.evaluate.conditions, for Table II "
                                                     "(repeatable; default: the runs/wm/*/eval.json a results "
                                                     "folder archived).")] = None,
    metric: Annotated[str, typer.Option("--metric",
                                        help="score (completion score) or success (success rate).")] = "score",
    failures: Annotated[bool, typer.Option("--failures", help="Add how the trials ended: the % of each method's "
                                           "trials per failure class, per setting.")] = False,
) -> None:
    """Tables I–III, inference rates and (--paired) significance tests, with 95% intervals."""
    from tfs_cli import vocabulary
    from tfs_cli.atomic import atomic_path
    from tfs_cli.report import tables as t
    from tfs_cli.report.behaviour import failure_chart, progress_chart
    from tfs_cli.report.figures import table_chart
    from tfs_cli.report.records import Records, load_records
    from tfs_cli.report.render import render
    from tfs_cli.report.wmeval import load_wm_evals

    fmt = _format(fmt, out)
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
    methods = {x.method for x in trials if x.setting in vocabulary.SETTINGS}
    tables = []
    table1 = table3 = None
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
    tables += [rates] if rates else []

    err = Console(stderr=True, highlight=False, soft_wrap=True)
    for warning in records.warnings + wm_warnings + t.unknown_names(trials):
        err.print(f"[yellow]warning:[/] {escape(warning)}")
    images: dict[str, bytes] = {}
    if figures is not None:
        if table1 is None:
            err.print("[yellow]warning:[/] no Table I records, so no bar chart")
        else:
            png, pdf = table_chart(table1, figures)
            images[table1.title] = png.read_bytes()
            err.print(f"wrote {escape(str(png))}, {escape(str(pdf))}")
        for title, paths in (("How the trials ended", failure_chart(trials, figures)),
                             ("Completion over time", progress_chart(trials, figures))):
            if paths is None:
                err.print("[yellow]warning:[/] no record holds a timeline (benched before records carried one), so no progress plot")
                continue
            images[title] = paths[0].read_bytes()
            err.print(f"wrote {escape(str(paths[0]))}, {escape(str(paths[1]))}")
    preamble = [f"{len(trials)} trials from {', '.join(map(str, sources))}" if sources else "no trial records"]
    preamble += [f"world-model evaluations: {', '.join(map(str, wm_eval))}"] if wm_eval else []
    text = render(tables, fmt, preamble, images)
    if out is None:
        sys.stdout.write(text)
        return
    with atomic_path(out) as tmp:
        tmp.write_text(text, encoding="utf-8")
    err.print(f"wrote {escape(str(out))} ({len(tables)} tables, {fmt})")


def archive(
    workdir: Annotated[Path, typer.Argument(help="The working folder (of `tfs pipeline` or of your commands).")] = Path("."),
    out: Annotated[Path, typer.Option("--out", help="The results folder to write, e.g. results/cpu; added to if it "
                                                    "exists (WORKDIR's records replace its copies, the rest "
                                                    "is kept).")] = None,
    results: Annotated[Path, typer.Option("--results", help="The bench's results folder whose trials go in "
                                                            "(default: WORKDIR/results/pipeline).")] = None,
    carry: Annotated[list[Path], typer.Option("--carry", help="A run folder, relative to WORKDIR, whose weights go "
                                              "in too (repeatable), e.g. runs/wm/default: the world model a pipeline "
                                              "continued with `--records OUT` on another machine still needs.")] = None,
) -> None:
    """Copy a working folder's records, without weights (but the runs --carry names), into a results
    folder: the bench's trials, every run's config.yaml, metrics.jsonl and eval.json, the datasets'
    manifests, the store's hashes, the pipeline's stage log. `tfs report OUT` then prints every table
    from it; `tfs pipeline --records OUT` continues the run from it on another machine."""
    from tfs_cli.report.archive import archive as write_archive

    if out is None:
        raise TfsError("give --out, the results folder to write (e.g. --out results/cpu)")
    results = results or Workspace.under(workdir).pipeline_results
    counts = write_archive(workdir, results, out, carry or [])
    weights = f"the weights of {', '.join(map(str, carry))}" if carry else "no weights"
    Console(stderr=True, highlight=False).print(
        f"wrote {escape(str(out))}: {counts['trials']} trials, {counts['runs']} runs, {counts['datasets']} datasets "
        f"({escape(weights)}) — `tfs report {escape(str(out))} --paper` prints the tables")
