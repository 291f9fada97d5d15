"""`tfs dataset merge|split|drop` keep manifests true."""

import json

from tests.helpers import run
from tfs_cli.data.store import TrainingStore, build_store
from tfs_cli.data.validate import validate_path


def collect(tmp_path, capsys, name, episodes, seed=0):
    out = tmp_path / name
    assert run(capsys, "collect", "--task", "swiping", "--preset", "test", "--no-rgb", "--workers", "1",
               "--episodes", str(episodes), "--out", str(out), "--seed", str(seed))[0] == 0
    return out


def test_merge_split_drop(tmp_path, capsys):
    a, b = collect(tmp_path, capsys, "a", 2), collect(tmp_path, capsys, "b", 2, seed=0)
    merged = tmp_path / "m"
    assert run(capsys, "dataset", "merge", str(a), str(b), "--out", str(merged))[0] == 0
    files, problems, _ = validate_path(merged)
    assert len(files) == 4 and problems == []
    assert run(capsys, "dataset", "split", str(merged), "--valid-ratio", "0.5", "--seed", "1")[0] == 0
    splits = json.loads((merged / "dataset.json").read_text())["task_spec"]["splits"]
    assert len(splits["valid"]) == 2 and set(splits["train"]) | set(splits["valid"]) == {f"episodes/{f.name}" for f in files}
    store = tmp_path / "s.h5"
    build_store([merged], store)
    assert len(TrainingStore(store).split("valid")) == 2               # the recorded split is used
    assert run(capsys, "dataset", "drop", str(merged), "--index", "0,3")[0] == 0
    files, problems, _ = validate_path(merged)
    assert len(files) == 2 and problems == []
    assert run(capsys, "dataset", "drop", str(merged), "--index", "9")[0] == 2
    assert run(capsys, "dataset", "merge", str(a), "--out", str(merged))[0] == 2      # exists: refused
