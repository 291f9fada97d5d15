"""The experiment trackers: what metrics.jsonl holds reaches TensorBoard's event files (read back
with TensorBoard's own reader) and an offline W&B run folder; a resumed run logs each step once."""

from __future__ import annotations

import json

import pytest
import torch

from tfs_cli.checkpoints import Run
from tfs_cli.config import load_preset
from tfs_cli.errors import TfsError
from tfs_cli.train.loop import train
from tfs_cli.workspace import METRICS


def _fit(folder, log: str, steps: int, resume: bool = False) -> list[dict]:
    """A least-squares fit through the training loop; the metrics it logged."""
    torch.manual_seed(0)
    model = torch.nn.Linear(2, 1)
    x = torch.randn(32, 2)
    y = x @ torch.tensor([[1.0], [-2.0]])

    def step_loss(step):
        loss = ((model(x) - y) ** 2).mean()
        return loss, {"loss": loss.item()}

    def validate():
        with torch.no_grad():
            return {"mse": float(((model(x) - y) ** 2).mean())}

    cfg = {**load_preset("test")["train_wm"], "steps": steps, "val_every": 10, "warmup": 2, "lr": 0.05, "log": log}
    train(model, step_loss, validate, cfg, Run(folder), {"what": "a least-squares fit"}, resume=resume)
    return [json.loads(line) for line in (folder / METRICS).read_text().splitlines()]


def _events(folder) -> dict[str, list[tuple[int, float]]]:
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    events = EventAccumulator(str(folder / "tensorboard"))
    events.Reload()
    return {tag: [(e.step, e.value) for e in events.Scalars(tag)] for tag in events.Tags()["scalars"]}


def test_tensorboard_reads_back_what_the_metrics_file_holds(tmp_path):
    metrics = _fit(tmp_path / "run", "tensorboard", steps=30)
    events = _events(tmp_path / "run")
    assert [s for s, _ in events["loss"]] == [10, 20, 30]
    assert [s for s, _ in events["val_mse"]] == [0, 10, 20, 30]
    logged = {r["step"]: r for r in metrics}
    for tag in ("loss", "val_mse", "lr", "grad_norm"):
        assert [v for _, v in events[tag]] == pytest.approx([logged[s][tag] for s, _ in events[tag]], rel=1e-6)
    assert events["val_mse"][-1][1] < events["val_mse"][0][1]          # the fit learned, and the curve shows it


def test_a_resumed_run_logs_each_step_once(tmp_path):
    _fit(tmp_path / "run", "tensorboard", steps=20)
    _fit(tmp_path / "run", "tensorboard", steps=30, resume=True)
    steps = [s for s, _ in _events(tmp_path / "run")["loss"]]
    assert steps == [10, 20, 30]


@pytest.mark.slow                                  # W&B starts its service process
def test_wandb_offline_writes_a_run_folder(tmp_path, monkeypatch):
    monkeypatch.setenv("WANDB_SILENT", "true")
    monkeypatch.delenv("WANDB_MODE", raising=False)
    _fit(tmp_path / "run", "wandb", steps=10)
    runs = list((tmp_path / "run" / "wandb").glob("offline-run-*"))
    assert len(runs) == 1 and any(p.stat().st_size > 0 for p in runs[0].glob("run-*.wandb"))


def test_an_unknown_tracker_is_one_line():
    with pytest.raises(TfsError, match="train_policy.log must be one of none, tensorboard, wandb"):
        load_preset("test", ["train_policy.log=mlflow"])


def test_tfs_train_policy_log_tensorboard_writes_event_files(demos, tmp_path, capsys):
    from tests.helpers import run

    store, _ = demos
    out = tmp_path / "dp"
    code, _, err = run(capsys, "train", "policy", "--method", "dp", "--data", str(store), "--preset", "test",
                       "--set", "train_policy.steps=10", "--set", "train_policy.val_every=5", "--out", str(out),
                       "--task", "swiping", "--log", "tensorboard")
    assert code == 0, err
    events = _events(out)
    assert [s for s, _ in events["val_action_error"]] == [0, 5, 10] and [s for s, _ in events["loss"]] == [5, 10]
    assert run(capsys, "train", "policy", "--method", "dp", "--data", str(store), "--preset", "test",
               "--out", str(tmp_path / "x"), "--log", "mlflow")[0] != 0
