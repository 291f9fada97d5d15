"""KineDex and RDP: RDP's tokenizer reconstructs held-out chunks and its decoder is causal in the fast
feedback; KineDex's force loop pushes along the tool axis within its clamp; both overfit five demos;
the runtime policies react to the wrench within a chunk and batch exactly."""

import json

import numpy as np
import pytest
import torch

from tests.helpers import policy_preset, run
from tfs_cli.data.store import TrainingStore
from tfs_cli.methods.kinedex import build
from tfs_cli.methods.kinedex.runtime import ForceLoop, KineDexRuntime, tool_axis
from tfs_cli.methods.load import load_policy
from tfs_cli.methods.rdp.model import RDP
from tfs_cli.sim.actions import tcp_pose
from tfs_cli.train.policy import episode_stats, train_policy
from tfs_cli.train.sampler import PolicySampler

torch.set_num_threads(1)

# the fewest steps (test preset, lr 0.002, batch 32) that pass with margin: DDPM's epsilon objective fits the
# 56-value chunk far slower than flow matching. On the first task suite's swiping demos KineDex went 0.75 → 0.12
# at 800 steps and RDP 0.38 → 0.05 at 400; the suite-v2 demos (a long approach from the start, retries) fit
# slower: 0.78 → 0.18 and 0.35 → 0.08 at those budgets
OVERFIT = {"kinedex": 1500, "rdp": 600}   # kinedex 1100 reached 0.23 with the test preset's 8-16-32-64 image CNN
TOKENIZER_STEPS = 700     # 400 reached 0.38 of the held-out chunks' spread on the suite-v2 demos (0.3 before)


def stats_of(store) -> dict:
    return episode_stats(TrainingStore(store), np.arange(5), policy_preset()["policy"])


def unit_stats() -> dict:
    stats = {k: [0.0] * n for k, n in (("action_min", 7), ("state_mean", 17), ("wrench_mean", 6))}
    stats.update(action_max=[1.0] * 7, state_std=[1.0] * 17, wrench_std=[1.0] * 6)
    return stats


def rotation_6d(rotation: np.ndarray) -> np.ndarray:
    return np.r_[rotation[:, 0], rotation[:, 1]]


@pytest.mark.slow
def test_rdp_tokenizer_reconstructs_held_out_chunks(demos):
    store, _ = demos
    torch.manual_seed(0)
    cfg = policy_preset()
    model = RDP(cfg["policy"], cfg["baselines"]["rdp"], stats_of(store))
    data = TrainingStore(store)
    train, held = PolicySampler(data, np.arange(4), model.spec, 0), PolicySampler(data, np.array([4]), model.spec, 1)
    optimizer = torch.optim.Adam([*model.encoder.parameters(), *model.decoder.parameters()], lr=3e-3)
    for step in range(TOKENIZER_STEPS):
        reconstruction, kl, _ = model.tokenizer_loss(train.batch(step, 32), torch.Generator().manual_seed(step))
        optimizer.zero_grad()
        (reconstruction + model.kl_weight * kl).backward()
        optimizer.step()
    batch = held.rows_batch(np.arange(held.frames))
    with torch.no_grad():
        target = model.normalizer.action(batch["action"])
        rebuilt = model.decoder(model.encoder(target)[0], model.chunk_feedback(batch))
    error = (rebuilt - target).abs().mean().item()
    spread = (target - target.mean((0, 1))).abs().mean().item()
    assert error < 0.45 * spread, (error, spread)      # a decoder that learned nothing: about 1.0


def test_rdp_decoder_is_causal_in_the_fast_feedback():
    torch.manual_seed(0)
    cfg = policy_preset()
    base_cfg, horizon = cfg["baselines"]["rdp"], cfg["policy"]["horizon"]
    decoder = RDP(cfg["policy"], base_cfg, unit_stats()).decoder
    latent = torch.randn(3, horizon // base_cfg["downsample"], base_cfg["latent_channels"])
    feedback = torch.randn(3, horizon, 6)
    base = decoder(latent, feedback)
    for k in range(horizon):
        changed = feedback.clone()
        changed[:, k] += 1.0
        out = decoder(latent, changed)
        assert torch.equal(out[:, :k], base[:, :k]), k
        assert ((out[:, k:] - base[:, k:]).abs().amax(-1) > 1e-5).all(), k
    assert torch.allclose(decoder(latent, feedback[:, :5]), base[:, :5], atol=1e-6)       # decoding a prefix


def test_kinedex_force_loop_pushes_along_the_tool_axis_within_its_clamp():
    loop = ForceLoop(gain=0.3, stiffness=600.0, limit=0.01)
    loop.reset(3)
    predicted, measured = np.array([5.0, 2.0, 4.0]), np.array([2.0, 2.0, 6.0])
    np.testing.assert_allclose(loop.update(predicted, measured), [0.3 * 3 / 600, 0.0, -0.3 * 2 / 600])
    for _ in range(200):
        offset = loop.update(predicted, measured)
    np.testing.assert_allclose(offset, [0.01, 0.0, -0.01])

    cfg = policy_preset()
    model = build(cfg, {"stats": unit_stats()})
    runtime = KineDexRuntime(model, cfg["policy"]["execute"])
    runtime.reset(seeds=[0, 1])
    angle = 0.4                                   # the second TCP tilted about world x: z = (0, −sin, cos)
    tilted = np.array([[1, 0, 0], [0, np.cos(angle), -np.sin(angle)], [0, np.sin(angle), np.cos(angle)]])
    state = np.zeros((2, 17), np.float32)
    state[0, 3:9], state[1, 3:9] = rotation_6d(np.eye(3)), rotation_6d(tilted)
    np.testing.assert_allclose(tool_axis(state), [[0, 0, 1], tilted[:, 2]], atol=1e-6)
    runtime.chunk = np.zeros((2, cfg["policy"]["horizon"], 7), np.float32)   # hold the re-planning pose
    runtime.anchor = tcp_pose(state)
    runtime.forces = np.full((2, cfg["policy"]["horizon"]), 3.0)
    wrench = np.zeros((2, 4, 6), np.float32)
    wrench[:, :, 2] = [[-3.0], [-1.0]]            # measured F_n = 3 N (no gap) and 1 N (2 N short)
    action = runtime.step_action(0, {"wrench": wrench, "state": state})
    np.testing.assert_allclose(action[0], 0.0, atol=1e-7)
    np.testing.assert_allclose(action[1, :3], 0.3 * 2 / 600 * tilted[:, 2], atol=1e-7)
    assert np.all(action[:, 3:] == 0)


def validation_errors(out) -> tuple[float, float]:
    records = [json.loads(line) for line in (out / "metrics.jsonl").read_text().splitlines()]
    errors = [r["val_action_error"] for r in records if "val_action_error" in r]
    return errors[0], errors[-1]


@pytest.mark.slow
@pytest.mark.parametrize("method", sorted(OVERFIT))
def test_overfits_five_demos(demos, tmp_path, method):
    store, _ = demos
    steps = OVERFIT[method]
    cfg = policy_preset(train_policy={"steps": steps, "val_every": steps})
    train_policy(store, cfg, method, tmp_path / "run", ["swiping"])
    first, final = validation_errors(tmp_path / "run")
    assert final <= 0.2 * first, (first, final)


@pytest.mark.parametrize("method", ["kinedex", "rdp"])
def test_runtime_reacts_to_the_wrench_and_batches_exactly(demos, tmp_path, capsys, method):
    store, _ = demos
    out = tmp_path / method
    code, _, err = run(capsys, "train", "policy", "--method", method, "--data", str(store), "--preset", "test",
                       "--set", "train_policy.steps=3", "--out", str(out), "--task", "swiping")
    assert code == 0, err
    policy = load_policy(out)
    data = TrainingStore(store)
    episodes = [{k: data.episode(f"obs/{k}", e) for k in ("rgb", "tactile", "wrench", "state")} for e in range(2)]
    frames, execute = 10, policy.execute
    policy.reset(seeds=[7, 8])
    batched = []
    for t in range(frames):
        batched.append(policy.act({k: np.stack([ep[k][t] for ep in episodes]) for k in episodes[0]}))
    assert batched[0].shape == (2, 7) and batched[0].dtype == np.float32
    for row, seed in enumerate((7, 8)):
        policy.reset(seeds=[seed])
        alone = [policy.act({k: v[t][None] for k, v in episodes[row].items()}) for t in range(frames)]
        np.testing.assert_allclose(np.concatenate(alone), np.stack(batched)[:, row], atol=1e-5)
    # the same episode with 3 N more pressing at step 1 of the first chunk: that step's action changes
    policy.reset(seeds=[7])
    for t in range(2):
        obs = {k: v[t][None].copy() for k, v in episodes[0].items()}
        if t == 1:
            obs["wrench"][..., 2] -= 3.0
        action = policy.act(obs)
    assert 1 < execute and not np.allclose(action[0], batched[1][0], atol=1e-6)
    if method == "kinedex":                       # the loop backs off along the tool axis by g·3 N / K
        gain, stiffness = (policy.model.force_control[k] for k in ("force_gain", "stiffness"))
        axis = tool_axis(episodes[0]["state"][1][None])[0]
        np.testing.assert_allclose(action[0, :3] - batched[1][0, :3], -gain * 3.0 / stiffness * axis, atol=1e-6)


def test_rdp_tactile_feedback_fits_a_pca_basis(demos, tmp_path):
    store, _ = demos
    cfg = policy_preset(train_policy={"steps": 2, "val_every": 2})
    cfg["baselines"]["rdp"]["feedback"] = "tactile"
    final, _ = train_policy(store, cfg, "rdp", tmp_path / "run", ["swiping"])
    assert np.isfinite(final["action_error"])
    pca = load_policy(tmp_path / "run").model.pca
    dims = cfg["baselines"]["rdp"]["pca_dims"]
    torch.testing.assert_close(pca.basis.T @ pca.basis, torch.eye(dims), atol=1e-4, rtol=0)
    scores = pca(torch.from_numpy(TrainingStore(store).file["frames/obs/tactile"][:500]))
    assert scores.shape == (500, dims) and pca.scale[0] >= pca.scale[-1] > 0
