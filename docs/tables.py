"""Regenerate the tables of docs/benchmark.md from the committed records: `make docs-tables`.

The block between the two markers is exactly what `tfs report results/cpu --paper` prints (Tables
I–III, the reference rows and the inference table); tests/test_docs_tables.py fails when the
document and the records disagree.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).parents[1]
DOC = ROOT / "docs" / "benchmark.md"
COMMAND = ["report", "results/cpu", "--paper"]
BEGIN = "<!-- begin: the output of `tfs report results/cpu --paper` (make docs-tables) -->\n"
END = "<!-- end of that output -->\n"


def printed() -> str:
    """What the command prints in the repository root."""
    done = subprocess.run([sys.executable, "-m", "tfs_cli", *COMMAND], cwd=ROOT, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"tfs {' '.join(COMMAND)} failed: {done.stderr.strip()}")
    return done.stdout


def block(doc: str) -> tuple[int, int]:
    """The character span of the generated block in `doc` (between the markers)."""
    start, end = doc.index(BEGIN) + len(BEGIN), doc.index(END)
    return start, end


def main() -> None:
    doc = DOC.read_text()
    start, end = block(doc)
    DOC.write_text(doc[:start] + printed() + doc[end:])
    print(f"wrote the tables of {DOC.relative_to(ROOT)} from results/cpu")


if __name__ == "__main__":
    main()
