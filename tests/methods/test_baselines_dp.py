"""The DP-family baselines: FoAR's contact labels, gate and reactive rule; what DP and DP+T+F
condition on; each overfits five demos; the trained runs load and act batch-exactly."""

import json

import numpy as np
import pytest
import torch
import yaml

import tfs_cli.methods.dp  # noqa: F401  (registers dp)
import tfs_cli.methods.dp_tf  # noqa: F401  (registers dp_tf)
from tests.helpers import policy_preset
from tfs_cli.data.store import TrainingStore
from tfs_cli.methods.dp.model import DiffusionPolicy
from tfs_cli.methods.dp_tf.model import TactileForceDP
from tfs_cli.methods.foar.model import ContactGate, FoAR
from tfs_cli.methods.foar.runtime import FoarRuntime, motion_direction, reactive_shift
from tfs_cli.methods.load import load_policy
from tfs_cli.train.policy import episode_stats, train_policy
from tfs_cli.train.sampler import PolicySampler

torch.set_num_threads(1)
METHODS = ("dp", "dp_tf", "foar")
# DDPM's epsilon objective fits far slower than TacForeSight's flow matching (with the same network, flow
# reaches the 80% drop in 250 steps): the overfit runs take the cpu preset's U-Net widths, 20 DDIM steps (dp_tf
# a 4-channel tactile CNN, for time) and, per method, the (steps, batch) that pass with some margin for the least time.
OVERFIT = {"dp": (800, 16), "dp_tf": (700, 16), "foar": (800, 24)}


@pytest.fixture(scope="module")
def stats(demos):
    store = TrainingStore(demos[0])
    yield episode_stats(store, np.arange(5), policy_preset()["policy"])
    store.close()


def foar_model(stats, **foar) -> FoAR:
    cfg = policy_preset()
    cfg["baselines"]["foar"].update(foar)
    return FoAR(cfg["policy"], cfg["baselines"]["dp"], cfg["baselines"]["foar"], stats, cfg["wm"]["horizon"]).eval()


def quiet_window(frames: int, rows: int) -> torch.Tensor:
    """(rows, 4·frames, 6) free-space wrench: sensor noise only."""
    generator = torch.Generator().manual_seed(0)
    return torch.randn(rows, 4 * frames, 6, generator=generator) * torch.tensor([0.03] * 3 + [0.002] * 3)


def test_foar_labels_mark_contact_ahead_by_the_thresholds(stats):
    model = foar_model(stats)
    frames = model.spec.future_wrench
    window = quiet_window(frames, 5)
    window[1, 4 * frames - 2, 2] = -1.5            # a 1.5 N spike late in the window
    window[2, 5, 0] = 0.9                          # under the 1 N force threshold
    window[3, 9, 4] = 0.3                          # a 0.3 N·m torque spike
    window[4, 9, 4] = 0.15                         # under the 0.2 N·m torque threshold
    assert model.labels({"future_wrench": window}).tolist() == [0.0, 1.0, 0.0, 1.0, 0.0]
    strict = foar_model(stats, force_threshold=2.0, torque_threshold=0.1)
    assert strict.labels({"future_wrench": window}).tolist() == [0.0, 0.0, 0.0, 1.0, 1.0]


def test_foar_labels_read_the_samples_after_the_observation(demos, stats):
    model = foar_model(stats)
    store = TrainingStore(demos[0])
    sampler = PolicySampler(store, np.arange(1), model.spec, seed=0)
    flat = store.episode("obs/wrench", 0).reshape(-1, 6)                   # 120 Hz, sample 4t taken with frame t
    store.close()
    contact = (np.linalg.norm(flat[:, :3], axis=1) > 1.0) | (np.linalg.norm(flat[:, 3:], axis=1) > 0.2)
    frames, last = model.spec.future_wrench, len(flat) // 4 - 1
    rows = np.arange(last)
    expected = [contact[4 * t + 1: min(4 * (t + frames), 4 * last) + 1].any() for t in rows]   # frames t+1 … t+F
    labels = model.labels(sampler.rows_batch(rows)).numpy()
    assert 0 < labels.mean() < 1
    np.testing.assert_array_equal(labels, np.array(expected, np.float32))


def test_contact_gate_passes_the_force_feature_or_the_neutral_embedding(stats, demos):
    torch.manual_seed(0)
    gate = ContactGate(8)
    h_f = torch.randn(3, 8)
    assert torch.allclose(gate(h_f, torch.ones(3)), h_f)
    assert torch.allclose(gate(h_f, torch.zeros(3)), gate.neutral.expand(3, -1))
    model = foar_model(stats)
    store = TrainingStore(demos[0])
    batch = PolicySampler(store, np.arange(5), model.spec, seed=0).batch(0, 16)
    store.close()
    with torch.no_grad():
        phi = model.contact(batch)
        assert phi.shape == (16,) and ((phi >= 0) & (phi <= 1)).all()
        h_f = model.wrench_mlp(model.normalizer.wrench(batch["wrench"]).flatten(1))
        for bias, expected in ((50.0, h_f), (-50.0, model.gate.neutral.expand(16, -1))):
            model.predictor[-1].bias.fill_(bias)
            assert torch.allclose(model.features(batch)[-1], expected, atol=1e-5)


def test_reactive_shift_fires_only_on_predicted_but_unfelt_contact():
    chunk = np.zeros((4, 8, 7), np.float32)
    chunk[:3, :, :3] = [0.006, 0.0, -0.008]                # moving along (0.6, 0, −0.8)
    direction = motion_direction(chunk)
    np.testing.assert_allclose(direction[:3], [[0.6, 0.0, -0.8]] * 3, atol=1e-6)
    assert not direction[3].any()                          # a still chunk has no direction
    action = chunk[:, 0]
    phi = np.array([0.9, 0.9, 0.3, 0.9])
    felt = np.array([False, True, False, False])
    shifted, fired = reactive_shift(action, phi, felt, direction, 0.003)
    assert fired.tolist() == [True, False, False, False]
    np.testing.assert_allclose(shifted[0, :3] - action[0, :3], [0.0018, 0.0, -0.0024], atol=1e-7)
    np.testing.assert_array_equal(shifted[1:], action[1:])
    np.testing.assert_array_equal(shifted[0, 3:], action[0, 3:])


def test_dp_tf_condition_reads_tactile_and_wrench_and_dp_does_not(demos, stats):
    cfg = policy_preset()
    torch.manual_seed(0)
    dp = DiffusionPolicy(cfg["policy"], cfg["baselines"]["dp"], stats).eval()
    tf = TactileForceDP(cfg["policy"], cfg["baselines"]["dp"], stats, cfg["wm"]["horizon"]).eval()
    assert (dp.spec.tactile, dp.spec.wrench) == (0, 0) and (tf.spec.tactile, tf.spec.wrench) == (1, cfg["wm"]["horizon"])
    store = TrainingStore(demos[0])
    batch = PolicySampler(store, np.arange(5), tf.spec, seed=0).batch(0, 4)
    store.close()
    touched = {**batch, "tactile": batch["tactile"] + 0.3}
    pushed = {**batch, "wrench": batch["wrench"] + torch.tensor([0.0, 0.0, -3.0, 0.0, 0.0, 0.0])}
    with torch.no_grad():
        for changed in (touched, pushed):
            assert torch.equal(dp.condition(batch), dp.condition(changed))
            assert not torch.allclose(tf.condition(batch), tf.condition(changed), atol=1e-4)


def test_frozen_vision_features_replace_the_encoder(stats):
    cfg = policy_preset()
    model = DiffusionPolicy(cfg["policy"], cfg["baselines"]["dp"], stats, vision_key="features/vision/x",
                            vision_dim=12)
    frames = cfg["policy"]["obs_steps"]
    assert model.vision is None and model.spec.rgb == 0 and model.spec.vision_frames == frames
    batch = {"vision": torch.randn(3, frames, 12), "state": torch.randn(3, cfg["policy"]["state_history"], 17)}
    assert model.condition(batch).shape == (3, cfg["policy"]["cond_dim"])


@pytest.mark.slow
@pytest.mark.parametrize("method", METHODS)
def test_baseline_overfits_five_demos(demos, tmp_path, method):
    steps, batch = OVERFIT[method]
    cfg = policy_preset(train_policy={"steps": steps, "val_every": steps, "batch": batch})
    cfg["policy"]["unet"]["down_dims"] = [64, 128]
    cfg["baselines"]["dp"].update(inference_steps=20, tactile_channels=4)
    final, _ = train_policy(demos[0], cfg, method, tmp_path / "run", ["swiping"], device="cpu")
    records = [json.loads(line) for line in (tmp_path / "run" / "metrics.jsonl").read_text().splitlines()]
    first = records[0]["val_action_error"]
    assert final["action_error"] <= 0.2 * first, (first, final)


@pytest.fixture(scope="module")
def trained(demos, tmp_path_factory):
    """method → a 3-step run folder of each baseline."""
    root = tmp_path_factory.mktemp("baselines")
    cfg = policy_preset(train_policy={"steps": 3, "val_every": 3})
    for method in METHODS:
        train_policy(demos[0], cfg, method, root / method, ["swiping"], device="cpu")
    return {method: root / method for method in METHODS}


def demo_frames(store_path, episodes: int) -> list[dict[str, np.ndarray]]:
    store = TrainingStore(store_path)
    frames = [{k: store.episode(f"obs/{k}", e) for k in ("rgb", "tactile", "wrench", "state")}
              for e in range(episodes)]
    store.close()
    for episode in frames:
        episode["wrench"] = episode["wrench"].reshape(-1, 4, 6)
    return frames


@pytest.mark.parametrize("method", METHODS)
def test_loaded_baseline_acts_and_batching_is_exact(demos, trained, method):
    policy = load_policy(trained[method])
    assert policy.needs_rgb and isinstance(policy, FoarRuntime) == (method == "foar")
    episodes, steps = demo_frames(demos[0], 2), 10
    policy.reset(seeds=[3, 4])
    batched = [policy.act({k: np.stack([ep[k][t] for ep in episodes]) for k in episodes[0]}) for t in range(steps)]
    assert batched[0].shape == (2, 7) and batched[0].dtype == np.float32
    for row, seed in enumerate((3, 4)):
        policy.reset(seeds=[seed])
        alone = [policy.act({k: v[t][None] for k, v in episodes[row].items()}) for t in range(steps)]
        np.testing.assert_allclose(np.concatenate(alone), np.stack(batched)[:, row], atol=1e-5)


def foar_rollout(policy, observation: dict, shift: float, steps: int = 6):
    """(actions (steps, 7), chunk directions (steps, 3), rule fired (steps,)) of one environment."""
    policy.model.shift = shift
    policy.reset(seeds=[0])
    actions, directions, fired = [], [], []
    for _ in range(steps):
        actions.append(policy.act(observation)[0])
        directions.append(policy.direction[0].copy())
        fired.append(bool(policy.last_shift[0]))
        assert policy.last_contact.shape == (1,) and policy.last_contact[0] > 0.99
    return np.stack(actions), np.stack(directions), np.array(fired)


def test_foar_runtime_shifts_predicted_contact_only_while_none_is_felt(demos, trained):
    policy = load_policy(trained["foar"])
    with torch.no_grad():
        policy.model.predictor[-1].bias.fill_(50.0)            # φ ≈ 1: contact always predicted
    episode = demo_frames(demos[0], 1)[0]
    quiet = {k: v[0][None] for k, v in episode.items()}
    quiet["wrench"] = np.zeros((1, 4, 6), np.float32)
    pressed = {**quiet, "wrench": np.tile(np.float32([0, 0, -5.0, 0, 0, 0]), (1, 4, 1))}
    plain, directions, fired = foar_rollout(policy, quiet, 0.0)
    shifted, same_directions, fired = foar_rollout(policy, quiet, 0.003)
    np.testing.assert_array_equal(directions, same_directions)
    np.testing.assert_allclose(np.linalg.norm(directions, axis=1), 1.0, atol=1e-6)
    assert fired.all()
    np.testing.assert_allclose(shifted[:, :3] - plain[:, :3], 0.003 * directions, atol=1e-6)
    np.testing.assert_array_equal(shifted[:, 3:], plain[:, 3:])
    felt_plain, _, _ = foar_rollout(policy, pressed, 0.0)
    felt_shifted, _, fired = foar_rollout(policy, pressed, 0.003)
    assert not fired.any()
    np.testing.assert_array_equal(felt_shifted, felt_plain)


def test_the_privileged_row_reads_the_true_object_poses(demos, tmp_path, sim_cfg):
    """Its cached features are the episodes' object poses; its condition follows them relative to the TCP;
    trained, it loads as a runtime that takes the tasks, renders nothing and runs a bench trial."""
    import shutil

    import h5py

    from tfs_cli.bench.rollout import run_trials
    from tfs_cli.data.episode import read_episode
    from tfs_cli.sim.tasks.spec import load_task_spec
    from tfs_cli.train.features import POSES_KEY

    store = tmp_path / "store.h5"
    shutil.copy(demos[0], store)                       # the session's store stays without the features
    cfg = policy_preset(train_policy={"steps": 20, "batch": 8, "val_every": 20})
    train_policy(store, cfg, "privileged", tmp_path / "run", tasks=["swiping"])
    with h5py.File(store, "r") as f:
        poses, start, length = f[POSES_KEY][:], int(f["episodes/start"][2]), int(f["episodes/length"][2])
        seed = int(f["episodes/seed"][2])
    folder = json.loads(TrainingStore(store).file.attrs["sources"])[0]
    truth = read_episode(f"{folder}/episodes/episode_{seed:06d}.h5").arrays["privileged/object_poses"]
    np.testing.assert_array_equal(poses[start: start + length, :14], truth.reshape(length, 14))
    assert not poses[:, 14:].any()                                     # swiping has two objects of three slots

    policy = load_policy(tmp_path / "run")
    model = policy.model
    batch = PolicySampler(TrainingStore(store), np.arange(5), model.spec, seed=0).batch(0, 4)
    moved, followed = dict(batch), dict(batch)
    moved["vision"] = batch["vision"].clone()
    moved["vision"][..., 0] += 0.05                                    # the reader 5 cm along x
    followed["vision"] = moved["vision"]
    followed["state"] = batch["state"].clone()
    followed["state"][..., 0] += 0.05                                  # and the TCP with it
    with torch.no_grad():
        assert not torch.allclose(model.image_features(batch), model.image_features(moved))
        features = model.image_features(followed)[..., :3]
        assert torch.allclose(features, model.image_features(batch)[..., :3], atol=1e-5)   # relative to the TCP
    assert policy.privileged and not policy.needs_rgb
    assert (model.spec.rgb, model.spec.tactile, model.spec.wrench) == (0, 1, cfg["wm"]["horizon"])   # feels as DP+T+F
    spec = load_task_spec("swiping")
    spec["horizon_s"] = 0.5
    found = []
    run_trials(policy, spec, sim_cfg, [(0, 100000), (1, 100001)], found.append)
    assert len(found) == 2 and all(o.result.failure == "timeout" and o.frames == 15 for o in found)


def test_resume_on_a_fresh_run_still_fits_the_data_dependent_buffers(demos, tmp_path):
    """`--resume` with nothing to resume trains from the start, fitting what `fit_data` fits (here the
    privileged row's pose statistics); it once skipped the fit and left them at 0 and 1."""
    import shutil

    store = tmp_path / "store.h5"
    shutil.copy(demos[0], store)
    cfg = policy_preset(train_policy={"steps": 4, "batch": 8, "val_every": 4})
    _, model = train_policy(store, cfg, "privileged", tmp_path / "run", tasks=["swiping"], resume=True)
    assert model.pose_std[:3].lt(0.5).all() and model.pose_mean[:3].abs().gt(1e-4).all()   # metres, fitted


def test_the_privileged_poses_say_where_wiping_s_strip_is(sim_cfg):
    """Wiping's goal is no body: its privileged poses add the marked strip's middle, `path.offset` along the
    vase's axis, so two vases at one place with their strips apart differ there; other tasks' are their objects'."""
    from tests.helpers import start_episode

    task, _, _ = start_episode(sim_cfg, "wiping", 3)
    poses = task.privileged_poses()
    assert poses.shape == (3, 7) and np.allclose(poses[:2], task.object_poses())
    np.testing.assert_allclose(poses[2, :3], poses[0, :3] + [task.params["path"]["offset"], 0, 0], atol=1e-9)
    swiping, _, _ = start_episode(sim_cfg, "swiping", 3)
    np.testing.assert_array_equal(swiping.privileged_poses(), swiping.object_poses())


def test_min_epochs_raises_the_steps_to_that_many_passes_over_the_training_frames(demos, tmp_path):
    store = TrainingStore(demos[0])
    frames = int(store.episodes["length"][store.task_episodes(["swiping"], "train")].sum())
    store.close()
    batch = 16
    cfg = policy_preset(train_policy={"steps": 2, "val_every": 1000, "batch": batch, "min_epochs": 0.05})
    expected = -(-0.05 * frames // batch)                 # ceil: the passes the floor asks for, above steps = 2
    assert expected > 2
    train_policy(demos[0], cfg, "dp", tmp_path / "run", ["swiping"], device="cpu")
    config = yaml.safe_load((tmp_path / "run" / "config.yaml").read_text())
    logged = [json.loads(line)["step"] for line in (tmp_path / "run" / "metrics.jsonl").read_text().splitlines()]
    assert config["preset"]["train_policy"]["steps"] == logged[-1] == expected
    assert config["meta"]["episodes"]["train_frames"] == frames


@pytest.mark.slow
def test_the_pose_probe_teaches_the_camera_where_the_reader_is(demos, tmp_path):
    """With policy.vision.pose_weight the camera encoder's features come to predict the reader's position relative
    to the TCP on validation frames (far better than at step 1) and the probe's loss falls; the probe is saved and
    loaded with the run but the runtime reads no labels; a policy without a camera to train trains without it; with
    policy.vision.pose_settings only the settings it names train with it (the run records the weight it used)."""
    import shutil

    from tfs_cli.errors import TfsError

    store = tmp_path / "store.h5"
    shutil.copy(demos[0], store)
    probe = {"pose_weight": 1.0}

    def run(steps: int, name: str, method: str = "dp") -> tuple[dict, list[dict]]:
        cfg = policy_preset(train_policy={"steps": steps, "batch": 16, "val_every": steps})
        cfg["policy"]["vision"].update(probe)
        metrics, _ = train_policy(store, cfg, method, tmp_path / name, tasks=["swiping"])
        logged = [json.loads(line) for line in (tmp_path / name / "metrics.jsonl").read_text().splitlines()]
        return metrics, [row for row in logged if "pose" in row]

    first, _ = run(1, "step1")
    trained, logged = run(300, "trained")
    assert trained["pose_mm"] < 0.5 * first["pose_mm"]
    assert np.mean([r["pose"] for r in logged[-10:]]) < 0.5 * np.mean([r["pose"] for r in logged[:10]])
    policy = load_policy(tmp_path / "trained")
    assert policy.model.pose_probe is not None and policy.model.spec.poses
    assert (tmp_path / "trained/poses.h5").exists()            # the labels live in the run folder ...
    assert "features/privileged" not in TrainingStore(store).file    # ... so side-by-side trainings never write the store
    assert "pose_targets" not in policy.model.spec.frame_streams()
    run(1, "privileged", "privileged")                       # no camera to teach: it trains without the probe
    assert load_policy(tmp_path / "privileged").model.pose_probe is None
    probe["pose_settings"] = ["locking"]                   # the probe only where the preset names the setting
    run(1, "elsewhere")
    assert load_policy(tmp_path / "elsewhere").model.pose_probe is None
    assert yaml.safe_load((tmp_path / "elsewhere/config.yaml").read_text())["preset"]["policy"]["vision"]["pose_weight"] == 0
    probe["pose_settings"] = ["swipe"]
    with pytest.raises(TfsError, match="names no setting swipe"):
        run(1, "misspelt")


@pytest.mark.parametrize("method", ["tacforesight", "parallel_fusion", "dp", "dp_tf", "foar", "kinedex", "rdp"])
def test_every_camera_method_takes_the_pose_probe(method):
    """The probe attaches to whichever camera encoder a method trains (its own, an observation encoder's), its
    loss reaches that encoder's weights, and the method's own loss is the same with the probe as without."""
    from tfs_cli.train.throughput import policy_run

    cfg = policy_preset()
    torch.manual_seed(0)
    plain = policy_run(cfg, method)
    cfg["policy"]["vision"]["pose_weight"] = 0.5
    torch.manual_seed(0)
    probed = policy_run(cfg, method)
    assert probed.model.pose_probe is not None and plain.model.pose_probe is None
    torch.manual_seed(1)                                             # the same random crops in both
    loss, logs = probed.loss()
    loss.backward()
    encoder = probed.model.camera_encoder()
    assert all(p.grad is not None and p.grad.abs().sum() > 0 for p in probed.model.pose_probe.parameters())
    assert next(encoder.parameters()).grad.abs().sum() > 0
    torch.manual_seed(1)
    base, _ = plain.loss()
    assert logs["loss"] == pytest.approx(base.item() + 0.5 * logs["pose"], rel=1e-5)
