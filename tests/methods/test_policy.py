"""TacForeSight policy: fusion blocks behave, the policy overfits demos, the runtime path gives
exactly the training inputs, batched and single-environment use agree, the paper size holds."""

import numpy as np
import pytest
import torch

from tests.helpers import policy_preset as preset
from tests.helpers import run, run_two_ranks
from tfs_cli.config import load_preset
from tfs_cli.data.store import TrainingStore
from tfs_cli.inputs import InputSpec, causal_wrench, chunk_rows
from tfs_cli.methods.load import load_policy
from tfs_cli.nets.fusion import ChannelGate, TactileInteraction
from tfs_cli.sim.actions import absolute_targets, relative_actions, tcp_pose
from tfs_cli.train.policy import train_policy
from tfs_cli.train.sampler import PolicySampler
from tfs_cli.workspace import LATENTS


def test_cross_attention_reads_the_forecast_and_self_mode_ignores_it():
    torch.manual_seed(0)
    z, zhat = torch.randn(3, 4, 16), torch.randn(3, 4, 16)
    cross = TactileInteraction(16, 32, 4, 4, "cross")
    assert cross(z, zhat).shape == (3, 32)
    assert not torch.allclose(cross(z, zhat), cross(z, zhat + 1.0))
    alone = TactileInteraction(16, 32, 4, 4, "self")
    assert torch.allclose(alone(z, zhat), alone(z, torch.randn(3, 4, 16)))


def test_gate_lies_in_the_unit_interval_and_mixes_the_two_sources():
    torch.manual_seed(0)
    gate = ChannelGate(8, 16, 16)
    h_img, h_tac = torch.randn(5, 8) * 10, torch.randn(5, 16) * 10
    fused, alpha = gate(h_img, h_tac)
    assert fused.shape == (5, 16) and ((alpha >= 0) & (alpha <= 1)).all()
    image, tactile = gate.image(h_img), gate.tactile(h_tac)
    assert torch.allclose(fused, (1 - alpha) * image + alpha * tactile)
    with torch.no_grad():
        gate.gate[-1].bias.fill_(-50.0)                       # α → 0: the image alone
    assert torch.allclose(gate(h_img, h_tac)[0], image, atol=1e-5)


@pytest.mark.slow
def test_policy_overfits_five_demos(demos, tmp_path):
    store, wm = demos
    cfg = preset(train_policy={"steps": 500, "val_every": 500})
    final, _ = train_policy(store, cfg, "tacforesight", tmp_path / "run", ["swiping"], wm)
    import json

    records = [json.loads(line) for line in (tmp_path / "run" / "metrics.jsonl").read_text().splitlines()]
    first = records[0]["val_action_error"]
    assert final["action_error"] <= 0.2 * first, (first, final)


def test_chunk_frame_targets_are_the_demos_targets(demos):
    """The anchored chunk of frame t, taken back to each frame's own TCP, is the stored actions of
    frames t … t+L−1 (its first action is frame t's own); later actions differ as the demos move."""
    data = TrainingStore(demos[0])
    anchored = PolicySampler(data, np.arange(2), InputSpec(actions=6, action_frame="chunk"), seed=0)
    stepwise = PolicySampler(data, np.arange(2), InputSpec(actions=6), seed=0)
    rows = np.arange(anchored.frames)
    chunk = anchored.rows_batch(rows)["action"].numpy()
    stored = stepwise.rows_batch(rows)["action"].numpy()
    states = anchored.data["tcp"]
    pos, rot, width = absolute_targets(chunk, *tcp_pose(states[rows][:, None]))
    again = relative_actions(pos, rot, width, *tcp_pose(states[chunk_rows(rows, anchored.last, 6)]))
    np.testing.assert_allclose(chunk[:, 0], stored[:, 0], atol=1e-6)
    np.testing.assert_allclose(again, stored, atol=1e-6)
    assert np.abs(chunk[:, -1, :3] - stored[:, -1, :3]).max() > 1e-3


def test_runtime_inputs_equal_training_windows_and_batching_is_exact(demos, tmp_path):
    store, wm = demos
    out = tmp_path / "run"
    train_policy(store, preset(train_policy={"steps": 5, "val_every": 5}), "tacforesight", out, ["swiping"], wm)
    policy = load_policy(out)
    data = TrainingStore(store)
    data.attach(policy.spec.latents, wm / LATENTS)             # the world model's latents, beside it
    sampler = PolicySampler(data, np.arange(2), policy.spec, seed=0)
    episodes = [{k: data.episode(f"obs/{k}", e) for k in ("rgb", "tactile", "wrench", "state")} for e in range(2)]
    for episode in episodes:                         # what the run time has: the samples up to each frame
        episode["wrench"] = causal_wrench(episode["wrench"], np.zeros(len(episode["wrench"]), int))
    frames = 12
    policy.reset(seeds=[7, 8])
    batched = []
    for t in range(frames):
        obs = {k: np.stack([ep[k][t] for ep in episodes]) for k in episodes[0]}
        batched.append(policy.act(obs))
        inputs = policy.history.inputs()
        expected = sampler.rows_batch(np.array([t, int(data.episodes["length"][0]) + t]))
        for key, value in inputs.items():
            atol = 1e-5 if key == "z" else 0
            assert torch.allclose(value.float(), expected[key].float(), atol=atol), key
        if policy.last_latency[1]:                              # re-planned: the forecast was made now
            assert torch.allclose(policy.zhat, expected["zhat"], atol=2e-3 * (1 + expected["zhat"].abs().max()))
    for row, seed in enumerate((7, 8)):
        policy.reset(seeds=[seed])
        alone = [policy.act({k: v[t][None] for k, v in episodes[row].items()}) for t in range(frames)]
        np.testing.assert_allclose(np.concatenate(alone), np.stack(batched)[:, row], atol=1e-5)
    assert batched[0].shape == (2, 7) and policy.needs_rgb


def test_resume_with_ema_is_bit_identical(demos, tmp_path):
    from safetensors.torch import load_file

    store, wm = demos
    cfg = preset(train_policy={"steps": 6, "val_every": 3})
    train_policy(store, cfg, "tacforesight", tmp_path / "whole", ["swiping"], wm, device="cpu")

    def interrupt(step, parts):
        if step == 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        train_policy(store, cfg, "tacforesight", tmp_path / "cut", ["swiping"], wm, on_step=interrupt, device="cpu")
    train_policy(store, cfg, "tacforesight", tmp_path / "cut", ["swiping"], wm, resume=True, device="cpu")
    for name in ("model.safetensors", "train.safetensors"):          # EMA and raw weights
        whole, cut = load_file(str(tmp_path / "whole" / name)), load_file(str(tmp_path / "cut" / name))
        assert all(torch.equal(whole[k], cut[k]) for k in whole), name


def test_ablations_train_and_need_the_right_world_model(demos, tmp_path):
    store, wm = demos
    cfg = preset(train_policy={"steps": 2, "val_every": 2})
    for method in ("parallel_fusion", "no_predicted_tactile", "no_cross_attention", "no_adaptive_gate"):
        final, model = train_policy(store, cfg, method, tmp_path / method, ["swiping"], wm)
        assert np.isfinite(final["action_error"])
        assert (model.spec.latents == "") == (method == "parallel_fusion")
    from tfs_cli.errors import TfsError

    with pytest.raises(TfsError, match="condition none"):
        train_policy(store, cfg, "no_force_condition", tmp_path / "nfc", ["swiping"], wm)


def test_cli_train_policy(demos, tmp_path, capsys):
    store, wm = demos
    out = tmp_path / "cli"
    code, _, err = run(capsys, "train", "policy", "--method", "tacforesight", "--data", str(store), "--wm", str(wm),
                       "--preset", "test", "--set", "train_policy.steps=3", "--out", str(out), "--task", "swiping")
    assert code == 0, err
    assert (out / "model.safetensors").exists() and (out / "wm" / "model.safetensors").exists()
    assert run(capsys, "train", "policy", "--data", str(store), "--out", str(out), "--task", "swiping")[0] == 2
    code, _, err = run(capsys, "train", "policy", "--method", "nope", "--data", str(store))
    assert code == 2 and "unknown method" in err
    code, _, err = run(capsys, "train", "policy", "--data", str(store), "--wm", str(tmp_path / "missing"),
                       "--out", str(tmp_path / "x"), "--task", "swiping", "--preset", "test")
    assert code == 2 and "tfs train wm" in err


def test_paper_preset_size():
    from tfs_cli.methods.registry import get_method
    from tfs_cli.nets.vision import dinov2_small

    cfg = load_preset("paper")
    stats = {k: [0.0] * n for k, n in (("action_min", 7), ("state_mean", 17), ("wrench_mean", 6))}
    stats.update(action_max=[1.0] * 7, state_std=[1.0] * 17, wrench_std=[1.0] * 6)
    meta = {"stats": stats, "latent_dim": cfg["wm"]["dim"], "latents": "features/wm/x", "wm_horizon": 8,
            "vision_key": "features/vision/dinov2_small", "vision_dim": 384}
    model = get_method("tacforesight").build(cfg, meta)
    trained = sum(p.numel() for p in model.parameters())
    frozen = sum(p.numel() for p in dinov2_small().parameters())
    assert abs(trained + frozen - 68.9e6) <= 1e6, (trained, frozen)


def _ddp_rank(rank: int, store: str, wm: str, out: str, port: int, digests) -> None:
    """One data-parallel rank of a policy run: a few steps, then a digest of its EMA weights."""
    from pathlib import Path

    import torch.distributed as dist

    dist.init_process_group("gloo", init_method=f"tcp://127.0.0.1:{port}", rank=rank, world_size=2)
    try:
        cfg = preset(train_policy={"steps": 4, "val_every": 4, "val_batches": 1})
        _, model = train_policy(Path(store), cfg, "tacforesight", Path(out), ["swiping"], Path(wm), device="cpu")
        digests[rank] = [float(p.detach().double().sum()) for p in model.parameters()]
    finally:
        dist.destroy_process_group()


@pytest.mark.slow
def test_data_parallel_ranks_agree(demos, tmp_path):
    """Two gloo ranks: their own batches, averaged gradients, identical EMA weights; rank 0 writes."""
    store, wm = demos
    digests = run_two_ranks(_ddp_rank, (str(store), str(wm), str(tmp_path / "ddp")), timeout=180)
    assert digests[0] == digests[1]
    assert (tmp_path / "ddp" / "model.safetensors").exists()
