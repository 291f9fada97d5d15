"""The trial record (`tfs_cli.trials.TrialRecord`): docs/benchmark.md lists its fields, a new record is written
as bench always wrote it, a record reads back equal, and a record written before a field existed still reads."""

import json
import re
from dataclasses import fields, replace
from pathlib import Path

import pytest

from tfs_cli import __version__
from tfs_cli.bench.records import Outcome
from tfs_cli.errors import TfsError
from tfs_cli.trials import TrialRecord, failure_class, read_lines, read_records

DOC = Path(__file__).parents[2] / "docs" / "benchmark.md"
BEGIN, END = "<!-- begin: the fields of tfs_cli.trials.TrialRecord", "<!-- end of the fields -->"


def documented_fields() -> list[tuple[str, str]]:
    """(key, doc) of each row of docs/benchmark.md's list of the record's fields."""
    block = DOC.read_text().split(BEGIN, 1)[1].split(END, 1)[0]
    return re.findall(r"^\| `(\w+)` \| (.+) \|$", block, re.MULTILINE)


def test_the_documented_fields_are_the_records():
    documented = documented_fields()
    assert documented, "docs/benchmark.md lists no trial record fields"
    assert documented == [(f.name, f.metadata["doc"]) for f in fields(TrialRecord)], (
        "docs/benchmark.md's trial record fields differ from tfs_cli.trials.TrialRecord: run `make docs-tables`")


def a_record() -> TrialRecord:
    timeline = {"hz": 5, "every_frames": 6, "progress": [0.0, 0.5], "stage": [0, 1], "contact": [0, 1],
                "speed_mm_s": [31, 12]}
    result = TrialRecord(trial=3, seed=100003, score=0.82, stage=1, perturbation_time=4.1, recovery_time=1.2,
                         failure="timeout", timeline=timeline)
    outcome = Outcome(result, frames=455, setup_s=0.5, sim_s=2.0, policy_s=1.25, latencies=[0.001, 0.002, 0.004],
                      replans=[0.004], batch=(0, 10))
    record = TrialRecord.of("dp", "wiping_p", "wiping", outcome, "sha256:00ff", 30, 0)
    return replace(record, failure_class=failure_class(record, 5.0, True))


def test_a_new_record_is_written_as_bench_always_wrote_it():
    """Key order and values as `tfs bench` wrote records before the type existed."""
    assert a_record().to_json() == (
        '{"method": "dp", "setting": "wiping_p", "task": "wiping", "trial": 3, "seed": 100003, "train_seed": 0, '
        '"score": 0.82, "success": false, "stage": 1, "perturbation_time": 4.1, "recovery_time": 1.2, '
        '"episode_frames": 455, "sim_seconds": 15.166666666666666, "wall_seconds": 3.75, '
        '"latency_ms": {"p50": 2.0, "p90": 3.6, "p99": 3.96, "max": 4.0, "mean": 2.333}, '
        '"replan_latency_ms": {"p50": 4.0, "p90": 4.0, "p99": 4.0, "max": 4.0, "mean": 4.0}, "failure": "timeout", '
        f'"checkpoint": "sha256:00ff", "tfs_version": "{__version__}", "batch": {{"first": 0, "rows": 10}}, '
        '"timeline": {"hz": 5, "every_frames": 6, "progress": [0.0, 0.5], "stage": [0, 1], "contact": [0, 1], '
        '"speed_mm_s": [31, 12]}, "failure_class": "slow"}')


def test_a_record_reads_back_equal_and_an_older_one_still_reads(tmp_path):
    record = a_record()
    older = {k: v for k, v in record.as_dict().items() if k not in ("train_seed", "batch", "timeline", "failure_class")}
    lines = [record.to_json(), json.dumps(older), json.dumps(older | {"note": "a key that is no field"})]
    (tmp_path / "trials.jsonl").write_text("".join(f"{line}\n" for line in lines) + '{"method": "dp", "sett')
    (new, old, noted), warnings = read_records(tmp_path / "trials.jsonl")
    assert new == record and "torn last line" in warnings[0]
    assert old == noted == replace(record, train_seed=None, batch=None, timeline=None, failure_class=None)
    assert old.key == new.key == ("dp", "wiping_p", 0, 3)
    assert [line for line, _ in read_lines(tmp_path / "trials.jsonl")[0]] == lines       # copied as they stand


@pytest.mark.parametrize(("change", "message"), [
    ({"method": ""}, "'method' must be a non-empty string, got ''"),
    ({"success": 1}, "'success' must be true or false, got 1"),
    ({"trial": 1.5}, "'trial' must be an integer, got 1.5"),
    ({"latency_ms": [1.0]}, "'latency_ms' must be an object of milliseconds"),
    ({"timeline": {"hz": 5, "progress": [0.1], "stage": [], "contact": [0], "speed_mm_s": [0]}},
     "'timeline' lists must have one length"),
])
def test_a_bad_record_is_one_error_naming_its_line_and_field(change, message):
    with pytest.raises(TfsError) as error:
        TrialRecord.from_dict(a_record().as_dict() | change, "trials.jsonl line 7")
    text = str(error.value)
    assert text.startswith("trials.jsonl line 7: ") and message in text and "\n" not in text
