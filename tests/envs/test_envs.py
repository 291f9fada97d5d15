"""`tfs_cli.envs`: every setting passes Gymnasium's checker, an env episode is the bench's trial
bit for bit, the vector env's rows are single envs, and `tfs bench --policy` records a user
policy as the built-in method it wraps."""

import json
import warnings
from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from tests.helpers import run
from tfs_cli.bench.expert import ExpertPolicy
from tfs_cli.bench.rollout import CameraPool, run_trials
from tfs_cli.bench.user import make_user_policy, user_policy
from tfs_cli.config import load_preset
from tfs_cli.envs import ENV_IDS, TfsEnv, TfsVectorEnv
from tfs_cli.sim.tasks.spec import load_task_spec
from tfs_cli.trials import read_records, without_wall_clock
from tfs_cli.workspace import TRIALS

BASE = 100000
TEST = {"preset": "test", "rgb": False}


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*Box observation space m.*infinity")    # physical fields are unbounded
        yield


@pytest.mark.parametrize("setting", list(ENV_IDS))
def test_every_env_passes_the_checker(setting):
    env = gym.make(ENV_IDS[setting], **TEST)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


def test_the_checker_with_rgb_and_rendering():
    env = gym.make(ENV_IDS["swiping"], preset="test", render_mode="rgb_array")
    check_env(env.unwrapped)
    observation, _ = env.reset(seed=BASE)
    assert observation["rgb"].shape == (96, 96, 3) and env.render().shape == (240, 320, 3)     # test preset's sizes
    env.close()


class Logged:
    """The expert of one bench row, keeping the observations it was given and the actions it returned."""

    privileged = True

    def __init__(self, needs_rgb: bool):
        self.needs_rgb, self.expert = needs_rgb, ExpertPolicy(30)
        self.observations, self.actions = [], []

    def reset(self, seeds, tasks):
        self.expert.reset(seeds, tasks)

    @property
    def done(self):
        return self.expert.done

    def act(self, observation):
        self.observations.append({k: v[0].copy() for k, v in observation.items()})
        actions = self.expert.act(observation)
        self.actions.append(actions[0].copy())
        return actions


@pytest.mark.parametrize(("setting", "rgb"), [("wiping_p", True), ("locking", False)])
def test_an_env_episode_is_the_bench_trial(setting, rgb, sim_cfg):
    """The expert's actions of a bench trial, replayed through the env: the same observations, scores
    and stages frame by frame, and the same end (success, perturbation and recovery times)."""
    policy, found = Logged(rgb), []
    cameras = CameraPool(sim_cfg["camera"]["width"], sim_cfg["camera"]["height"]) if rgb else None
    run_trials(policy, load_task_spec(setting), sim_cfg, [(0, BASE)], found.append, cameras, keep_frames=True)
    (trial,) = found
    progress, stages = trial.episode.arrays["privileged/progress"], trial.episode.arrays["privileged/stage"]
    assert trial.result.success and len(policy.actions) == trial.frames
    env = TfsEnv(setting, preset="test", rgb=rgb)
    observation, _ = env.reset(seed=BASE)
    total = 0.0
    for k, action in enumerate(policy.actions):
        assert observation.keys() == policy.observations[k].keys()
        for key, value in policy.observations[k].items():
            assert observation[key].dtype == value.dtype and np.array_equal(observation[key], value), (k, key)
        observation, reward, terminated, truncated, info = env.step(action)
        total += reward
        assert (info["score"], info["stage"]) == (progress[k], stages[k]), k
        assert terminated == (k == trial.frames - 1) and not truncated
    assert info["success"] and info["failure"] == "" and total == pytest.approx(trial.result.score)
    times = trial.result.perturbation_time, trial.result.recovery_time
    assert (info.get("perturbation_time"), info.get("recovery_time")) == times
    assert (times[0] is not None) == setting.endswith("_p")
    env.close()


def _actions(steps: int, rows: int) -> np.ndarray:
    """Small fixed actions (steps, rows, 7): a drift and a turn, the gripper held closed."""
    rng = np.random.default_rng(0)
    actions = np.zeros((steps, rows, 7), np.float32)
    actions[..., :6] = rng.normal(0, [4e-3] * 3 + [2e-2] * 3, (steps, rows, 6))
    return actions


def _run_vector(envs, actions):
    observation, _ = envs.reset(seed=BASE)
    out = [observation]
    for batch in actions:
        observation, reward, terminated, truncated, _ = envs.step(batch)
        out.append((observation, reward, terminated, truncated))
    envs.close()
    return out


def _equal(a, b) -> bool:
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    if isinstance(a, tuple | list):
        return all(_equal(x, y) for x, y in zip(a, b, strict=True))
    return np.array_equal(a, b)


def test_a_vector_batch_is_single_envs_and_sync_async_agree():
    actions = _actions(12, 2)
    batch = _run_vector(gym.make_vec(ENV_IDS["swiping"], num_envs=2, **TEST), actions)
    assert isinstance(gym.make_vec(ENV_IDS["swiping"], num_envs=1, **TEST), TfsVectorEnv)
    for row in range(2):
        env = TfsEnv("swiping", **TEST)
        observation, _ = env.reset(seed=BASE + row)
        assert _equal(observation, {k: v[row] for k, v in batch[0].items()})
        for step, action in enumerate(actions[:, row]):
            observation, reward, terminated, truncated, _ = env.step(action)
            stacked, rewards, terminations, truncations = batch[step + 1]
            assert _equal(observation, {k: v[row] for k, v in stacked.items()})
            assert (reward, terminated, truncated) == (rewards[row], terminations[row], truncations[row])
        env.close()
    for mode in ("sync", "async"):
        assert _equal(_run_vector(gym.make_vec(ENV_IDS["swiping"], num_envs=2, vectorization_mode=mode, **TEST),
                                  actions), batch), mode


def test_a_failed_row_ends_without_raising_and_stays_until_reset():
    envs = TfsVectorEnv("wiping", num_envs=2, **TEST)
    first, _ = envs.reset(seed=BASE)
    actions = np.zeros((2, 7), np.float32)
    actions[1, 0] = np.nan
    observation, _, terminated, truncated, info = envs.step(actions)
    assert list(terminated) == [False, True] and not truncated.any()
    assert info["failure"][1].startswith("non-finite action") and info["failure"][0] == ""
    again, reward, terminated, _, _ = envs.step(np.zeros((2, 7), np.float32))
    assert reward[1] == 0.0 and terminated[1] and all(np.array_equal(again[k][1], observation[k][1]) for k in again)
    restarted, _ = envs.reset(seed=BASE, options={"reset_mask": np.array([False, True])})
    assert all(np.array_equal(restarted[k][1], first[k][1]) for k in first)
    envs.close()


def test_bench_policy_records_equal_the_builtin_method(tmp_path, capsys):
    args = ["bench", "--tasks", "locking", "--trials", "1", "--preset", "test", "--workers", "1"]
    assert run(capsys, *args, "--methods", "expert", "--out", str(tmp_path / "builtin"))[0] == 0
    assert run(capsys, *args, "--policy", "tests.user_policy:scripted", "--out", str(tmp_path / "user"))[0] == 0
    (builtin,), (user,) = (read_records(tmp_path / name / TRIALS)[0] for name in ("builtin", "user"))
    assert user.method == "scripted" and without_wall_clock(user) == replace(without_wall_clock(builtin), method="scripted")
    plan = json.loads((tmp_path / "user/bench.json").read_text())
    assert plan["policies"] == {"scripted": "tests.user_policy:scripted"}
    code, out, _ = run(capsys, "report", str(tmp_path / "builtin"), str(tmp_path / "user"))
    assert code == 0 and out.index("| Ours |") < out.index("| scripted |") < out.index("| *Expert")
    code, _, err = run(capsys, *args, "--policy", "tests/user_policy.py:scripted", "--out", str(tmp_path / "user"),
                       "--resume")
    assert code == 2 and "benched tests.user_policy:scripted as scripted" in err


def test_a_policy_from_a_file(tmp_path, monkeypatch):
    policy = user_policy("tests/user_policy.py:scripted", "from_file")
    monkeypatch.chdir(tmp_path)                       # workers may start elsewhere: the path is absolute
    made = make_user_policy(policy, "wiping", load_preset("test"))
    assert type(made).__name__ == "ExpertPolicy" and made.frame_hz == 30


@pytest.mark.parametrize(("policy", "needle"), [
    ("tests.user_policy", "give module.path:factory"),
    ("tests.no_such_module:make", "No module named 'tests.no_such_module'"),
    ("tests.user_policy:missing", "has no attribute 'missing'"),
    ("tests/no_such_file.py:make", "does not exist"),
    ("tests.user_policy:broken", "the factory raised on locking: ValueError: no weights for locking"),
    ("tests.user_policy:actless", "without reset or act"),
    ("tests.user_policy:scripted --name expert", "a built-in method has that name"),
])
def test_bad_policy_inputs_are_one_line(tmp_path, capsys, policy, needle):
    target, *name = policy.split()
    code, _, err = run(capsys, "bench", "--policy", target, *name, "--tasks", "locking", "--preset", "test",
                       "--out", str(tmp_path / "r"))
    assert code == 2 and needle in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "r").exists()
