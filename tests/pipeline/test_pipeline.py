"""`tfs pipeline`'s plan: the stages in data-flow order, completed outputs skipped, estimates from
measured rates, the schedule that runs trainings side by side, and the stage-time log that sums a
pipeline's measured duration over its invocations."""

import json
import os
import signal
import time
from datetime import UTC, datetime
from pathlib import Path

import pytest

from tfs_cli.config import load_preset
from tfs_cli.data.manifest import EpisodeEntry, Manifest, episode_name
from tfs_cli.errors import TfsError
from tfs_cli.pipeline import calibration, schedule
from tfs_cli.pipeline.calibration import calibration_key, load_or_calibrate, training_jobs
from tfs_cli.pipeline.plan import plan_stages
from tfs_cli.pipeline.stages import Command, Stage
from tfs_cli.pipeline.times import measured_times, record_stage_time
from tfs_cli.train.throughput import measure_job

ORDER = ["collect", "validate", "convert", "wm", "train policy", "bench", "report"]   # world models: train, eval


def _kind(name: str) -> str:
    return "wm" if name.startswith(("train wm", "eval wm")) else next(k for k in ORDER if name.startswith(k))


def fake_rates(cfg: dict, step_s: float = 0.1) -> dict:
    pipe = cfg["pipeline"]
    train = {job: {"step_s": step_s, "validation_s": 1.0, "sample_s": 0.05, "latents_s": 1e-3,
                   "forecast_s": 2e-3} for job in training_jobs(pipe)}
    return {"train": train, "episode": {t: {"frames": 300, "seconds": 2.0} for t in [*pipe["settings"], "primitives"]}}


def test_plan_follows_the_data_flow_and_skips_complete_outputs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    cfg = load_preset("quick")
    rates = fake_rates(cfg)
    stages = plan_stages("quick", cfg, rates)
    kinds = [_kind(s.name) for s in stages]
    assert kinds == sorted(kinds, key=ORDER.index) and set(kinds) == set(ORDER)
    assert not any(s.done for s in stages) and all(s.estimate_s > 0 for s in stages)
    assert sum(s.name.startswith("train policy") for s in stages) >= len(cfg["pipeline"]["settings"])

    folder = tmp_path / "data" / "wiping"
    folder.mkdir(parents=True)
    episodes = [EpisodeEntry(episode_name(i), i, True, 1.0, 10, 1.0) for i in range(cfg["pipeline"]["episodes"])]
    manifest = Manifest(task="wiping", setting="nominal", preset="quick", rgb=True, base_seed=0, task_spec={}, sim={})
    manifest.episodes = episodes[:-1]
    manifest.save(folder)
    resumed = next(s for s in plan_stages("quick", cfg, rates) if s.name == "collect wiping")
    assert not resumed.done and resumed.estimate_s == 2.0 / cfg["pipeline"]["workers"]    # the one episode missing
    manifest.episodes = episodes
    manifest.save(folder)
    assert next(s for s in plan_stages("quick", cfg, rates) if s.name == "collect wiping").done


def test_stage_times_sum_over_invocations(tmp_path):
    log = tmp_path / "runs" / "times.jsonl"
    assert measured_times(log) == {}
    record_stage_time("train wm (wrench)", "interrupted", 120.0, log)
    record_stage_time("train wm (wrench)", "ran", 30.5, log)
    record_stage_time("bench", "ran", 10.0, log, estimate_s=12.5)
    assert measured_times(log) == {"train wm (wrench)": 150.5, "bench": 10.0}
    assert json.loads(log.read_text().splitlines()[-1])["estimate_s"] == 12.5
    assert [json.loads(line)["status"] for line in log.read_text().splitlines()] == ["interrupted", "ran", "ran"]
    ended = [datetime.fromisoformat(json.loads(line)["ended"]) for line in log.read_text().splitlines()]
    assert ended == sorted(ended) and abs((datetime.now(UTC) - ended[-1]).total_seconds()) < 60   # the run's spans


def test_estimates_scale_with_the_measured_rates_and_trainings_wait_for_their_world_model(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    cfg = load_preset("cpu")
    slow, fast = (plan_stages("cpu", cfg, fake_rates(cfg, step_s)) for step_s in (0.2, 0.1))
    by_name = {s.name: s for s in slow}
    steps = cfg["train_policy"]["steps"]
    assert by_name["train policy dp wiping"].estimate_s == pytest.approx(
        cfg["pipeline"]["estimate"]["job_start_s"] + steps * 0.2 + (steps // cfg["train_policy"]["val_every"] + 1) * 1.0)
    assert by_name["train policy tacforesight wiping"].needs == ("train wm (wrench)",)
    assert by_name["train policy no_force_condition wiping"].needs == ("train wm (none)",)
    for condition in ("none", "state", "rgb"):                 # on the wrench model's frozen tokenizer
        stage = by_name[f"train wm ({condition})"]
        assert stage.needs == ("train wm (wrench)",) and stage.command.arguments["tokenizer"] == Path("runs/wm/default")
        assert "--tokenizer runs/wm/default" in stage.command.line()
    assert by_name["train wm (wrench)"].command.arguments["tokenizer"] is None
    for condition in ("none", "wrench"):                       # Table II's seeds: all on seed 0's tokenizer
        seeded = by_name[f"train wm ({condition}, seed 2)"]
        assert seeded.needs == ("train wm (wrench)",) and seeded.command.arguments["overrides"] == ["train_wm.seed=2"]
        assert seeded.command.arguments["tokenizer"] == Path("runs/wm/default")
    assert by_name["train wm (none, seed 2)"].command.arguments["out"] == Path("runs/wm/none-seed2")
    assert "--no-latents" in by_name["train wm (wrench, seed 1)"].command.line()     # no policy reads a seed's latents
    assert "latents" not in by_name["train wm (wrench)"].command.line()
    frames = sum(cfg["pipeline"]["primitives" if t == "primitives" else "episodes"] * 300
                 for t in [*cfg["pipeline"]["settings"], "primitives"])
    assert by_name["train wm (none)"].estimate_s == pytest.approx(      # its latents: z copied, ẑ made
        by_name["train wm (none, seed 1)"].estimate_s + frames * 2e-3)
    assert by_name["train wm (wrench, seed 1)"].estimate_s < by_name["train wm (wrench)"].estimate_s
    assert "train wm (rgb, seed 1)" not in by_name and "eval wm (state, seed 1)" in by_name
    for condition in ("wrench", "none", "state", "rgb"):        # every condition's Fig. 5 and anticipation lead
        evaluation = by_name[f"eval wm ({condition})"]
        run_folder = Path(f"runs/wm/{'default' if condition == 'wrench' else condition}")
        assert evaluation.command.arguments["figures"] == run_folder / "figures"
        estimate = cfg["pipeline"]["estimate"]
        assert evaluation.estimate_s == pytest.approx(estimate["job_start_s"] + estimate["eval_wm_s"] + estimate["figures_s"])
    assert len(by_name["report"].command.arguments["wm_eval"]) == sum(cfg["pipeline"]["wm_seeds"].values())
    apart = {s.name: s for s in plan_stages("cpu", load_preset("cpu", ["pipeline.shared_tokenizer=false"]),
                                             fake_rates(load_preset("cpu", ["pipeline.shared_tokenizer=false"])))}
    assert apart["train wm (none)"].needs == () and apart["train wm (none)"].command.arguments["tokenizer"] is None
    assert by_name["train policy dp wiping"].needs == ()
    assert {"train policy mean wiping", "train policy replay wiping"} <= set(by_name)      # the reference rows
    dp_wiping, gate = by_name["bench dp wiping"], by_name["bench no_adaptive_gate wiping"]   # a bench per cell
    assert dp_wiping.parallel and dp_wiping.needs == ("train policy dp wiping",)
    assert by_name["bench zero wiping"].needs == () and "train policy zero wiping" not in by_name
    assert gate.command.arguments["methods"] == "no_adaptive_gate" and "bench no_adaptive_gate swiping" not in by_name
    assert dp_wiping.command.arguments["out"] == Path("results/pipeline/wiping/dp")
    assert dp_wiping.command.arguments["workers"] == 1
    benches = [s for s in by_name if s.startswith("bench ")]
    extra_seeds = sum(cfg["pipeline"]["policy_seeds"][m] - 1 for m in cfg["pipeline"]["methods"]) * 8
    assert len(benches) == len(by_name["report"].command.arguments["results"]) == len(
        [*cfg["pipeline"]["methods"], *cfg["pipeline"]["references"], "expert"]) * 8 + len(
        cfg["pipeline"]["ablations"]) * 3 + extra_seeds
    ours_seed = by_name["train policy tacforesight wiping (seed 2)"]          # another training seed of a cell
    assert ours_seed.command.arguments["out"] == Path("runs/policy/tacforesight/wiping-seed2")
    assert ours_seed.command.arguments["overrides"] == ["train_policy.seed=2"] and ours_seed.needs == ("train wm (wrench)",)
    bench_seed = by_name["bench tacforesight wiping (seed 2)"]
    assert bench_seed.needs == ("train policy tacforesight wiping (seed 2)",)
    assert bench_seed.command.arguments["train_seed"] == 2 and "--train-seed 2" in bench_seed.command.line()
    assert bench_seed.command.arguments["out"] == Path("results/pipeline/wiping/tacforesight-seed2")
    assert "train policy dp wiping (seed 1)" not in by_name and "bench expert wiping (seed 1)" not in by_name
    assert by_name["train wm (wrench)"].group == 0 < by_name["train policy dp wiping"].group == dp_wiping.group
    assert dp_wiping.group < by_name["bench dp swiping"].group == by_name["train policy dp swiping"].group
    assert schedule.simulate(fast, 2) < schedule.simulate(slow, 2) < sum(s.estimate_s for s in slow)


def _stage(name: str, seconds: float, parallel: bool = True, needs: tuple[str, ...] = (), group: int = 0,
           words: str = "x") -> Stage:
    return Stage(name, Command(words, print, {}), seconds, False, parallel, needs, group=group)


def test_min_epochs_gives_a_setting_with_more_training_frames_more_steps(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    cfg = load_preset("cpu", ["train_policy.min_epochs=5"])     # 150 demos of 300 frames, 10% held out: 40.5k frames
    by_name = {s.name: s for s in plan_stages("cpu", cfg, fake_rates(cfg))}
    nominal, perturbed = by_name["train policy dp wiping"], by_name["train policy dp wiping_p"]
    assert nominal.steps == -(-5 * 40500 // 64) and perturbed.steps == -(-5 * 81000 // 64)   # with its nominal demos
    assert perturbed.estimate_s > nominal.estimate_s
    plain = {s.name: s for s in plan_stages("cpu", load_preset("cpu", ["train_policy.min_epochs=0"]), fake_rates(cfg))}
    assert plain["train policy dp wiping_p"].steps == plain["train policy dp wiping"].steps == 3000


def test_the_schedule_runs_the_lowest_group_first_then_the_longest_and_honours_needs():
    stages = [_stage("collect", 10, parallel=False), _stage("wm", 100), _stage("eval", 10, needs=("wm",)),
              _stage("policy on wm", 50, needs=("wm",)), _stage("baseline", 80), _stage("bench", 20, parallel=False)]
    # 0-10 collect; 10-110 wm beside 10-90 baseline; 110-160 policy on wm beside 110-120 eval; 160-180 bench
    assert schedule.simulate(stages, 2) == 180
    assert schedule.simulate(stages, 1) == sum(s.estimate_s for s in stages)
    with pytest.raises(TfsError, match="cannot start"):
        schedule.simulate([_stage("a", 1, needs=("b",)), _stage("b", 1, needs=("a",))], 2)
    # setting by setting: setting 1's bench (group 1) starts before setting 2's longer training (group 2)
    grouped = [_stage("a1", 10, group=1), _stage("b1", 10, group=1), _stage("a2", 30, group=2),
               _stage("bench 1", 5, needs=("a1", "b1"), group=1), _stage("b2", 10, group=2)]
    # 0-10 a1 beside b1; 10-15 bench 1 beside 10-40 a2; 15-25 b2: 40 in all, bench 1's records at 15
    assert schedule.simulate(grouped, 2) == 40
    assert schedule._next(grouped[2:], {"a1", "b1"}, {s.name for s in grouped}, 0, 2).name == "bench 1"
    # a cell benched as soon as its policy is trained, before its setting's longer trainings
    cells = [_stage("p1", 10, group=1), _stage("q1", 30, group=1), _stage("bench p1", 2, needs=("p1",), group=1,
                                                                          words="bench")]
    assert schedule._next(cells[1:], {"p1"}, {s.name for s in cells}, 0, 2).name == "bench p1"
    assert schedule.simulate(cells, 1) == 42


def record_span(path: str, seconds: float, fail: bool = False, partner: str | None = None) -> None:
    """A training job's stand-in: marks its start, waits (up to 60 s) for the `partner` job's start
    mark if given, sleeps, then writes (start, end, whether the partner was seen running) to `path`."""
    start = time.time()
    Path(path + ".started").touch()
    while partner is not None and not Path(partner + ".started").exists() and time.time() < start + 60:
        time.sleep(0.01)
    time.sleep(seconds)
    if fail:
        raise TfsError("the job could not read its store: rebuild it")
    met = partner is not None and Path(partner + ".started").exists()
    Path(path).write_text(json.dumps([start, time.time(), met]))


@pytest.mark.slow
def test_run_starts_jobs_side_by_side_in_processes_and_reports_a_failed_one(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    span = {n: str(tmp_path / f"{n}.json") for n in ("a", "b", "c")}
    jobs = [Stage("a", Command("x", record_span, {"path": span["a"], "seconds": 0.2, "partner": span["b"]}), 2,
                  False, True),
            Stage("b", Command("x", record_span, {"path": span["b"], "seconds": 0.2, "partner": span["a"]}), 1,
                  False, True),
            Stage("c", Command("x", record_span, {"path": span["c"], "seconds": 0.1}), 1, False, True, ("b",))]
    alone, logged = [], []
    tail = Stage("tail", Command("x", print, {}), 1, False)
    schedule.run([*jobs, tail], 2, alone.append, lambda stage, status, s: logged.append((stage.name, status)),
                 console=None)
    a, b, c = (json.loads(Path(span[n]).read_text()) for n in "abc")
    assert a[2] and b[2]                                   # a and b each saw the other running: side by side
    assert b[0] < a[1] and a[0] < b[1]                    # a and b overlapped
    assert c[0] >= b[1]                                    # c waited for b
    assert [s.name for s in alone] == ["tail"] and sorted(logged) == [("a", "ran"), ("b", "ran"), ("c", "ran")]
    broken = Stage("broken", Command("x", record_span, {"path": str(tmp_path / "x"), "seconds": 0, "fail": True}),
                   1, False, True)
    with pytest.raises(TfsError, match="stage 'broken' failed: the job could not read its store: rebuild it"):
        schedule.run([broken], 2, alone.append, lambda *a: None, console=None)


@pytest.mark.slow
def test_a_failed_job_holds_back_only_what_needs_it(tmp_path, monkeypatch):
    """Hours into an unattended run one job fails (here: killed, as the out-of-memory killer does): the
    stages that need it, directly or not, wait for the rerun; every other job still runs; the stage that
    runs alone after them (the report) does not; the error names the failure and its cause."""
    monkeypatch.chdir(tmp_path)

    def job(name: str, seconds: float = 0.1, needs: tuple[str, ...] = (), **how) -> Stage:
        return Stage(name, Command("x", how.pop("target", record_span),
                                   {"path": str(tmp_path / f"{name}.json"), "seconds": seconds, **how}),
                     1, False, True, needs)

    stages = [job("broken", fail=True), job("killed", target=killed_by_sigkill), job("eval", needs=("broken",)),
              job("bench", needs=("eval",)), job("other", seconds=0.5), job("after other", needs=("other",)),
              Stage("report", Command("x", print, {}), 1, False)]
    alone, logged = [], []
    with pytest.raises(TfsError) as failed:
        schedule.run(stages, 2, alone.append, lambda stage, status, s: logged.append((stage.name, status)),
                     console=None)
    message = str(failed.value)
    assert "stage 'broken' failed: the job could not read its store: rebuild it" in message
    assert "stage 'killed' failed: killed by SIGKILL — most often the kernel's out-of-memory killer" in message
    assert "1 stage(s) after them not run" in message
    assert sorted(logged) == [("after other", "ran"), ("broken", "failed"), ("killed", "failed"), ("other", "ran")]
    assert alone == [] and not (tmp_path / "eval.json").exists() and not (tmp_path / "bench.json").exists()


def killed_by_sigkill(path: str, seconds: float) -> None:
    os.kill(os.getpid(), signal.SIGKILL)


@pytest.mark.slow  # measures real training steps
def test_the_calibration_is_cached_per_preset_and_measures_each_job(tmp_path, monkeypatch):
    calls = []
    monkeypatch.setattr(calibration, "calibrate", lambda cfg, workers: calls.append(cfg) or fake_rates(cfg))
    cfg = load_preset("quick")
    assert load_or_calibrate(cfg, tmp_path, 2) == load_or_calibrate(cfg, tmp_path, 2) and len(calls) == 1
    load_or_calibrate(load_preset("quick", ["train_policy.batch=8"]), tmp_path, 2)
    assert len(calls) == 2                                 # other sizes, other rates
    load_or_calibrate(cfg, tmp_path, 2, again=True)
    assert len(calls) == 3
    assert "wm:none:shared" in training_jobs(cfg["pipeline"]) and "wm:wrench" in training_jobs(cfg["pipeline"])
    wm, policy = measure_job(cfg, "wm:wrench", steps=3), measure_job(cfg, "dp", steps=1)   # a median of 3 steps
    assert wm["step_s"] > 0 and wm["latents_s"] > 0 and policy["sample_s"] > 0 and policy["validation_s"] > 0
    shared = measure_job(cfg, "wm:none:shared", steps=3)      # no tokenizer in the step: a fraction of it
    assert 0 < shared["step_s"] < wm["step_s"] / 3


@pytest.mark.slow
def test_the_calibration_records_each_tasks_episodes_side_by_side_over_several_seeds(monkeypatch):
    """An episode's length varies with its seed: the estimate takes the mean over EPISODE_SEEDS of them."""
    from tfs_cli.sim.episode import Recorder
    from tfs_cli.sim.tasks.spec import load_task_spec

    cfg = load_preset("quick", ["pipeline.settings=[adjustment_p]"])
    monkeypatch.setattr(calibration, "training_jobs", lambda pipe: [])
    rates = calibration.calibrate(cfg, 2)
    assert set(rates["episode"]) == {"adjustment_p", "primitives"} and rates["train"] == {}
    recorder = Recorder(load_task_spec("adjustment_p"), cfg["sim"], rgb=True)
    frames = [recorder.record(seed).frames for seed in range(calibration.EPISODE_SEEDS)]
    assert rates["episode"]["adjustment_p"]["frames"] == pytest.approx(sum(frames) / len(frames))
    assert 0 < rates["episode"]["adjustment_p"]["sim_seconds"] < rates["episode"]["adjustment_p"]["seconds"]


def test_a_plan_without_policies_trains_and_reports_the_world_models_only(tmp_path, monkeypatch):
    """examples/cpu_no_sensor_lag.yaml: the data collected with the sensor's latency and lag off, the
    wrench and none world models with their seeds, Table II; no policy, no bench."""
    example = Path(__file__).parents[2] / "examples" / "cpu_no_sensor_lag.yaml"
    monkeypatch.chdir(tmp_path)
    cfg = load_preset(str(example))
    assert cfg["sim"]["tactile"]["latency_frames"] == 0 and cfg["sim"]["tactile"]["time_constant"] == 0
    names = [s.name for s in plan_stages(str(example), cfg, fake_rates(cfg))]
    assert not any(n.startswith(("train policy", "bench")) for n in names)
    assert {"train wm (wrench, seed 2)", "eval wm (none, seed 2)", "report"} <= set(names)
    assert not any("(state" in n or "(rgb" in n for n in names)
    report = plan_stages(str(example), cfg, fake_rates(cfg))[-1].command.arguments
    assert report["results"] == [] and len(report["wm_eval"]) == 6


def test_the_calibration_key_ignores_how_long_runs_train_and_not_what_a_step_costs():
    key = calibration_key(load_preset("cpu"))
    assert calibration_key(load_preset("cpu", ["train_policy.steps=10000", "train_policy.min_epochs=3",
                                               "train_wm.steps=9000"])) == key
    assert calibration_key(load_preset("cpu", ["train_policy.batch=32"])) != key


def test_the_calibration_tells_cpu_generations_of_one_name_apart(tmp_path):
    """Two machines that both say "AMD EPYC" (a Zen 1 and a Zen 3, twice as fast) keep their own rates."""
    zen1, zen3 = tmp_path / "zen1", tmp_path / "zen3"
    zen1.write_text("processor\t: 0\nmodel name\t: AMD EPYC\ncpu family\t: 23\nmodel\t\t: 1\n\nprocessor\t: 1\n")
    zen3.write_text("processor\t: 0\nmodel name\t: AMD EPYC\ncpu family\t: 25\nmodel\t\t: 1\n")
    assert calibration._cpu_model(zen1) == "AMD EPYC / 23 / 1" and calibration._cpu_model(zen3) == "AMD EPYC / 25 / 1"


STOPPED_BY_SIGINT = """
import sys
from pathlib import Path
from tfs_cli.pipeline import schedule
from tfs_cli.pipeline.stages import Command, Stage
from tests.pipeline.test_pipeline import record_span

if __name__ == "__main__":
    job = Stage("job", Command("x", record_span, {"path": sys.argv[1], "seconds": 120}), 120, False, True)
    logged = []
    try:
        schedule.run([job], 1, print, lambda stage, status, seconds: logged.append(status), console=None)
    except KeyboardInterrupt:
        print("stopped:", *logged, flush=True)
"""


def test_sigint_stops_a_pipeline_that_a_shell_started_with_sigint_ignored(tmp_path):
    """`cmd &` from a script starts it with SIGINT ignored; `kill -INT` must still stop it and its jobs."""
    import signal
    import subprocess
    import sys

    script = tmp_path / "stopped.py"
    script.write_text(STOPPED_BY_SIGINT)
    process = subprocess.Popen([sys.executable, str(script), str(tmp_path / "span.json")], cwd=Path(__file__).parents[2],
                               stdout=subprocess.PIPE, text=True, env={**os.environ, "PYTHONPATH": str(Path(__file__).parents[2])},
                               preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))
    try:
        time.sleep(8)                                         # the job's process is running
        process.send_signal(signal.SIGINT)
        out, _ = process.communicate(timeout=60)
    finally:
        process.kill()
    assert "stopped: interrupted" in out and not (tmp_path / "span.json").exists()


def test_a_run_restored_without_weights_is_estimated_from_its_first_step(tmp_path, monkeypatch):
    """A folder holding only a run's records (config, metrics of a run cut off elsewhere) trains from
    the start: its logged steps must not shorten the estimate; a training state does."""
    monkeypatch.chdir(tmp_path)
    cfg = load_preset("cpu")
    fresh = {s.name: s.estimate_s for s in plan_stages("cpu", cfg, fake_rates(cfg))}["train wm (rgb)"]
    run_folder = tmp_path / "runs" / "wm" / "rgb"
    run_folder.mkdir(parents=True)
    (run_folder / "metrics.jsonl").write_text(json.dumps({"step": cfg["train_wm"]["steps"] // 2}) + "\n")
    restored = {s.name: s.estimate_s for s in plan_stages("cpu", cfg, fake_rates(cfg))}["train wm (rgb)"]
    assert restored == fresh
    (run_folder / "state.pt").write_bytes(b"state")
    resumed = {s.name: s.estimate_s for s in plan_stages("cpu", cfg, fake_rates(cfg))}["train wm (rgb)"]
    assert resumed < 0.6 * fresh


def test_latents_a_continued_run_lacks_are_in_the_first_estimate_that_reads_them(tmp_path, monkeypatch):
    """A machine that continues from the records holds the tokenizer's weights but not its latents of
    the store: the first job to run that reads them computes them, and its estimate says so."""
    monkeypatch.chdir(tmp_path)
    cfg = load_preset("cpu")
    rates = fake_rates(cfg)
    fresh = {s.name: s for s in plan_stages("cpu", cfg, rates)}
    tokenizer = tmp_path / "runs" / "wm" / "default"
    tokenizer.mkdir(parents=True)
    (tokenizer / "model.safetensors").write_bytes(b"weights")
    (tokenizer / "metrics.jsonl").write_text(json.dumps({"step": cfg["train_wm"]["steps"]}) + "\n")
    continued = {s.name: s for s in plan_stages("cpu", cfg, rates)}
    assert continued["train wm (wrench)"].done
    frames = sum(cfg["pipeline"]["primitives" if t == "primitives" else "episodes"] * 300
                 for t in [*cfg["pipeline"]["settings"], "primitives"])
    first = next(s for s in continued.values() if s.reads == Path("runs/wm/default") and not s.done)
    assert first.name == "train wm (none)"
    assert first.estimate_s == pytest.approx(fresh[first.name].estimate_s + frames * (1e-3 + 2e-3))
    later = [s for s in continued.values() if s.reads == Path("runs/wm/default") and s is not first]
    assert later and all(s.estimate_s == fresh[s.name].estimate_s for s in later)      # computed once,
    assert all(s.needs[-1] == first.name for s in later if not s.done)                  # the others wait for it
    assert continued["train policy dp locking"].needs == ()                             # reads none: runs beside
    (tokenizer / "latents.h5").write_bytes(b"latents")
    assert plan_stages("cpu", cfg, rates)[[s.name for s in plan_stages("cpu", cfg, rates)].index(first.name)].estimate_s \
        == pytest.approx(fresh[first.name].estimate_s)


def _parsed(line: str) -> tuple[str, dict]:
    """The words and the parameters `tfs`'s own command line parser makes of `line`."""
    import shlex

    import typer.main

    from tfs_cli.cli.app import app

    argv, command, words = shlex.split(line)[1:], typer.main.get_command(app), []
    while hasattr(command, "commands"):                      # a group (typer may vendor its own click)
        words.append(argv.pop(0))
        command = command.commands[words[-1]]
    return " ".join(words), command.make_context(" ".join(words), argv).params


def test_each_stage_shows_the_command_line_that_does_its_work(tmp_path, monkeypatch):
    """The plan's table shows each stage as a `tfs` command line: parsed by the CLI's own options, it
    gives the arguments the stage calls its library function with."""
    monkeypatch.chdir(tmp_path)
    cfg = load_preset("cpu")
    stages = plan_stages("cpu", cfg, fake_rates(cfg))
    assert {s.command.words for s in stages} == {"collect", "validate", "convert", "train wm", "eval wm",
                                                  "train policy", "bench", "report"}
    for stage in stages:
        words, params = _parsed(stage.command.line())
        assert words == stage.command.words
        for name, value in stage.command.arguments.items():
            parsed = params[name]
            if value is None:                                 # left out of the line: the option's default
                assert parsed in (None, ()), (stage.name, name)
            else:
                assert (list(parsed) if isinstance(value, list) else parsed) == value, (stage.name, name)


def test_a_validation_that_finds_problems_lists_them_and_the_chain_goes_on(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    cfg = load_preset("quick")
    stage = next(s for s in plan_stages("quick", cfg, fake_rates(cfg)) if s.name == "validate wiping")
    stage.command.arguments["path"].mkdir(parents=True)
    stage.command()                                           # no exception: the stages after it go on
    out = capsys.readouterr().out
    assert "1 problems in data/wiping" in out and "holds no episode files" in out
