"""docs/benchmark.md shows Tables I–III exactly as `tfs report results/cpu --paper` prints them from
the committed records (`make docs-tables` rewrites them)."""

import importlib.util
from pathlib import Path

DOCS = Path(__file__).parents[2] / "docs"


def _tables():
    spec = importlib.util.spec_from_file_location("docs_tables", DOCS / "tables.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_benchmark_document_shows_the_tables_the_records_give():
    tables = _tables()
    doc = tables.DOC.read_text()
    start, end = tables.block(doc)
    assert doc[start:end] == tables.printed(), "docs/benchmark.md differs from results/cpu: run `make docs-tables`"
