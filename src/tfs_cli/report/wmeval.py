"""Load world-model evaluations for Table II: `tfs eval wm --json` files and the condition study's results.json (tfs_cli.evaluate.conditions)."""

from __future__ import annotations

import json
from pathlib import Path

from tfs_cli.errors import TfsError
from tfs_cli.vocabulary import WM_CONDITIONS

FIG5A = Path("figures") / "fig5a.json"      # beside an eval.json the pipeline wrote: its run's Fig. 5a record

WRITERS = "`tfs eval wm --json FILE` or `python -m tfs_cli.evaluate.conditions` (OUT/results.json)"


def _runs(data: dict, path: Path) -> list[dict]:
    """The evaluations in one decoded file: one eval dict, or results.json's rows (a dict or a list per condition)."""
    if "rows" in data:
        rows = data["rows"]
        if not isinstance(rows, dict):
            raise TfsError(f"{path}: 'rows' must map each condition to its evaluations: give a file written by {WRITERS}")
        return [run for value in rows.values() for run in (value if isinstance(value, list) else [value])]
    return [data]


def load_wm_evals(paths: list[Path]) -> tuple[dict[str, list[dict]], list[str]]:
    """Evaluations per condition (one per training seed) and warnings; identical duplicates are dropped.
    An evaluation file with a Fig. 5a record beside it (the pipeline's run folders) carries it as `fig5a`."""
    by_condition: dict[str, list[dict]] = {}
    warnings: list[str] = []
    for path in paths:
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise TfsError(f"--wm-eval {path} does not exist: give a file written by {WRITERS}") from None
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise TfsError(f"--wm-eval {path} is not readable JSON ({exc.__class__.__name__}): "
                           f"give a file written by {WRITERS}") from None
        if not isinstance(data, dict):
            raise TfsError(f"--wm-eval {path} is not a JSON object: give a file written by {WRITERS}")
        beside = path.parent / FIG5A
        if "rows" not in data and beside.exists():
            try:
                data = data | {"fig5a": json.loads(beside.read_text(encoding="utf-8"))}
            except (OSError, UnicodeDecodeError, json.JSONDecodeError):
                warnings.append(f"{beside} is not readable JSON: its leads are left out")
        for run in _runs(data, path):
            condition = run.get("condition") if isinstance(run, dict) else None
            if condition not in WM_CONDITIONS:
                raise TfsError(f"--wm-eval {path}: condition {condition!r} is not one of {', '.join(WM_CONDITIONS)}: "
                               f"give a file written by {WRITERS}")
            for key in ("mse", "cosine", "kl_sym"):
                if not isinstance(run.get(key), int | float) or isinstance(run.get(key), bool):
                    raise TfsError(f"--wm-eval {path}: the {condition} evaluation lacks a number '{key}': "
                                   f"give a file written by {WRITERS}")
            runs = by_condition.setdefault(condition, [])
            if run in runs:
                warnings.append(f"--wm-eval {path}: dropped a duplicate {condition} evaluation")
                continue
            runs.append(run)
    return by_condition, warnings
