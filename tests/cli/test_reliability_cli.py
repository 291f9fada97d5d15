"""Bad presets and overrides, unwritable outputs, full disks and killed benches: one line, exit 2,
nothing half-written under a final name, and a resume that works afterwards (issue 19)."""

import errno
import json
import os
from pathlib import Path

import pytest

from tests.helpers import locked_folder, run
from tfs_cli.atomic import atomic_path
from tfs_cli.bench.records import Outcome, TrialLog
from tfs_cli.cli.app import main
from tfs_cli.config import load_preset
from tfs_cli.errors import TfsError, file_error
from tfs_cli.trials import TrialRecord, read_records
from tfs_cli.workspace import PLAN, TRIALS


def bench(out: Path, *extra: str, trials: int = 1) -> list[str]:
    """`tfs bench` of the locking expert (test preset, one worker) into `out`."""
    return ["bench", "--methods", "expert", "--tasks", "locking", "--trials", str(trials), "--preset", "test",
            "--workers", "1", "--out", str(out), *extra]


def one_line(result, *needles):
    code, out, err = result
    assert code == 2, (out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:"), err
    assert "Traceback" not in out + err
    for needle in needles:
        assert needle in err, err
    return err


def leftovers(folder: Path) -> list[Path]:
    return [p for p in folder.rglob("*") if ".tmp" in p.name]


@pytest.fixture(scope="module")
def dataset(tmp_path_factory) -> Path:
    """A dataset folder from `tfs collect`: one swiping episode (no RGB)."""
    folder = tmp_path_factory.mktemp("data") / "swiping"
    main(["collect", "--task", "swiping", "--episodes", "1", "--workers", "1", "--no-rgb", "--preset", "test",
          "--out", str(folder)])
    return folder


@pytest.fixture
def results(tmp_path) -> Path:
    """A results folder with one expert record."""
    folder = tmp_path / "results"
    folder.mkdir()
    outcome = Outcome(TrialRecord(trial=0, seed=100000, score=1.0, success=True), frames=30)
    record = TrialRecord.of("expert", "wiping", "wiping", outcome, None, 30)
    (folder / TRIALS).write_text(record.to_json() + "\n")
    return folder


# --- presets and overrides --------------------------------------------------------------------

@pytest.mark.parametrize(("override", "message"), [
    ("train_policy.steps=-5", "'train_policy.steps' must be positive, got -5"),
    ("train_wm.batch=0", "'train_wm.batch' must be positive"),
    ("sim.controller.model_update_hz=0", "'sim.controller.model_update_hz' must be positive"),
    ("sim.camera.width=0", "'sim.camera.width' must be positive"),
    ("render.height=-1", "'render.height' must be positive"),
    ("policy.horizon=0", "'policy.horizon' must be positive"),
    ("bench.trials=0", "'bench.trials' must be positive"),
    ("pipeline.workers=0", "'pipeline.workers' must be positive"),
    ("train_policy.lr=0", "'train_policy.lr' must be positive"),
    ("wm.force.dilations=[1, 0]", "'wm.force.dilations[1]' must be positive"),
    ("train_wm.seed=-1", "'train_wm.seed' must not be negative"),
    ("train_policy.ema=1.5", "'train_policy.ema' is a fraction"),
])
def test_non_positive_counts_name_the_key(override, message):
    with pytest.raises(TfsError, match=message.replace("[", r"\[")):
        load_preset("test", [override])


def test_keys_that_may_be_zero_still_may():
    cfg = load_preset("test", ["sim.tactile.latency_frames=0", "sim.wrench.force_noise=0", "wm.offset=0",
                               "train_policy.warmup=0", "pipeline.valid_ratio=0", "bench.seed_base=0",
                               "sim.controller.home=[0, -1, 0, 1, 0, 1, 0]"])
    assert cfg["sim"]["tactile"]["latency_frames"] == 0 and cfg["pipeline"]["valid_ratio"] == 0.0
    assert cfg["sim"]["controller"]["home"][1] == -1.0


def test_negative_steps_train_nothing_and_say_so(tmp_path, capsys):
    out = tmp_path / "run"
    one_line(run(capsys, "train", "policy", "--preset", "test", "--set", "train_policy.steps=-5", "--out", str(out)),
             "preset key 'train_policy.steps' must be positive, got -5")
    assert not out.exists()


@pytest.mark.parametrize(("text", "needle"), [
    ("base: SELF\n", "is its own base"),
    ("base: 5\n", "base must be a preset name or YAML path, got 5"),
    ("sim:\n  camera:\n    width: 96.0\n", "'sim.camera.width' expects a value like 96 (a whole number), got 96.0"),
    ("sim:\n  camera:\n    fovy: .nan\n", "'sim.camera.fovy' expects a value like 58.0 (a finite number), got nan"),
    ("wm:\n  force:\n    dilations: [1, .inf]\n", "'wm.force.dilations[1]' expects a value like [1, 2, 4, 8]"),
    ("sim: [1\n", "is not valid YAML at line"),
])
def test_bad_preset_files_are_one_line(tmp_path, capsys, text, needle):
    path = tmp_path / "mine.yaml"
    path.write_text(text.replace("SELF", str(path)))
    one_line(run(capsys, "sim", "render", "--preset", str(path), "--out", str(tmp_path / "cell.png")), needle)
    assert not (tmp_path / "cell.png").exists()


def test_a_base_cycle_and_a_binary_preset_are_one_line(tmp_path, capsys):
    a, b, binary = tmp_path / "a.yaml", tmp_path / "b.yaml", tmp_path / "c.yaml"
    a.write_text(f"base: {b}\n")
    b.write_text(f"base: {a}\n")
    binary.write_bytes(b"\xff\xfe\x00\x81" * 64)
    one_line(run(capsys, "sim", "render", "--preset", str(a)), "is its own base")
    one_line(run(capsys, "sim", "render", "--preset", str(binary)), "is not UTF-8 text")


@pytest.mark.parametrize(("override", "needle"), [
    ("sim.controller.home=[0,1", "the value is not valid YAML"),
    ("sim.camera.width=96.0", "(a whole number), got 96.0"),
    ("sim.camera.fovy=.inf", "(a finite number), got inf"),
    ("sim.controller.model_update_hz=0", "must be positive, got 0"),
    ("sim.camera.width=0", "must be positive, got 0"),
])
def test_bad_overrides_are_one_line(tmp_path, capsys, override, needle):
    one_line(run(capsys, "sim", "render", "--set", override, "--out", str(tmp_path / "cell.png")), needle)


def test_nan_never_reaches_a_dataset(tmp_path, capsys):
    out = tmp_path / "ds"
    one_line(run(capsys, "collect", "--task", "swiping", "--episodes", "1", "--preset", "test",
                 "--set", "sim.tactile.noise=.nan", "--out", str(out)), "'sim.tactile.noise'", "finite")
    assert not out.exists()


# --- outputs that cannot be written --------------------------------------------------------------

def test_file_error_names_the_file_and_the_fix():
    full = file_error(OSError(errno.ENOSPC, "No space left on device", "/d/x.h5"))
    assert str(full).startswith("cannot write /d/x.h5: No space left on device — free space")
    h5 = NotADirectoryError(20, "Unable to create file (unable to open file: name = '/f/x.h5', errno = 20)")
    assert "cannot write /f/x.h5: Not a directory" in str(file_error(h5))
    assert "cannot access /r: Permission denied" in str(file_error(PermissionError(errno.EACCES, "x", "/r")))
    assert file_error(FileNotFoundError(errno.ENOENT, "x", "/y")) is None
    assert file_error(ConnectionRefusedError(errno.ECONNREFUSED, "x")) is None


def _commands(dataset: Path, results: Path, out: Path) -> dict[str, list[str]]:
    episode = dataset / "episodes" / "episode_000000.h5"
    return {
        "bench": bench(out / "r"),
        "report": ["report", str(results), "--out", str(out / "r.md")],
        "sim render": ["sim", "render", "--preset", "test", "--settle-frames", "1", "--out", str(out / "cell.png")],
        "train wm": ["train", "wm", "--preset", "test", "--data", str(dataset), "--out", str(out / "wm")],
        "collect": ["collect", "--task", "swiping", "--episodes", "1", "--workers", "1", "--no-rgb", "--preset",
                    "test", "--out", str(out / "ds")],
        "dataset merge": ["dataset", "merge", str(dataset), str(dataset), "--out", str(out / "m")],
        "view": ["view", str(episode), "--out", str(out / "v.mp4")],
    }


@pytest.mark.parametrize("command", ["bench", "report", "sim render", "train wm", "collect", "dataset merge", "view"])
def test_an_output_under_a_file_is_one_line(tmp_path, capsys, dataset, results, command):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    one_line(run(capsys, *_commands(dataset, results, blocker)[command]), "cannot write", "choose another path")
    assert blocker.read_text() == "not a folder"


@pytest.mark.parametrize("command", ["bench", "report", "sim render", "train wm"])
def test_a_read_only_folder_is_one_line(tmp_path, capsys, dataset, results, command):
    with locked_folder(tmp_path / "locked") as locked:
        one_line(run(capsys, *_commands(dataset, results, locked)[command]), "Permission denied")


def test_a_read_only_file_system_is_one_line(tmp_path, capsys, results, monkeypatch):
    def read_only(*args, dir=None, **kwargs):
        raise OSError(errno.EROFS, "Read-only file system", dir)

    monkeypatch.setattr("tfs_cli.atomic.tempfile.mkstemp", read_only)
    one_line(run(capsys, "report", str(results), "--out", str(tmp_path / "r.md")),
             f"cannot write {tmp_path / 'r.md'}: Read-only file system — choose a folder on a writable file system")


# --- full disks ----------------------------------------------------------------------------------

def test_atomic_path_on_a_full_disk_keeps_the_old_file(tmp_path):
    path = tmp_path / "x.json"
    path.write_text("old")
    with pytest.raises(TfsError, match=f"cannot write {path}: No space left on device"):
        with atomic_path(path) as tmp:
            tmp.write_text("half")
            raise OSError(errno.ENOSPC, "No space left on device")
    assert path.read_text() == "old" and not leftovers(tmp_path)


def test_bench_on_a_full_disk_leaves_no_torn_record_and_resumes(tmp_path, capsys, monkeypatch):
    out = tmp_path / "r"

    def half_then_full(self, data):
        os.write(self.fd, data[: len(data) // 2])
        raise OSError(errno.ENOSPC, "No space left on device")

    with monkeypatch.context() as patch:
        patch.setattr(TrialLog, "_write", half_then_full)
        one_line(run(capsys, *bench(out)), f"cannot write {out / TRIALS}: No space left on device")
    assert (out / TRIALS).read_bytes() == b"" and (out / PLAN).exists() and not leftovers(out)
    assert run(capsys, *bench(out, "--resume"))[0] == 0
    assert len(read_records(out / TRIALS)[0]) == 1
    assert json.loads((out / PLAN).read_text())["cost"]["expert/locking"]["trials"] == 1


def test_a_full_disk_at_the_start_of_a_bench_leaves_nothing(tmp_path, capsys, monkeypatch):
    out = tmp_path / "r"
    write_text = Path.write_text

    def full(self, data, *args, **kwargs):
        if self.name.startswith(f".{PLAN}."):
            write_text(self, data[:10])
            raise OSError(errno.ENOSPC, "No space left on device")
        return write_text(self, data, *args, **kwargs)

    with monkeypatch.context() as patch:
        patch.setattr(Path, "write_text", full)
        one_line(run(capsys, *bench(out)), f"cannot write {out / PLAN}: No space left on device")
    assert list(out.iterdir()) == []
    assert run(capsys, *bench(out, "--resume"))[0] == 0
    assert len(read_records(out / TRIALS)[0]) == 1


def test_a_folder_left_by_a_failed_start_is_taken(tmp_path, capsys):
    out = tmp_path / "r"
    out.mkdir()
    (out / TRIALS).write_bytes(b"")                          # what a full disk left before bench.json
    (out / f".{PLAN}.abc123.tmp.json").write_text('{"tru')   # a kill while writing bench.json
    assert run(capsys, *bench(out, "--resume"))[0] == 0
    assert len(read_records(out / TRIALS)[0]) == 1 and not leftovers(out)


# --- bench.json after a kill ---------------------------------------------------------------------

def test_bench_json_counts_follow_the_records(tmp_path, capsys, monkeypatch):
    from tfs_cli.cli.bench import _Board

    out, seen, add = tmp_path / "r", [], _Board.add

    def spy(self, record):                                   # called once a record is on disk
        seen.append(json.loads((out / PLAN).read_text())["cost"]["expert/locking"]["trials"])
        add(self, record)

    monkeypatch.setattr(_Board, "add", spy)
    args = bench(out, "--set", "bench.batch=1", trials=2)
    assert run(capsys, *args)[0] == 0
    assert seen == [1, 2]
    plan = json.loads((out / PLAN).read_text())
    (out / PLAN).write_text(json.dumps(plan | {"cost": {}}))   # as a kill left it before: no cost
    assert run(capsys, *args, "--resume")[0] == 0
    cost = json.loads((out / PLAN).read_text())["cost"]["expert/locking"]
    assert cost["trials"] == 2 and cost["timed"] == 0


# --- inputs of the wrong kind --------------------------------------------------------------------

@pytest.mark.parametrize("command", [["train", "policy", "--method", "dp", "--task", "swiping"], ["train", "wm"]])
def test_training_on_an_episode_file_says_how_to_build_a_store(tmp_path, capsys, dataset, command):
    episode = dataset / "episodes" / "episode_000000.h5"
    out = tmp_path / "run"
    one_line(run(capsys, *command, "--preset", "test", "--data", str(episode), "--out", str(out)),
             "is an episode file, not a training store", f"tfs convert {dataset} --to store --out store.h5")
    assert not out.exists()
    junk = tmp_path / "junk.h5"
    junk.write_bytes(b"not hdf5" * 100)
    one_line(run(capsys, *command, "--preset", "test", "--data", str(junk), "--out", str(out)),
             "is not an HDF5 file")


def test_a_long_error_prints_whole_on_one_line(capsys, monkeypatch):
    def broken(*args, **kwargs):
        raise TfsError("the first part ends in 12345.678901234\nthe second part in 98765.4321")

    monkeypatch.setenv("COLUMNS", "40")
    monkeypatch.setattr("tfs_cli.cli.sim.load_preset", broken)
    one_line(run(capsys, "sim", "render"), "12345.678901234 the second part in 98765.4321")


def test_a_file_its_writer_recreates_gets_the_usual_mode(tmp_path):
    torch = pytest.importorskip("torch")
    from safetensors.torch import save_file

    umask = os.umask(0)
    os.umask(umask)
    path = tmp_path / "model.safetensors"
    with atomic_path(path) as tmp:
        save_file({"w": torch.zeros(2)}, str(tmp))        # safetensors creates its file 0600
    assert path.stat().st_mode & 0o777 == 0o666 & ~umask
