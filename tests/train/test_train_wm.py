"""Training TacForceWM on real sim data: the loss falls, resume is bit-identical, eval reports."""

import hashlib
import json

import numpy as np
import pytest
import torch
from safetensors.torch import load_file

from tests.helpers import run, run_two_ranks
from tfs_cli.checkpoints import load_wm
from tfs_cli.config import load_preset
from tfs_cli.data.episode import write_episode
from tfs_cli.data.store import build_store
from tfs_cli.inputs import causal_wrench
from tfs_cli.nets.wm import StreamingWM
from tfs_cli.sim.episode import Recorder
from tfs_cli.sim.tasks.spec import load_task_spec
from tfs_cli.train.wm import train_wm


@pytest.fixture(scope="module")
def store(tmp_path_factory, sim_cfg):
    """A store of three short expert episodes (wiping and a primitive), no RGB."""
    folder = tmp_path_factory.mktemp("wm") / "data"
    (folder / "episodes").mkdir(parents=True)
    for i, (task, seed) in enumerate((("wiping", 1), ("primitives", 2), ("wiping", 3))):
        write_episode(folder / "episodes" / f"episode_{i:06d}.h5", Recorder(load_task_spec(task), sim_cfg, rgb=False).record(seed))
    path = folder.parent / "store.h5"
    build_store([folder], path, valid_ratio=0.34, split_seed=0)
    return path


def preset(**train):
    cfg = load_preset("test")
    cfg["train_wm"].update(train)
    return cfg


@pytest.mark.slow
def test_training_lowers_validation_mse_by_half(store, tmp_path):
    final, _ = train_wm(store, preset(steps=80), "wrench", tmp_path / "run")
    first = json.loads((tmp_path / "run" / "metrics.jsonl").read_text().splitlines()[0])
    assert final["rel_mse"] <= 0.5 * first["val_rel_mse"]
    assert final["cosine"] > first["val_cosine"]
    assert {"config.yaml", "model.safetensors", "state.pt", "metrics.jsonl"} <= {p.name for p in (tmp_path / "run").iterdir()}


@pytest.mark.slow
def test_resume_is_bit_identical_on_cpu(store, tmp_path):
    cfg = preset(steps=30, val_every=10)
    train_wm(store, cfg, "wrench", tmp_path / "whole", device="cpu")

    def interrupt(step, parts):
        if step == 25:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        train_wm(store, cfg, "wrench", tmp_path / "cut", on_step=interrupt, device="cpu")
    train_wm(store, cfg, "wrench", tmp_path / "cut", resume=True, device="cpu")      # from the step-20 checkpoint
    whole, cut = load_file(str(tmp_path / "whole" / "model.safetensors")), load_file(str(tmp_path / "cut" / "model.safetensors"))
    assert whole.keys() == cut.keys()
    for key in whole:
        assert torch.equal(whole[key], cut[key]), key
    logged = [json.loads(line) for line in (tmp_path / "cut" / "metrics.jsonl").read_text().splitlines()]
    assert [r["step"] for r in logged] == [json.loads(line)["step"] for line in
                                          (tmp_path / "whole" / "metrics.jsonl").read_text().splitlines()]


def test_cli_train_and_eval(store, tmp_path, capsys):
    out = tmp_path / "cli"
    code, _, err = run(capsys, "train", "wm", "--data", str(store), "--preset", "test", "--condition", "none",
                       "--set", "train_wm.steps=20", "--out", str(out))
    assert code == 0, err
    assert run(capsys, "train", "wm", "--data", str(store), "--preset", "test", "--out", str(out))[0] == 2   # exists
    code, out_text, _ = run(capsys, "eval", "wm", "--ckpt", str(out), "--data", str(store), "--json",
                            str(tmp_path / "m.json"))
    metrics = json.loads((tmp_path / "m.json").read_text())
    assert code == 0 and metrics["condition"] == "none" and {"mse", "cosine", "kl_sym"} <= set(metrics)
    assert metrics["train_seed"] == load_preset("test")["train_wm"]["seed"]
    assert len(metrics["window_mse"]) == metrics["windows"] and "window_mse" not in out_text     # paired tests read it
    assert np.mean(metrics["window_mse"]) == pytest.approx(metrics["mse"], rel=1e-4)
    assert run(capsys, "train", "wm", "--data", str(store), "--condition", "smell", "--out", str(tmp_path / "x"))[0] == 2


def test_latents_are_written_beside_the_model_and_the_store_is_untouched(store, tmp_path):
    import h5py

    before = hashlib.sha256(store.read_bytes()).hexdigest()
    train_wm(store, preset(steps=10), "wrench", tmp_path / "latents")
    assert hashlib.sha256(store.read_bytes()).hexdigest() == before
    assert sorted(p.name for p in (tmp_path / "latents").glob("latents*")) == ["latents.h5"]   # no temporary left
    with h5py.File(tmp_path / "latents" / "latents.h5") as group, h5py.File(store) as f:
        frames = f["frames/obs/tactile"].shape[0]
        horizon = load_preset("test")["wm"]["horizon"]
        assert group["z"].shape == (frames, 32) and group["zhat"].shape == (frames, horizon, 32)
        assert group.attrs["checkpoint"].startswith("sha256:") and group.attrs["store"].startswith("sha256:")
        z, zhat = group["z"][()], group["zhat"][()].astype(np.float32)
        first_length = int(f["episodes/length"][0])
        tactile = f["frames/obs/tactile"][:first_length]
        wrench = causal_wrench(f["frames/obs/wrench"][:first_length], np.zeros(first_length, int))
    model = load_wm(tmp_path / "latents")
    stream = StreamingWM(model)
    for t in range(min(first_length, horizon + 3)):       # the run-time path gives the stored latents
        predicted, latent = stream.step(torch.from_numpy(tactile[t]), torch.from_numpy(wrench[t]))
        assert np.allclose(latent.numpy(), z[t], atol=1e-5)
        assert np.allclose(predicted.numpy(), zhat[t], atol=2e-3 * (1 + np.abs(zhat[t]).max()))


def _ddp_rank(rank: int, store_path: str, out: str, port: int, digests) -> None:
    """One data-parallel rank: train a few steps, report a digest of its weights."""
    from pathlib import Path

    import torch.distributed as dist

    dist.init_process_group("gloo", init_method=f"tcp://127.0.0.1:{port}", rank=rank, world_size=2)
    try:
        _, model = train_wm(Path(store_path), preset(steps=6, val_every=6), "wrench", Path(out), device="cpu")
        digests[rank] = [float(p.detach().double().sum()) for p in model.parameters()]
    finally:
        dist.destroy_process_group()


@pytest.mark.slow
def test_data_parallel_ranks_agree(store, tmp_path):
    """Two gloo ranks on one machine: different batches, averaged gradients, identical weights."""
    digests = run_two_ranks(_ddp_rank, (str(store), str(tmp_path / "ddp")), timeout=120)
    assert digests[0] == digests[1]
    assert (tmp_path / "ddp" / "model.safetensors").exists()


def test_a_model_that_copies_the_present_has_zero_skill(store):
    """The copy baseline forecasts frame t + Δ as frame t; a predictor that returns its input does exactly that."""
    from tfs_cli.data.store import TrainingStore
    from tfs_cli.metrics import forecast_metrics
    from tfs_cli.nets.wm import TacForceWM
    from tfs_cli.train.windows import WindowSampler
    from tfs_cli.train.wm import window_streams

    class Copy(torch.nn.Module):
        def forward(self, z, condition):
            return z

    cfg = load_preset("test")["wm"]
    model = TacForceWM(cfg, "wrench")
    training = TrainingStore(store)
    sampler = WindowSampler(training, "valid", cfg["horizon"] + cfg["offset"], window_streams("wrench"), seed=0)
    untrained = forecast_metrics(model, sampler, 2, 4, torch.device("cpu"))
    model.predictor = Copy()
    copying = forecast_metrics(model, sampler, 2, 4, torch.device("cpu"))
    training.close()
    assert copying["copy_mse"] > 0 and copying["mse"] == pytest.approx(copying["copy_mse"], rel=1e-6)
    assert abs(copying["skill"]) < 1e-6
    assert untrained["skill"] < 0                      # an untrained head is worse than copying


def test_a_condition_on_a_shared_tokenizer_keeps_it_and_learns(store, tmp_path, capsys):
    """`--tokenizer RUN`: the state-conditioned run keeps RUN's tokenizer bit for bit in its checkpoint,
    trains on RUN's cached latents without SIGReg and its forecast error falls; `tfs eval wm` reads it on
    the tactile frames; a preset of other sizes is refused with one line."""
    from tfs_cli.evaluate.wm import eval_wm

    source = tmp_path / "wrench"
    train_wm(store, preset(steps=20), "wrench", source)
    final, model = train_wm(store, preset(steps=60), "state", tmp_path / "state", tokenizer=source)
    tokenizer = load_wm(source).tokenizer.state_dict()
    for key, value in model.tokenizer.state_dict().items():
        assert torch.equal(value, tokenizer[key]), key
    saved = load_wm(tmp_path / "state").tokenizer.state_dict()
    assert all(torch.equal(saved[k], tokenizer[k]) for k in tokenizer)
    logged = [json.loads(line) for line in (tmp_path / "state" / "metrics.jsonl").read_text().splitlines()]
    assert final["rel_mse"] < logged[0]["val_rel_mse"]
    assert all(r.get("sigreg", 0.0) == 0.0 for r in logged)
    evaluated = eval_wm(tmp_path / "state", store, "valid", batches=2, size=4)
    assert evaluated["condition"] == "state" and np.isfinite(evaluated["mse"])
    code, _, err = run(capsys, "train", "wm", "--data", str(store), "--preset", "test", "--condition", "none",
                       "--tokenizer", str(source), "--set", "train_wm.steps=5", "--no-latents",
                       "--out", str(tmp_path / "seed"))
    assert code == 0, err
    assert (tmp_path / "seed" / "model.safetensors").exists() and not (tmp_path / "seed" / "latents.h5").exists()
    code, _, err = run(capsys, "train", "wm", "--data", str(store), "--preset", "test", "--condition", "none",
                       "--tokenizer", str(source), "--set", "wm.dim=16", "--out", str(tmp_path / "other"))
    assert code == 2 and "differs from this preset's" in err and "Traceback" not in err


def test_a_run_on_a_shared_tokenizer_writes_that_tokenizers_z_and_its_own_forecasts(store, tmp_path):
    """The none run's latents: z copied from the tokenizer's latents (not recomputed; the same numbers),
    zhat its own predictor's, as a full recomputation gives them."""
    import h5py

    from tfs_cli.nets.tactile import TactileTokenizer
    from tfs_cli.train.wm import write_latents

    source = tmp_path / "wrench"
    train_wm(store, preset(steps=5), "wrench", source)
    frames = []
    counting = torch.nn.modules.module.register_module_forward_hook(
        lambda module, args, out: frames.append(len(args[0])) if isinstance(module, TactileTokenizer) else None)
    try:
        _, model = train_wm(store, preset(steps=5), "none", tmp_path / "none", tokenizer=source)
    finally:
        counting.remove()
    assert frames == []                              # neither training nor its latents ran the tokenizer
    write_latents(model, store, tmp_path / "recomputed.h5")
    with (h5py.File(source / "latents.h5") as tokenizer, h5py.File(tmp_path / "none" / "latents.h5") as shared,
          h5py.File(tmp_path / "recomputed.h5") as recomputed):
        assert np.array_equal(shared["z"][()], tokenizer["z"][()])
        np.testing.assert_allclose(shared["z"][()], recomputed["z"][()], atol=1e-5)
        np.testing.assert_allclose(shared["zhat"][()].astype(np.float32), recomputed["zhat"][()].astype(np.float32),
                                   atol=2e-3)
        assert not np.array_equal(shared["zhat"][()], tokenizer["zhat"][()])     # its own predictor's forecasts


@pytest.mark.slow
def test_the_conditions_study_trains_the_wrench_model_first_and_shares_its_tokenizer(store, tmp_path, monkeypatch):
    from tfs_cli.checkpoints import read_config
    from tfs_cli.evaluate import conditions

    out = tmp_path / "study"
    monkeypatch.setattr("sys.argv", ["conditions", str(store), "--preset", "test", "--steps", "10", "--seeds", "2",
                                     "--conditions", "none,wrench", "--out", str(out)])
    conditions.main()
    results = json.loads((out / "results.json").read_text())
    assert results["shared_tokenizer"] and list(results["rows"]) == ["wrench", "none"]
    assert [len(rows) for rows in results["rows"].values()] == [2, 2]
    for folder in ("none/seed0", "none/seed1", "wrench/seed1"):     # every seed on seed 0's tokenizer
        assert read_config(out / folder)["tokenizer"]["run"] == str(out / "wrench" / "seed0")
    assert "tokenizer" not in read_config(out / "wrench" / "seed0")
    assert [p.parent.name for p in out.rglob("latents.h5")] == ["seed0"]   # only the tokenizer's, for the others


def test_two_trainings_that_need_missing_latents_compute_them_once(store, tmp_path, monkeypatch):
    """The pipeline's two jobs both reading a tokenizer whose latents are missing (its run was stopped
    while writing them): one computes them, the other waits and reads that file."""
    import threading
    import time

    from tfs_cli.train import wm

    train_wm(store, preset(steps=5), "wrench", tmp_path / "tokenizer")
    (tmp_path / "tokenizer" / "latents.h5").unlink()
    writes, real = [], wm.write_latents

    def slow_write(*args, **kwargs):
        writes.append(args[2])
        time.sleep(0.5)                       # long enough for the other thread to find no file
        real(*args, **kwargs)

    monkeypatch.setattr(wm, "write_latents", slow_write)
    found = []
    threads = [threading.Thread(target=lambda: found.append(wm.ensure_latents(store, tmp_path / "tokenizer")))
               for _ in range(2)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert len(writes) == 1 and len(found) == 2 and found[0] == found[1]
    assert found[0][1].exists()


def test_a_run_on_a_shared_tokenizer_trains_the_same_whether_its_latents_were_there_or_not(store, tmp_path):
    """A machine that continues a run from its records lacks the tokenizer's latents: the run that
    computes them must start from the same weights as one that found them (it did not, 12-24)."""
    from tfs_cli.checkpoints import checkpoint_hash

    train_wm(store, preset(steps=5), "wrench", tmp_path / "tokenizer")
    train_wm(store, preset(steps=5), "none", tmp_path / "found", tokenizer=tmp_path / "tokenizer")
    (tmp_path / "tokenizer" / "latents.h5").unlink()
    train_wm(store, preset(steps=5), "none", tmp_path / "computed", tokenizer=tmp_path / "tokenizer")
    assert (tmp_path / "tokenizer" / "latents.h5").exists()
    assert checkpoint_hash(tmp_path / "computed") == checkpoint_hash(tmp_path / "found")


def test_latents_on_a_read_only_file_system_are_read_without_a_lock(store, tmp_path, monkeypatch):
    """An archived tokenizer on a read-only mount: its fresh latents are read, no lock file is needed."""
    import errno
    import pathlib

    from tfs_cli.train.wm import ensure_latents

    train_wm(store, preset(steps=5), "wrench", tmp_path / "archived")
    real_open = pathlib.Path.open

    def read_only(self, mode="r", *args, **kwargs):
        if self.name.endswith(".lock"):
            raise OSError(errno.EROFS, "Read-only file system", str(self))
        return real_open(self, mode, *args, **kwargs)

    monkeypatch.setattr(pathlib.Path, "open", read_only)
    assert ensure_latents(store, tmp_path / "archived")[1] == tmp_path / "archived" / "latents.h5"
    assert not list((tmp_path / "archived").glob(".*.lock"))
