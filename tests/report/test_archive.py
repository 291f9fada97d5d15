"""`tfs archive`: a working folder's records without weights, and `tfs report` reading them back."""

import json

from tests.helpers import run


def _workdir(root):
    """A working folder as the pipeline leaves it: runs with weights, a policy's copy of its world model,
    bench records, a dataset manifest and the stage log."""
    wm = root / "runs" / "wm" / "default"
    policy = root / "runs" / "policy" / "dp" / "wiping"
    for folder in (wm, policy, policy / "wm"):
        folder.mkdir(parents=True)
        (folder / "config.yaml").write_text("model: x\n")
        (folder / "model.safetensors").write_bytes(b"weights")
        (folder / "metrics.jsonl").write_text('{"step": 10}\n')
    (wm / "eval.json").write_text(json.dumps({"condition": "wrench", "mse": 0.02, "cosine": 0.97, "kl_sym": 0.01,
                                              "rel_mse": 0.1, "skill": 0.3, "split": "valid"}))
    (wm / "latents.h5").write_bytes(b"latents")
    (root / "runs" / "pipeline_stage_times.jsonl").write_text('{"stage": "bench", "status": "ran", "wall_s": 1.0}\n')
    results = root / "results" / "pipeline"
    results.mkdir(parents=True)
    (results / "bench.json").write_text("{}")
    (results / "trials.jsonl").write_text("")
    (root / "data" / "wiping").mkdir(parents=True)
    (root / "data" / "wiping" / "dataset.json").write_text("{}")
    return root


def test_archive_copies_the_records_and_no_weights_and_report_reads_table_two(tmp_path, capsys):
    work = _workdir(tmp_path / "work")
    out = tmp_path / "results" / "cpu"
    code, _, err = run(capsys, "archive", str(work), "--out", str(out))
    assert code == 0, err
    files = sorted(str(p.relative_to(out)) for p in out.rglob("*") if p.is_file())
    assert files == ["bench.json", "data/wiping/dataset.json", "runs/pipeline_stage_times.jsonl",
                     "runs/policy/dp/wiping/config.yaml", "runs/policy/dp/wiping/metrics.jsonl",
                     "runs/wm/default/config.yaml", "runs/wm/default/eval.json", "runs/wm/default/metrics.jsonl",
                     "trials.jsonl"]
    (work / "runs" / "wm" / "default" / "metrics.jsonl").write_text('{"step": 20}\n')
    assert run(capsys, "archive", str(work), "--out", str(out))[0] == 0          # a later archive replaces it
    assert (out / "runs" / "wm" / "default" / "metrics.jsonl").read_text() == '{"step": 20}\n'
    assert not list(out.parent.glob(".cpu*"))                                   # nothing temporary left
    code, text, err = run(capsys, "report", str(out))
    assert code == 0, err
    assert "Wrist Wrench" in text and "0.020" in text
    (out / "trials.jsonl").unlink()                   # an archive of the world models only: Table II alone
    code, text, err = run(capsys, "report", str(out))
    assert code == 0 and "Wrist Wrench" in text and "Table I " not in text, err


def test_archive_refuses_bad_input_with_one_line(tmp_path, capsys):
    code, _, err = run(capsys, "archive", str(tmp_path / "missing"), "--out", str(tmp_path / "out"))
    assert code == 2 and "is not a folder" in err and "Traceback" not in err
    (tmp_path / "empty").mkdir()
    code, _, err = run(capsys, "archive", str(tmp_path / "empty"), "--out", str(tmp_path / "out"))
    assert code == 2 and "holds no records" in err and not (tmp_path / "out").exists()
    code, _, err = run(capsys, "archive", str(tmp_path / "empty"))
    assert code == 2 and "give --out" in err


def _bench_folder(folder, setting, seed_base=100000):
    """A cell's bench folder as `tfs bench --methods dp --tasks SETTING` leaves it: its plan and one trial."""
    folder.mkdir(parents=True)
    cell = f"dp/{setting}"
    (folder / "bench.json").write_text(json.dumps({
        "preset": "cpu", "seed_base": seed_base, "trials": 1, "cells": [["dp", setting]], "methods": ["dp"],
        "settings": [setting], "checkpoints": {cell: "sha256:" + setting}, "policies": {},
        "cost": {cell: {"trials": 1, "timed": 1}}}))
    (folder / "trials.jsonl").write_text(json.dumps({"method": "dp", "setting": setting, "task": setting, "trial": 0,
                                                     "seed": seed_base, "score": 0.5, "success": False}) + "\n")


def test_archive_merges_the_pipelines_bench_of_each_cell(tmp_path, capsys):
    work = tmp_path / "work"
    results = work / "results" / "pipeline"
    for setting in ("wiping", "swiping"):
        _bench_folder(results / setting / "dp", setting)
        (results / setting / "latest").symlink_to("dp")       # the link bench leaves beside its folder
    out = tmp_path / "results" / "cpu"
    code, _, err = run(capsys, "archive", str(work), "--out", str(out))
    assert code == 0 and "2 trials" in err, err
    trials = [json.loads(line) for line in (out / "trials.jsonl").read_text().splitlines()]
    assert [t["setting"] for t in trials] == ["swiping", "wiping"]
    plan = json.loads((out / "bench.json").read_text())
    assert sorted(map(tuple, plan["cells"])) == [("dp", "swiping"), ("dp", "wiping")]
    assert set(plan["cost"]) == set(plan["checkpoints"]) == {"dp/swiping", "dp/wiping"}
    _bench_folder(results / "locking" / "dp", "locking", seed_base=7)     # another seed set cannot share the tables
    code, _, err = run(capsys, "archive", str(work), "--out", str(out))
    assert code == 2 and "with seed_base" in err and "locking/dp with 7" in err and "Traceback" not in err
    assert json.loads((out / "bench.json").read_text())["cells"] == plan["cells"]     # the old archive stands


def _episodes_manifest(folder, frames):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "dataset.json").write_text(json.dumps({"episodes": [
        {"seed": i, "success": True, "score": 1.0, "frames": n, "events": [], "estimate_error": None}
        for i, n in enumerate(frames)]}))


def test_an_archive_into_earlier_records_keeps_what_the_working_folder_lacks(tmp_path, capsys):
    """A resumed run archived midway (its working folder restored from the records, part re-made) must not
    drop the records' other cells, runs or longer manifests; data made again differently are refused."""
    work, out = tmp_path / "work", tmp_path / "results" / "cpu"
    results = work / "results" / "pipeline"
    _bench_folder(results / "wiping" / "dp", "wiping")
    (work / "runs" / "wm" / "none").mkdir(parents=True)
    (work / "runs" / "wm" / "none" / "config.yaml").write_text("model: none\n")
    _episodes_manifest(work / "data" / "locking", [378, 379, 380])
    assert run(capsys, "archive", str(work), "--out", str(out))[0] == 0

    fresh = tmp_path / "fresh"                      # the next machine: one other cell benched, nothing else yet
    _bench_folder(fresh / "results" / "pipeline" / "swiping" / "dp", "swiping")
    _episodes_manifest(fresh / "data" / "locking", [378])
    code, _, err = run(capsys, "archive", str(fresh), "--out", str(out))
    assert code == 0 and "2 trials" in err, err
    assert sorted(json.loads(line)["setting"] for line in (out / "trials.jsonl").read_text().splitlines()) == \
        ["swiping", "wiping"]
    plan = json.loads((out / "bench.json").read_text())
    assert sorted(map(tuple, plan["cells"])) == [("dp", "swiping"), ("dp", "wiping")]
    assert set(plan["checkpoints"]) == {"dp/swiping", "dp/wiping"}
    assert (out / "runs" / "wm" / "none" / "config.yaml").read_text() == "model: none\n"
    assert len(json.loads((out / "data" / "locking" / "dataset.json").read_text())["episodes"]) == 3

    _episodes_manifest(fresh / "data" / "locking", [378, 380])          # another host's physics: refused
    code, _, err = run(capsys, "archive", str(fresh), "--out", str(out))
    assert code == 2 and "episode of seed 1: frames 380, recorded 379" in err and "Traceback" not in err
    assert len(json.loads((out / "data" / "locking" / "dataset.json").read_text())["episodes"]) == 3
