"""The reference methods zero, mean and replay: their actions, their run folders from the training
store, `tfs bench` without a run folder for zero, the one-line error for a missing one, and the
reference rows of `tfs report`."""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest
import yaml

from tests.helpers import run, start_episode
from tfs_cli.bench.jobs import Context, run_job
from tfs_cli.bench.plan import Job
from tfs_cli.bench.rollout import run_trials
from tfs_cli.config import load_preset
from tfs_cli.data.store import TrainingStore, build_store
from tfs_cli.methods.reference.runtime import ReplayPolicy, ZeroPolicy, load_reference
from tfs_cli.sim.actions import command_from_action, tcp_pose
from tfs_cli.sim.tasks.spec import load_task_spec
from tfs_cli.trials import read_records
from tfs_cli.workspace import TRIALS

BASE = 100000


@pytest.fixture(scope="module")
def store(tmp_path_factory, sim_cfg):
    """Three swiping and two swiping_p demos without RGB; one episode held out for validation."""
    from tfs_cli.data.episode import write_episode
    from tfs_cli.data.manifest import Manifest
    from tfs_cli.sim.episode import Recorder

    root = tmp_path_factory.mktemp("references")
    folders = []
    for setting, seeds in (("swiping", range(3)), ("swiping_p", range(2))):
        folder = root / setting
        (folder / "episodes").mkdir(parents=True)
        Manifest(task=setting, setting="-", preset="test", rgb=False, base_seed=0, task_spec={}, sim={}).save(folder)
        recorder = Recorder(load_task_spec(setting), sim_cfg, rgb=False)
        for seed in seeds:
            write_episode(folder / "episodes" / f"episode_{seed:06d}.h5", recorder.record(seed))
        folders.append(folder)
    path = root / "store.h5"
    build_store(folders, path, valid_ratio=0.2)
    return path


def training_actions(path, tasks):
    """Each training episode of `tasks` as (seed, actions (T, 7)), in the store's order."""
    with h5py.File(path, "r") as f:
        table = {k: f[f"episodes/{k}"][()] for k in ("start", "length", "seed", "source", "split")}
        sources = [i for i, task in enumerate(json.loads(f.attrs["tasks"])) if task in tasks]
        action = f["frames/action"][()]
    return [(int(table["seed"][i]), action[table["start"][i]: table["start"][i] + table["length"][i]])
            for i in range(len(table["seed"])) if table["split"][i] == 0 and table["source"][i] in sources]


def test_zero_holds_the_tcp_and_the_grip(sim_cfg):
    _, cell, loop = start_episode(sim_cfg, "wiping", 0)
    state = loop.observe().state
    policy = ZeroPolicy()
    policy.reset([0])
    action = policy.act({"state": state[None]})
    assert action.shape == (1, 7) and action.dtype == np.float32 and not policy.needs_rgb
    pos, rot, width = command_from_action(action[0], state)
    measured_pos, measured_rot = tcp_pose(state)
    assert np.array_equal(pos, measured_pos) and np.allclose(rot, measured_rot, atol=1e-12)
    assert width == cell.data.ctrl[cell.gripper_act] == 0.0          # the grip every task starts under


def test_mean_and_replay_come_from_the_settings_training_episodes(store, tmp_path, capsys):
    assert TrainingStore(store).split("valid").size == 1
    out = {}
    for method in ("mean", "replay"):
        out[method] = tmp_path / method / "swiping_p"
        code, printed, err = run(capsys, "train", "policy", "--method", method, "--task", "swiping_p", "--data",
                                 str(store), "--out", str(out[method]))
        assert code == 0, err
        assert f"wrote {out[method]}: {method} of 4 training episode(s)" in " ".join(printed.split())
    demos = training_actions(store, ["swiping_p", "swiping"])
    assert len(demos) == 4                                       # nominal plus perturbation, without the held-out one
    config = yaml.safe_load((out["replay"] / "config.yaml").read_text())
    assert config["model"] == "replay" and config["meta"]["tasks"] == ["swiping_p", "swiping"]
    assert config["meta"]["seeds"] == [seed for seed, _ in demos] and config["meta"]["store"] == str(store)
    mean = load_reference("mean", out["mean"]).mean
    assert np.allclose(mean, np.concatenate([a for _, a in demos]).astype(np.float64).mean(0), atol=1e-7)
    nominal = tmp_path / "mean" / "swiping"
    assert run(capsys, "train", "policy", "--method", "mean", "--task", "swiping", "--data", str(store),
               "--out", str(nominal))[0] == 0
    only = np.concatenate([a for _, a in training_actions(store, ["swiping"])]).astype(np.float64).mean(0)
    assert np.allclose(load_reference("mean", nominal).mean, only, atol=1e-7)

    replay = load_reference("replay", out["replay"])
    seeds = [BASE, BASE + 1, 7]                                  # demo index = seed mod 4
    replay.reset(seeds)
    longest = max(len(a) for _, a in demos)
    played = np.stack([replay.act({"state": np.zeros((3, 17), np.float32)}) for _ in range(longest + 3)], 1)
    for row, seed in enumerate(seeds):
        actions = demos[seed % 4][1]
        assert np.array_equal(played[row, : len(actions)], actions)
        held = played[row, len(actions):]
        assert not held[:, :6].any() and np.all(held[:, 6] == actions[-1, 6])   # then holds, gripper as it was

    code, printed, _ = run(capsys, "train", "policy", "--method", "zero")
    assert code == 0 and printed.count("\n") == 1 and "zero needs no training" in printed


def test_replay_on_the_demos_own_seed_reproduces_it(store, sim_cfg):
    seed, actions = training_actions(store, ["swiping"])[0]
    with h5py.File(store, "r") as f:
        success = f["episodes/success"][list(f["episodes/seed"][()]).index(seed)]
    policy = ReplayPolicy(actions[None], np.array([len(actions)]))
    found = []
    run_trials(policy, load_task_spec("swiping"), sim_cfg, [(0, seed)], found.append)
    assert success and found[0].result.success and found[0].frames <= len(actions)   # open loop on its own draw


def test_zero_runs_without_a_run_folder_and_renders_nothing(tmp_path, monkeypatch):
    import tfs_cli.bench.rollout as rollout

    def no_camera(*_):
        raise AssertionError("a policy without RGB made the bench render")

    monkeypatch.setattr(rollout, "CameraPool", no_camera)
    spec = load_task_spec("swiping")
    spec["horizon_s"] = 0.5
    preset = load_preset("test")
    ctx = Context(specs={"swiping": spec}, sim_cfg=preset["sim"], runs=tmp_path / "none", out=tmp_path, device="cpu",
                  videos="none", checkpoints={"zero/swiping": None}, preset=preset)
    records = []
    run_job(ctx, Job("zero", "swiping", ((0, BASE), (1, BASE + 1))), lambda record, _: records.append(record))
    assert [r.failure for r in records] == ["timeout", "timeout"] and records[0].checkpoint is None


def test_bench_and_report_the_reference_rows(store, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = run(capsys, "bench", "--methods", "zero,replay", "--tasks", "swiping", "--runs", "runs",
                       "--out", "r")
    assert code == 2 and len(err.strip().splitlines()) == 1 and "1 checkpoint(s) missing" in err
    assert "`tfs train policy --method replay --task swiping --out runs/policy/replay/swiping`" in err

    assert run(capsys, "train", "policy", "--method", "replay", "--task", "swiping", "--data", str(store),
               "--out", "runs/policy/replay/swiping")[0] == 0
    code, out, err = run(capsys, "bench", "--methods", "zero,replay", "--tasks", "swiping", "--trials", "1",
                         "--runs", "runs", "--out", "r", "--preset", "test", "--workers", "1")
    assert code == 0, err
    records = {r.method: r for r in read_records(tmp_path / "r" / TRIALS)[0]}
    assert records["zero"].checkpoint is None and records["zero"].score < 0.5
    assert records["replay"].checkpoint.startswith("sha256:")

    lines = (tmp_path / "r" / TRIALS).read_text()
    extra = [{**json.loads(lines.splitlines()[0]), "method": m, "score": s, "success": s == 1.0}
             for m, s in (("dp", 0.1), ("tacforesight", 0.2), ("expert", 1.0), ("mean", 0.9))]
    (tmp_path / "r" / TRIALS).write_text(lines + "".join(json.dumps(r) + "\n" for r in extra))
    code, out, err = run(capsys, "report", "r", "--paired")
    assert code == 0, err
    table = [[cell.strip() for cell in line.strip("|").split(" | ")]
             for line in out.split("### Table I —", 1)[1].split("\n\n")[1].splitlines() if line.startswith("| ")]
    swiping = {row[0]: row[2] for row in table[1:]}
    assert [row[0] for row in table[-5:]] == ["Ours", "*Expert (scripted ceiling)*", "*Hold still (zero)*",
                                              "*Mean action (mean)*", "*Open-loop replay (replay)*"]
    assert swiping["Ours"].startswith("**20.0**") and swiping["*Mean action (mean)*"].startswith("90.0")
    assert not any("**" in row[2] for row in table[-4:])           # the reference rows are not ranked
    assert "Reference rows (not ranked)" in out
    assert "*Hold still (zero)*" in out.split("paired — Ours minus each method", 1)[1]
    for fmt, rule in (("latex", r"\midrule" + "\n" + r"\textit{Expert"), ("html", '<tr class="rule"><td><i>Expert')):
        code, text, err = run(capsys, "report", "r", "--format", fmt)
        assert code == 0 and rule in text and "Hold still" in text, err
    assert text.count('class="rule"') == 2     # one rule above expert and references, in Table I and its perturbation table
    code, text, _ = run(capsys, "report", "r", "--format", "csv")
    assert code == 0 and "table1,zero,swiping," in text and "table1,replay,swiping," in text


def test_table_three_shows_the_reference_rows_unranked(tmp_path, capsys):
    from tests.report.test_report import record, write_results

    records = [record(m, s, k, score) for m, score in (("parallel_fusion", 0.3), ("tacforesight", 0.5), ("zero", 0.9))
               for s in ("wiping", "wiping_p") for k in range(2)]
    code, out, err = run(capsys, "report", str(write_results(tmp_path / "r", records)), "--format", "markdown")
    assert code == 0, err
    rows = [line for line in out.split("### Table III", 1)[1].split("\n\n")[1].splitlines() if line.startswith("| ")]
    assert rows[-2].startswith("| Ours | **50.0**") and rows[-1].startswith("| *Hold still (zero)* | 90.0")
    assert "**" not in rows[-1]
