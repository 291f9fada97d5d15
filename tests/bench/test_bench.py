"""`tfs bench`: expert scores equal collect's, rows evolve alone as in a batch, 1 and 2 workers and
a resumed run give the same records, failures stay in their trial, checkpoints and Ray."""

import json
import os
import shutil
import sys

import h5py
import numpy as np
import pytest

from tests.helpers import run
from tfs_cli.bench.expert import ExpertPolicy
from tfs_cli.bench.plan import BenchPlan, pending_jobs
from tfs_cli.bench.rollout import CameraPool, run_trials
from tfs_cli.bench.run import run_bench
from tfs_cli.config import load_preset
from tfs_cli.errors import TfsError
from tfs_cli.sim.episode import Recorder
from tfs_cli.sim.tasks.spec import load_task_spec
from tfs_cli.trials import TrialRecord, read_plan, read_records, without_wall_clock
from tfs_cli.workspace import TRIALS

BASE = 100000


class StatePolicy:
    """A protocol-following test policy: a small pull toward a point plus noise from a Generator
    per row, nudged by the image when it reads RGB. `bad` = (seed, step, how) makes that row's
    call raise, return NaN, or kill the process."""

    def __init__(self, needs_rgb: bool = False, bad: tuple[int, int, str] | None = None):
        self.needs_rgb, self.bad = needs_rgb, bad
        self.last_latency = (0.0, False)

    def reset(self, seeds):
        self.seeds, self.steps = list(seeds), 0
        self.rngs = [np.random.default_rng(s) for s in seeds]

    def act(self, observation):
        actions = np.zeros((len(self.seeds), 7), np.float32)
        for b, (seed, rng) in enumerate(zip(self.seeds, self.rngs, strict=True)):
            actions[b, :3] = 0.05 * (np.array([0.45, 0.0, 0.3]) - observation["state"][b, :3]) + rng.normal(0, 2e-3, 3)
            if self.needs_rgb:
                actions[b, 2] += 1e-3 * (observation["rgb"][b].mean() / 255 - 0.5)
            if self.bad and self.bad[:2] == (seed, self.steps):
                if self.bad[2] == "raise":
                    raise RuntimeError(f"row with seed {seed} broke")
                if self.bad[2] == "exit":
                    os._exit(3)
                actions[b, 0] = np.nan
        self.last_latency = (0.0, self.steps % 8 == 0)
        self.steps += 1
        return actions


class BatchSensitivePolicy(StatePolicy):
    """StatePolicy whose actions shift with the batch size, as float kernels do (here by 2 mm a row)."""

    def act(self, observation):
        actions = super().act(observation)
        actions[:, 0] += 2e-3 * len(actions)
        return actions


def load_test_policy(method, folder, device, frame_hz):
    """The plan's loader: methods name test policies."""
    if method == "expert":
        return ExpertPolicy(frame_hz)
    return {"dp": StatePolicy(), "kinedex": StatePolicy(needs_rgb=True),
            "rdp": StatePolicy(bad=(BASE + 1, 5, "exit")), "foar": BatchSensitivePolicy()}[method]


def short(name: str, seconds: float = 1.5) -> dict:
    spec = load_task_spec(name)
    spec["horizon_s"] = seconds
    return spec


def make_plan(tmp_path, out, cells, specs, **kw) -> BenchPlan:
    runs = tmp_path / "runs"
    for method, setting in cells:
        folder = runs / "policy" / method / setting
        if not folder.exists():
            folder.mkdir(parents=True)
            (folder / "model.safetensors").write_bytes(f"{method}/{setting}".encode())
    options = {"trials": 3, "batch": 2, "workers": 1, "loader": load_test_policy} | kw
    return BenchPlan(cells=cells, specs=specs, preset_name="test", preset=load_preset("test"), out=tmp_path / out,
                     runs=runs, **options)


def by_trial(records):
    return sorted((without_wall_clock(r) for r in records), key=lambda r: (r.method, r.setting, r.trial))


def outcomes(policy, spec, sim_cfg, trials, **kw):
    found = []
    run_trials(policy, spec, sim_cfg, trials, found.append, **kw)
    return {o.result.trial: o for o in found}


def test_expert_through_bench_scores_as_collect(sim_cfg):
    spec = load_task_spec("locking")
    trials = [(0, BASE), (1, BASE + 1)]
    bench = outcomes(ExpertPolicy(30), spec, sim_cfg, trials)
    for k, seed in trials:
        episode = Recorder(spec, sim_cfg, rgb=False).record(seed)
        progress = episode.arrays["privileged/progress"]
        assert bench[k].result.score == episode.attrs["score"] and bench[k].result.success == episode.attrs["success"]
        assert bench[k].frames == int(np.argmax(progress >= 1.0)) + 1         # the frame collect reached success
        assert bench[k].result.failure == "" and bench[k].result.stage == 2


def test_a_row_in_a_batch_evolves_as_alone(sim_cfg):
    """With RGB, and one row ending early (a NaN action) while the others go on."""
    spec, cameras = short("wiping", 1.0), CameraPool(sim_cfg["camera"]["width"], sim_cfg["camera"]["height"])
    trials = [(0, BASE), (1, BASE + 1), (2, BASE + 2)]
    policy = StatePolicy(needs_rgb=True, bad=(BASE + 1, 10, "nan"))
    batch = outcomes(policy, spec, sim_cfg, trials, cameras=cameras, keep_frames=True)
    assert batch[1].result.failure.startswith("non-finite action") and batch[1].frames == 10
    assert batch[0].result.failure == batch[2].result.failure == "timeout" and batch[0].frames == 30
    for trial in trials:
        alone = outcomes(policy, spec, sim_cfg, [trial], cameras=cameras, keep_frames=True)[trial[0]]
        together = batch[trial[0]]
        assert (alone.result, alone.frames) == (together.result, together.frames)
        for key in ("obs/state", "obs/rgb", "obs/tactile", "obs/wrench"):
            assert np.array_equal(alone.episode.arrays[key], together.episode.arrays[key]), key
    assert batch[0].replans and len(batch[0].latencies) == 30


def test_a_policy_exception_fails_only_its_trial(sim_cfg):
    spec, trials = short("swiping", 1.0), [(0, BASE), (1, BASE + 1), (2, BASE + 2)]
    found = outcomes(StatePolicy(bad=(BASE + 1, 5, "raise")), spec, sim_cfg, trials)
    clean = outcomes(StatePolicy(), spec, sim_cfg, trials)
    assert found[1].result.failure == "policy error: RuntimeError: row with seed 100001 broke" and found[1].frames == 5
    for k in (0, 2):
        assert (found[k].result, found[k].frames) == (clean[k].result, clean[k].frames)
        assert found[k].result.failure == "timeout"


def test_one_or_two_workers_and_a_resume_give_the_same_records(tmp_path):
    cells = [("dp", "wiping"), ("kinedex", "wiping"), ("dp", "swiping")]
    specs = {"wiping": short("wiping", 1.0), "swiping": short("swiping", 1.0)}
    run_bench(make_plan(tmp_path, "one", cells, specs))
    one = read_records(tmp_path / "one" / TRIALS)[0]
    assert len(one) == 9 and all(r.failure == "timeout" and r.episode_frames == 30 for r in one)
    seeds = {(r.setting, r.trial): r.seed for r in one if r.method == "dp"}
    assert all(seeds["wiping", r.trial] == r.seed == BASE + r.trial for r in one)     # paired trials
    assert one[0].checkpoint.startswith("sha256:") and one[0].replan_latency_ms["max"] >= 0
    assert all(0 <= r.latency_ms["mean"] <= r.latency_ms["max"] for r in one)

    run_bench(make_plan(tmp_path, "two", cells, specs, workers=2, videos="failures"))
    assert by_trial(read_records(tmp_path / "two" / TRIALS)[0]) == by_trial(one)
    assert len(list((tmp_path / "two" / "videos").rglob("trial_*.mp4"))) == 9

    killed = tmp_path / "killed"                     # a kill after one record, mid-way through the second
    killed.mkdir()
    shutil.copy(tmp_path / "one" / "bench.json", killed)
    lines = (tmp_path / "one" / TRIALS).read_text().splitlines(keepends=True)
    (killed / TRIALS).write_text(lines[0] + lines[1][:40])
    with pytest.raises(TfsError, match="--resume"):
        run_bench(make_plan(tmp_path, "killed", cells, specs))
    run_bench(make_plan(tmp_path, "killed", cells, specs, resume=True))
    resumed = read_records(killed / TRIALS)[0]
    assert by_trial(resumed) == by_trial(one) and len(resumed) == 9
    assert (tmp_path / "latest").resolve() == killed.resolve()
    (tmp_path / "runs/policy/dp/wiping/model.safetensors").write_bytes(b"retrained")
    with pytest.raises(TfsError, match="checkpoint of dp/wiping changed"):
        run_bench(make_plan(tmp_path, "killed", cells, specs, resume=True))


def test_a_training_seed_benches_its_own_run_and_its_records_carry_it(tmp_path):
    cells, specs = [("dp", "wiping"), ("expert", "wiping")], {"wiping": short("wiping", 0.5)}
    run_bench(make_plan(tmp_path, "cell", cells, specs, trials=2))
    seed1 = tmp_path / "runs/policy/dp/wiping-seed1"
    seed1.mkdir()
    (seed1 / "model.safetensors").write_bytes(b"another seed")
    (seed1 / "config.yaml").write_text("model: dp\npreset: {train_policy: {seed: 2}}\n")
    with pytest.raises(TfsError, match="trained with train_policy.seed 2, not 1"):
        run_bench(make_plan(tmp_path, "cell", cells, specs, trials=2, train_seed=1, resume=True))
    (seed1 / "config.yaml").write_text("model: dp\npreset: {train_policy: {seed: 1}}\n")
    run_bench(make_plan(tmp_path, "cell", cells, specs, trials=2, train_seed=1, resume=True))   # one folder, two seeds
    records = read_records(tmp_path / "cell" / TRIALS)[0]
    assert sorted((r.method, r.train_seed, r.trial) for r in records) == [
        ("dp", 0, 0), ("dp", 0, 1), ("dp", 1, 0), ("dp", 1, 1), ("expert", None, 0), ("expert", None, 1)]
    checkpoints = read_plan(tmp_path / "cell" / "bench.json")["checkpoints"]
    assert checkpoints["dp/wiping"] != checkpoints["dp/wiping-seed1"]
    seed_one = [r for r in records if r.train_seed == 1]
    assert {r.checkpoint for r in seed_one} == {checkpoints["dp/wiping-seed1"]}


def test_a_resumed_block_runs_in_its_original_batch(tmp_path):
    plan = make_plan(tmp_path, "r", [("dp", "wiping")], {"wiping": short("wiping")}, trials=5)
    jobs = pending_jobs(plan, {("dp", "wiping", 0, 0), ("dp", "wiping", 0, 1), ("dp", "wiping", 0, 3),
                               ("dp", "wiping", 1, 2)})        # trial 2 of training seed 1 is not this plan's
    assert [(j.trials, j.skip) for j in jobs] == [(((2, BASE + 2), (3, BASE + 3)), {3}), (((4, BASE + 4), (5, BASE + 5)),
                                                                                       {5})]


def test_a_shorter_rerun_for_a_video_reproduces_the_record(tmp_path):
    """`--trials 1 --videos failures` runs trial 0 in the batch it had in a `--trials 3` run: the same record."""
    specs = {"wiping": short("wiping", 1.0)}
    run_bench(make_plan(tmp_path, "all", [("foar", "wiping")], specs))
    run_bench(make_plan(tmp_path, "again", [("foar", "wiping")], specs, trials=1, videos="failures"))
    first = {r.trial: r for r in read_records(tmp_path / "all" / TRIALS)[0]}
    (again,) = read_records(tmp_path / "again" / TRIALS)[0]
    assert without_wall_clock(again) == without_wall_clock(first[0])
    assert again.batch == {"first": 0, "rows": 2} and first[2].batch == {"first": 2, "rows": 2}
    assert (tmp_path / "again/videos/foar/wiping/trial_000.mp4").stat().st_size > 0
    alone = outcomes(BatchSensitivePolicy(), specs["wiping"], load_preset("test")["sim"], [(0, BASE)], timeline_hz=5)[0]
    assert alone.batch == (0, 1) and alone.result.timeline["speed_mm_s"] != again.timeline["speed_mm_s"]   # a batch of 1 differs


def test_row_wise_inference_makes_a_row_independent_of_its_batch(sim_cfg):
    """A policy whose actions shift with the batch size acts in a batch of three, row by row, as alone."""
    from tfs_cli.bench.rowwise import RowWise

    spec = short("wiping", 1.0)
    trials = [(0, BASE), (1, BASE + 1), (2, BASE + 2)]
    batch = outcomes(RowWise(BatchSensitivePolicy()), spec, sim_cfg, trials, timeline_hz=5)
    plain = outcomes(BatchSensitivePolicy(), spec, sim_cfg, trials, timeline_hz=5)
    for k, seed in trials:
        alone = outcomes(BatchSensitivePolicy(), spec, sim_cfg, [(k, seed)], timeline_hz=5)[k]
        assert batch[k].result.timeline == alone.result.timeline and batch[k].result.score == alone.result.score
    assert plain[0].result.timeline != batch[0].result.timeline


def test_the_timeline_and_failure_class_follow_the_physics(sim_cfg):
    """The expert touches the vase, then wipes it to 100%: its timeline shows no contact at the start,
    contact while wiping and a progress that only rises; holding still never reaches the perturbation's
    trigger on Wiping-P and never touches the reader on Swiping."""
    from tfs_cli.methods.reference.runtime import ZeroPolicy
    from tfs_cli.trials import failure_class

    def trial(policy, setting):
        spec = load_task_spec(setting)
        (outcome,) = outcomes(policy, spec, sim_cfg, [(0, BASE)], timeline_hz=5).values()
        record = TrialRecord.of("m", setting, spec["type"], outcome, None, 30)
        return record, failure_class(record, 5.0, spec.get("perturbation") is not None)

    expert, expert_class = trial(ExpertPolicy(30), "wiping_p")
    timeline = expert.timeline
    assert expert_class == "success" and timeline["hz"] == 5 and timeline["progress"][-1] == 1.0
    assert len(timeline["progress"]) == -(-expert.episode_frames // 6)        # every 6th frame and the last
    assert np.all(np.diff(timeline["progress"]) >= 0) and timeline["contact"][0] == 0
    touching = np.flatnonzero(timeline["contact"])
    first_progress = np.flatnonzero(np.asarray(timeline["progress"]) > 0)[0]
    assert touching[0] <= first_progress and timeline["contact"][first_progress] == 1   # wiping needs contact
    assert max(timeline["speed_mm_s"]) > 20                                            # it moved to the vase
    assert trial(ZeroPolicy(), "wiping_p")[1] == "stalled_before_trigger"
    held, held_class = trial(ZeroPolicy(), "swiping")
    assert held_class == "no_contact" and max(held.timeline["speed_mm_s"]) < 10


@pytest.mark.parametrize(("timeline", "fields", "expected"), [
    ({"contact": [0, 1, 1, 0, 0], "progress": [0, 0.2, 0.3, 0.3, 0.3]}, {}, "lost_contact"),
    ({"contact": [0, 1, 1, 1, 1], "progress": [0, 0.2, 0.3, 0.3, 0.3]}, {}, "stalled"),
    ({"contact": [0, 1, 1, 1, 1], "progress": [0, 0.2, 0.3, 0.3, 0.4]}, {}, "slow"),
    ({"contact": [0, 0, 0, 0, 0], "progress": [0, 0, 0, 0, 0]}, {}, "no_contact"),
    ({"contact": [0, 1, 1, 1, 1], "progress": [0, 0.2, 0.3, 0.3, 0.4]}, {"failure": "policy error: E: x"}, "error"),
    ({"contact": [0, 1, 1, 1, 1], "progress": [0, 0.2, 0.3, 0.3, 0.4]}, {"perturbed": True}, "stalled_before_trigger"),
    (None, {}, "timeout"),
    (None, {"perturbed": True}, "stalled_before_trigger"),
    (None, {"success": True}, "success"),
])
def test_failure_classes_follow_their_rules(timeline, fields, expected):
    """The last 2 s (two samples at 1 Hz) decide between lost contact, a stall and running out of time."""
    from tfs_cli.trials import failure_class

    fields = {"failure": "timeout", **fields}
    perturbed = fields.pop("perturbed", False)
    if timeline is not None:
        fields["timeline"] = {"hz": 1, **timeline, "stage": [0] * 5, "speed_mm_s": [0] * 5}
    record = TrialRecord(method="m", setting="s", trial=0, seed=BASE, **fields)
    assert failure_class(record, 2.0, perturbed) == expected


def test_a_worker_that_dies_fails_only_its_trial(tmp_path):
    plan = make_plan(tmp_path, "crash", [("rdp", "swiping")], {"swiping": short("swiping", 1.0)}, trials=2)
    run_bench(plan)
    records = {r.trial: r for r in read_records(plan.out / TRIALS)[0]}
    assert records[1].failure == "worker process died (exit code 3)" and not records[1].success
    assert records[0].failure == "timeout" and records[0].episode_frames == 30


def test_missing_checkpoints_are_named_at_once(tmp_path, capsys):
    runs = tmp_path / "runs"
    code, _, err = run(capsys, "bench", "--methods", "tacforesight,expert", "--baselines", "dp", "--tasks",
                       "wiping,swiping_p", "--runs", str(runs), "--out", str(tmp_path / "r"))
    assert code == 2 and len(err.strip().splitlines()) == 1 and "4 checkpoint(s) missing" in err
    for method in ("tacforesight", "dp"):
        for setting in ("wiping", "swiping_p"):
            assert f"`tfs train policy --method {method} --task {setting} --out {runs}/policy/{method}/{setting}`" in err
    assert not (tmp_path / "r").exists()
    code, _, err = run(capsys, "bench", "--ablations", "no_such")
    assert code == 2 and "--ablations" in err


def test_evaluation_seeds_a_policy_trained_on_are_refused(tmp_path):
    plan = make_plan(tmp_path, "r", [("dp", "wiping")], {"wiping": short("wiping")})
    store = tmp_path / "store.h5"
    with h5py.File(store, "w") as f:
        f["episodes/seed"] = np.array([0, 1, BASE + 2])
    (plan.runs / "policy/dp/wiping/config.yaml").write_text(json.dumps({"meta": {"store": str(store)}}))
    with pytest.raises(TfsError, match="--seed-base above 100002"):
        run_bench(plan)
    plan.seed_base = BASE + 3
    plan.trials = 0                                  # passes the check; nothing to run
    assert run_bench(plan).trials == 0


def test_a_checkpoint_trained_for_another_setting_is_named(tmp_path):
    plan = make_plan(tmp_path, "r", [("dp", "wiping"), ("dp", "swiping")],
                     {"wiping": short("wiping"), "swiping": short("swiping")}, trials=0)
    for setting, tasks in (("wiping", ["wiping", "wiping_p"]), ("swiping", ["wiping"])):
        (plan.runs / f"policy/dp/{setting}/config.yaml").write_text(json.dumps({"meta": {"tasks": tasks}}))
    run_bench(plan)
    assert len(plan.warnings) == 1
    assert "dp/swiping was trained on wiping, not swiping" in plan.warnings[0]
    assert "tfs train policy --method dp --task swiping" in plan.warnings[0]


def test_cli_runs_the_expert_and_resumes(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    args = ["bench", "--methods", "expert", "--tasks", "locking", "--trials", "1", "--preset", "test", "--workers", "1"]
    code, out, _ = run(capsys, *args, "--out", "results/first")
    assert code == 0 and "100%" in out and "per trial: simulation" in out
    (record,) = read_records(tmp_path / "results/first" / TRIALS)[0]
    assert record.score == 1.0 and record.success and record.seed == BASE and record.checkpoint is None
    plan = json.loads((tmp_path / "results/first/bench.json").read_text())
    assert plan["cells"] == [["expert", "locking"]] and plan["cost"]["expert/locking"]["trials"] == 1
    assert (tmp_path / "results/latest").resolve() == (tmp_path / "results/first").resolve()
    code, _, err = run(capsys, *args, "--out", "results/first")
    assert code == 2 and "--resume" in err
    assert run(capsys, *args, "--resume")[0] == 0                      # results/latest, nothing left to run
    assert len(read_records(tmp_path / "results/first" / TRIALS)[0]) == 1


def test_ray_missing_is_one_line(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)                    # `import ray` fails
    code, _, err = run(capsys, "bench", "--methods", "expert", "--tasks", "swiping", "--backend", "ray",
                       "--out", str(tmp_path / "r"))
    assert code == 2 and "pip install tfs-cli[ray]" in err and not (tmp_path / "r").exists()


@pytest.mark.slow  # starts a Ray instance
def test_ray_backend_on_a_local_instance(tmp_path, sim_cfg):
    ray = pytest.importorskip("ray")
    spec = short("swiping", 1.0)
    plan = make_plan(tmp_path, "ray", [("expert", "swiping")], {"swiping": spec}, trials=2, backend="ray", loader=None)
    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False)
    try:
        run_bench(plan)
    finally:
        ray.shutdown()
    records = {r.trial: r for r in read_records(plan.out / TRIALS)[0]}
    local = outcomes(ExpertPolicy(30), spec, sim_cfg, [(0, BASE), (1, BASE + 1)])
    for k in (0, 1):
        assert (records[k].score, records[k].episode_frames) == (local[k].result.score, local[k].frames)
