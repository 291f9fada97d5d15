"""The structure of the package (docs/design.md#the-layers): the import-linter contracts in pyproject.toml
hold, and they catch an import that runs back up."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("importlinter")

ROOT = Path(__file__).resolve().parents[1]


def lint_imports(root: Path) -> subprocess.CompletedProcess:
    """`lint-imports` on the package under `root`/src, with `root`/pyproject.toml's contracts."""
    env = {**os.environ, "PYTHONPATH": str(root / "src")}
    command = "import sys; from importlinter.cli import lint_imports_command; sys.exit(lint_imports_command())"
    return subprocess.run([sys.executable, "-c", command, "--no-cache"], cwd=root, env=env, capture_output=True,
                          text=True, timeout=300)


def test_the_layer_contracts_hold():
    done = lint_imports(ROOT)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    assert "0 broken" in done.stdout


def test_an_import_from_the_run_time_into_the_trainer_breaks_them(tmp_path):
    shutil.copytree(ROOT / "src" / "tfs_cli", tmp_path / "src" / "tfs_cli",
                    ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path)
    with open(tmp_path / "src" / "tfs_cli" / "runtime" / "history.py", "a") as module:
        module.write("\nfrom tfs_cli.train import loop  # noqa: E402,F401\n")
    done = lint_imports(tmp_path)
    assert done.returncode != 0
    assert "The run time and the methods need no trainer BROKEN" in done.stdout
    assert "Layers: imports run downward only BROKEN" in done.stdout
