"""The usage users were promised, verbatim and in order, in a fresh working folder on the test
preset: collect → train wm → (bench names what is missing) → train policy → bench → report."""

import json

import pytest

from tests.helpers import run


@pytest.mark.slow                    # every promised command on real data: about a minute
def test_promised_usage_in_a_fresh_folder(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    fast = ["--preset", "test"]
    code, _, err = run(capsys, "collect", "--task", "locking", "--episodes", "2", *fast)
    assert code == 0, err
    assert (tmp_path / "data/locking/dataset.json").exists()
    code, _, err = run(capsys, "train", "wm", *fast, "--set", "train_wm.steps=10")
    assert code == 0, err
    assert (tmp_path / "runs/wm/default/model.safetensors").exists() and (tmp_path / "data/store.h5").exists()

    bench = ["bench", "--baselines", "dp,foar,rdp", "--tasks", "locking", "--trials", "1", *fast]
    code, _, err = run(capsys, *bench)
    assert code == 2
    missing = [part for part in " ".join(err.split()).split("`") if part.startswith("tfs train policy")]
    assert len(missing) == 4, err                        # tacforesight and the three baselines
    for command in missing:
        code, _, err = run(capsys, *command.split()[1:], "--set", "train_policy.steps=3")
        assert code == 0, (command, err)

    code, _, err = run(capsys, *bench)
    assert code == 0, err
    records = [json.loads(line) for line in (tmp_path / "results/latest/trials.jsonl").read_text().splitlines()]
    assert sorted(r["method"] for r in records) == ["dp", "foar", "rdp", "tacforesight"]
    assert all(r["failure"] in ("", "timeout") for r in records), records
    code, out, err = run(capsys, "report", "--format", "markdown")
    assert code == 0, err
    assert "| Ours |" in out and "Locking" in out and "n=1" in out
