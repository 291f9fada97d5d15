"""The stage-time log of a working folder (runs/pipeline_stage_times.jsonl): one JSON line per stage
run, so the measured duration of a pipeline that took several invocations is the sum over them."""

from __future__ import annotations

import json
from datetime import UTC, datetime
from pathlib import Path

from tfs_cli.pipeline.outputs import WORKSPACE


def record_stage_time(name: str, status: str, seconds: float, path: Path = WORKSPACE.stage_times,
                      estimate_s: float | None = None) -> None:
    """Append one stage run (status `ran`, `failed` or `interrupted`, wall seconds, the seconds the plan
    estimated for what was left of it when it started, and when it ended, UTC) to the log."""
    path.parent.mkdir(parents=True, exist_ok=True)
    entry = {"stage": name, "status": status, "wall_s": round(seconds, 3),
             "ended": datetime.now(UTC).isoformat(timespec="seconds")}
    if estimate_s is not None:
        entry["estimate_s"] = round(estimate_s, 3)
    with path.open("a") as log:
        log.write(json.dumps(entry) + "\n")
        log.flush()


def measured_times(path: Path = WORKSPACE.stage_times) -> dict[str, float]:
    """Wall seconds per stage, summed over every run of it logged in this working folder."""
    totals: dict[str, float] = {}
    if path.exists():
        for line in path.read_text().splitlines():
            if line.strip():
                entry = json.loads(line)
                totals[entry["stage"]] = totals.get(entry["stage"], 0.0) + float(entry["wall_s"])
    return totals
