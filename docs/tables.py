"""Regenerate the generated blocks of docs/benchmark.md: `make docs-tables`.

The block between the tables' markers is exactly what `tfs report results/cpu --paper` prints from the
committed records (Tables I–III, the reference rows and the inference table); tests/report/test_docs_tables.py
fails when the document and the records disagree. The block between the fields' markers lists the trial
record's keys with their docs (`tfs_cli.trials.TrialRecord`); tests/bench/test_trial_record.py fails when
the document and the type disagree.
"""

from __future__ import annotations

import subprocess
import sys
from dataclasses import fields
from pathlib import Path

ROOT = Path(__file__).parents[1]
DOC = ROOT / "docs" / "benchmark.md"
COMMAND = ["report", "results/cpu", "--paper"]
BEGIN = "<!-- begin: the output of `tfs report results/cpu --paper` (make docs-tables) -->\n"
END = "<!-- end of that output -->\n"
FIELDS_BEGIN = "<!-- begin: the fields of tfs_cli.trials.TrialRecord (make docs-tables) -->\n"
FIELDS_END = "<!-- end of the fields -->\n"


def printed() -> str:
    """What the command prints in the repository root."""
    done = subprocess.run([sys.executable, "-m", "tfs_cli", *COMMAND], cwd=ROOT, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"tfs {' '.join(COMMAND)} failed: {done.stderr.strip()}")
    return done.stdout


def record_fields() -> str:
    """The trial record's keys in order, each with its doc, as a markdown table."""
    from tfs_cli.trials import TrialRecord

    rows = [f"| `{f.name}` | {f.metadata['doc']} |" for f in fields(TrialRecord)]
    return "\n".join(["| key | what it holds |", "|---|---|", *rows]) + "\n"


def block(doc: str, begin: str = BEGIN, end: str = END) -> tuple[int, int]:
    """The character span of a generated block in `doc` (between its markers)."""
    return doc.index(begin) + len(begin), doc.index(end)


def main() -> None:
    doc = DOC.read_text()
    for begin, end, text in ((BEGIN, END, printed()), (FIELDS_BEGIN, FIELDS_END, record_fields())):
        start, stop = block(doc, begin, end)
        doc = doc[:start] + text + doc[stop:]
    DOC.write_text(doc)
    print(f"wrote the tables and the record's fields of {DOC.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
