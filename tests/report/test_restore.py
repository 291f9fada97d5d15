"""Continuing an archived run on a machine without its working folder (`tfs pipeline --records`): the
records go back into the cell folders, the carried weights with their run, the plan skips every job
whose users are recorded, and data made again must match the records."""

import json
from pathlib import Path

import pytest

from tests.helpers import run
from tests.pipeline.test_pipeline import fake_rates
from tfs_cli.config import load_preset
from tfs_cli.errors import TfsError
from tfs_cli.pipeline.plan import plan_stages
from tfs_cli.pipeline.stages import restorable
from tfs_cli.report.archive import check_dataset
from tfs_cli.report.restore import restore, restore_run


def _trial(method: str, setting: str, k: int) -> dict:
    return {"method": method, "setting": setting, "task": setting, "trial": k, "seed": 100000 + k,
            "score": 1.0, "success": True, "tfs_version": "0.1.0"}


def _bench_cell(work: Path, method: str, setting: str, trials: int, seed: int = 0) -> None:
    folder = work / "results" / "pipeline" / setting / (f"{method}-seed{seed}" if seed else method)
    folder.mkdir(parents=True)
    key = f"{method}/{setting}" + (f"-seed{seed}" if seed else "")
    (folder / "bench.json").write_text(json.dumps({
        "preset": "cpu", "seed_base": 100000, "trials": trials, "cells": [[method, setting]], "methods": [method],
        "settings": [setting], "checkpoints": {key: "sha256:" + key}, "policies": {},
        "cost": {key: {"trials": trials, "timed": trials}}}))
    seeded = {"train_seed": seed} if seed else {}
    (folder / "trials.jsonl").write_text("".join(json.dumps(_trial(method, setting, k) | seeded) + "\n"
                                                 for k in range(trials)))


def _run(folder: Path, weights: bool) -> None:
    folder.mkdir(parents=True)
    (folder / "config.yaml").write_text("model: x\n")
    (folder / "metrics.jsonl").write_text('{"step": 500}\n')
    if weights:
        (folder / "model.safetensors").write_bytes(b"weights")
        (folder / "state.pt").write_bytes(b"optimizer")


def test_an_archive_with_carried_weights_restores_the_cells_logs_and_that_run(tmp_path, capsys):
    work = tmp_path / "work"
    for method, setting in (("dp", "wiping"), ("expert", "wiping"), ("dp", "swiping")):
        _bench_cell(work, method, setting, 3)
    _bench_cell(work, "dp", "wiping", 3, seed=1)             # another training seed of a cell
    _bench_cell(work, "rdp", "wiping", 2)                   # stopped mid-cell: benched again whole, never mixed
    plan = json.loads((work / "results" / "pipeline" / "wiping" / "rdp" / "bench.json").read_text())
    (work / "results" / "pipeline" / "wiping" / "rdp" / "bench.json").write_text(json.dumps(plan | {"trials": 3}))
    _run(work / "runs" / "wm" / "default", weights=True)
    (work / "runs" / "wm" / "default" / "figures").mkdir()
    (work / "runs" / "wm" / "default" / "figures" / "fig5a.json").write_text('{"mean_lead_ms": 100.0}')
    _run(work / "runs" / "policy" / "dp" / "wiping", weights=True)
    (work / "runs" / "pipeline_stage_times.jsonl").write_text('{"stage": "collect wiping", "wall_s": 1.0}\n')
    (work / "runs" / "pipeline_calibration.json").write_text('{"rates": {}}\n')
    archived = tmp_path / "results" / "cpu"
    code, _, err = run(capsys, "archive", str(work), "--out", str(archived), "--carry", "runs/wm/default")
    assert code == 0 and "the weights of runs/wm/default" in err, err
    assert sorted(p.name for p in (archived / "carry" / "runs" / "wm" / "default").iterdir()) == ["model.safetensors",
                                                                                                 "state.pt"]
    assert not (archived / "carry" / "runs" / "policy").exists()

    fresh = tmp_path / "fresh"                             # the next machine: nothing of the working folder
    assert restore(archived, fresh) == {"trials": 12, "logs": 2, "carried": 1}
    for method, setting, folder in (("dp", "wiping", "dp"), ("expert", "wiping", "expert"), ("dp", "swiping", "dp"),
                                    ("dp", "wiping", "dp-seed1")):
        cell = fresh / "results" / "pipeline" / setting / folder
        assert (cell / "trials.jsonl").read_text() == (work / "results" / "pipeline" / setting / folder
                                                       / "trials.jsonl").read_text()
        plan = json.loads((cell / "bench.json").read_text())
        assert plan["cells"] == [[method, setting]] and set(plan["cost"]) == set(plan["checkpoints"]) == {
            f"{method}/{setting}" + folder.removeprefix(method)}
    wm = fresh / "runs" / "wm" / "default"
    assert (wm / "state.pt").read_bytes() == b"optimizer" and (wm / "metrics.jsonl").read_text() == '{"step": 500}\n'
    assert (wm / "figures" / "fig5a.json").read_text() == '{"mean_lead_ms": 100.0}'        # Fig. 5's record too
    assert not (fresh / "runs" / "policy").exists()          # a run without weights comes back only when unneeded
    assert not (fresh / "results" / "pipeline" / "wiping" / "rdp").exists()
    assert restore(archived, fresh) == {"trials": 0, "logs": 0, "carried": 0}       # nothing twice
    assert restore_run(archived, fresh, Path("runs/policy/dp/wiping"))
    assert sorted(p.name for p in (fresh / "runs" / "policy" / "dp" / "wiping").iterdir()) == ["config.yaml",
                                                                                              "metrics.jsonl"]
    again = tmp_path / "again"                              # archiving the continued folder keeps every record
    assert run(capsys, "archive", str(fresh), "--out", str(again))[0] == 0
    assert sorted((again / "trials.jsonl").read_text().splitlines()) == sorted(
        line for line in (archived / "trials.jsonl").read_text().splitlines() if '"rdp"' not in line)


def test_the_plan_skips_the_jobs_whose_users_are_recorded(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    cfg = load_preset("cpu")
    trials = cfg["bench"]["trials"]

    def plan() -> dict:
        return {s.name: s for s in plan_stages("cpu", cfg, fake_rates(cfg))}

    stages = plan()
    assert not any(s.recorded for s in stages.values())
    def bench_stage(stage) -> None:
        arguments = stage.command.arguments
        _bench_cell(tmp_path, arguments["methods"], arguments["tasks"], trials, arguments["train_seed"])

    for stage in [s for n, s in stages.items() if n.startswith("bench ") and s.command.arguments["tasks"] == "wiping"]:
        bench_stage(stage)
    stages = plan()
    assert stages["train policy dp wiping"].recorded and stages["train policy tacforesight wiping"].recorded
    assert not stages["train policy dp swiping"].done and not stages["collect wiping"].done
    assert not stages["train wm (wrench)"].done          # the other settings' TacForeSight still read it
    for stage in [s for n, s in stages.items() if n.startswith("bench ") and s.command.arguments["tasks"] != "wiping"]:
        bench_stage(stage)
    stages = plan()
    assert all(stages[n].recorded for n in stages if n.startswith("train policy"))
    wrench, none = stages["train wm (wrench)"], stages["train wm (none)"]
    left = restorable(list(stages.values()))
    assert none in left and wrench not in left           # the other world models still read its tokenizer
    for stage in [s for s in stages.values() if s.name.startswith("eval wm")]:
        stage.run.mkdir(parents=True, exist_ok=True)      # what restore_run brings back: their evaluations
        (stage.run / "eval.json").write_text("{}")
    stages = plan()
    assert all(s.done for s in stages.values() if s.parallel)
    assert stages["train wm (wrench)"].recorded and stages["collect wiping"].recorded
    assert not stages["report"].done


def _manifest(folder: Path, frames: list[int]) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    episodes = [{"file": f"episodes/episode_{i:06d}.h5", "seed": i, "success": True, "score": 1.0, "frames": n,
                 "events": [], "estimate_error": {"position_m": [0.001 * i, 0.0, 0.0], "yaw_deg": 0.0}}
                for i, n in enumerate(frames)]
    (folder / "dataset.json").write_text(json.dumps({"task": folder.name, "episodes": episodes}))


def test_data_made_again_must_match_the_records(tmp_path):
    records, work = tmp_path / "records", tmp_path / "work"
    _manifest(records / "data" / "wiping", [300, 310, 320])
    _manifest(work / "data" / "wiping", [300, 310, 320])
    check_dataset(records, work / "data" / "wiping")
    _manifest(work / "data" / "wiping", [300, 311, 320])
    with pytest.raises(TfsError, match="episode of seed 1: frames 311, recorded 310"):
        check_dataset(records, work / "data" / "wiping")
    _manifest(work / "data" / "wiping", [300, 310])
    with pytest.raises(TfsError, match="holds 2 episodes"):
        check_dataset(records, work / "data" / "wiping")
    check_dataset(records, work / "data" / "wiping", complete=False)          # still being collected
    manifest = work / "data" / "wiping" / "dataset.json"                     # two workers: seed 1 before seed 0
    partial = json.loads(manifest.read_text())
    _manifest(work / "data" / "wiping", [300, 310, 320])
    partial["episodes"] = json.loads(manifest.read_text())["episodes"][1:][::-1]
    manifest.write_text(json.dumps(partial))
    check_dataset(records, work / "data" / "wiping", complete=False)
    partial["episodes"][0]["seed"] = 7
    manifest.write_text(json.dumps(partial))
    with pytest.raises(TfsError, match="episode of seed 7: not in the records"):
        check_dataset(records, work / "data" / "wiping", complete=False)
    check_dataset(records, work / "data" / "swiping")        # no record of it: nothing to compare
    _manifest(records / "data" / "swiping", [300, 310])       # archived while being collected ...
    _manifest(work / "data" / "swiping", [300, 310, 320, 330])
    check_dataset(records, work / "data" / "swiping", complete=False)       # ... which went on
    check_dataset(records, work / "data" / "swiping")
    _manifest(work / "data" / "swiping", [300, 311, 320, 330])
    with pytest.raises(TfsError, match="episode of seed 1: frames 311, recorded 310"):
        check_dataset(records, work / "data" / "swiping", complete=False)


def test_pipeline_records_refuses_a_folder_that_is_no_archive(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)                               # the pipeline works in its --out folder
    (tmp_path / "empty").mkdir()
    code, _, err = run(capsys, "pipeline", "--preset", "quick", "--out", str(tmp_path / "work"),
                       "--records", str(tmp_path / "empty"), "--dry-run")
    assert code == 2 and "holds no archive" in err and "Traceback" not in err


def test_a_second_pipeline_in_the_same_folder_is_refused(tmp_path, capsys, monkeypatch):
    """Two pipelines in one working folder would collect and train into the same files."""
    import fcntl

    monkeypatch.chdir(tmp_path)                               # the pipeline works in its --out folder
    work = tmp_path / "work"
    work.mkdir()
    held = (work / ".tfs-pipeline.lock").open("a+")
    fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
    held.write("4242\n")
    held.flush()
    try:
        code, _, err = run(capsys, "pipeline", "--preset", "quick", "--out", str(work), "--records", str(tmp_path))
    finally:
        held.close()
    assert code == 2 and "another tfs pipeline is running" in err and "pid 4242" in err and "Traceback" not in err
