"""`tfs pipeline`'s plan: the stages in data-flow order, completed outputs skipped, and the
stage-time log that sums a pipeline's measured duration over its invocations."""

import json

from tfs_cli.cli.stages import measured_times, plan_stages, record_stage_time
from tfs_cli.config import load_preset
from tfs_cli.data.manifest import EpisodeEntry, Manifest, episode_name

ORDER = ["collect", "validate", "convert", "wm", "train policy", "bench", "report"]   # world models: train, eval


def _kind(name: str) -> str:
    return "wm" if name.startswith(("train wm", "eval wm")) else next(k for k in ORDER if name.startswith(k))


def test_plan_follows_the_data_flow_and_skips_complete_outputs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    cfg = load_preset("quick")
    stages = plan_stages("quick", cfg)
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
    assert not next(s for s in plan_stages("quick", cfg) if s.name == "collect wiping").done
    manifest.episodes = episodes
    manifest.save(folder)
    assert next(s for s in plan_stages("quick", cfg) if s.name == "collect wiping").done


def test_stage_times_sum_over_invocations(tmp_path):
    log = tmp_path / "runs" / "times.jsonl"
    assert measured_times(log) == {}
    record_stage_time("train wm (wrench)", "interrupted", 120.0, log)
    record_stage_time("train wm (wrench)", "ran", 30.5, log)
    record_stage_time("bench", "ran", 10.0, log)
    assert measured_times(log) == {"train wm (wrench)": 150.5, "bench": 10.0}
    assert [json.loads(line)["status"] for line in log.read_text().splitlines()] == ["interrupted", "ran", "ran"]
