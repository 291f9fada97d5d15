"""`tfs report`: the paper's tables (I, II, III), inference rates and paired tests from benchmark records."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.markup import escape

from tfs_cli.errors import TfsError
from tfs_cli.workspace import Workspace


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
    from tfs_cli.report.document import write_report

    written = write_report(results, fmt, with_paper, paired, out, figures, wm_eval, metric, failures)
    err = Console(stderr=True, highlight=False, soft_wrap=True)
    for warning, note in written.notes:
        err.print(f"[yellow]warning:[/] {escape(note)}" if warning else escape(note))
    if out is None:
        sys.stdout.write(written.text)
        return
    err.print(f"wrote {escape(str(out))} ({written.tables} tables, {written.fmt})")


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
