"""Datasets under broken inputs: no command deletes what it cannot read, readers change nothing,
a malformed manifest is one line, and each writer cleans its own stale temporaries."""

import hashlib
import json
import os
import shutil
import stat
import subprocess
import sys

import h5py
import numpy as np
import pytest

from tests.helpers import run
from tests.test_collect import tfs
from tfs_cli.data.episode import read_attrs
from tfs_cli.data.store import TrainingStore

COLLECT = ["collect", "--task", "primitives", "--preset", "test", "--no-rgb", "--workers", "1"]
GARBAGE = np.random.default_rng(0).bytes(200_000)
HOLD = ("import sys, time, pathlib\nfrom tfs_cli.atomic import h5_writer\n"       # a writer holding its file
        "with h5_writer(pathlib.Path(sys.argv[1])):\n    print('ready', flush=True)\n    time.sleep(60)")
FULL_DISK = """import errno, io, sys
import tfs_cli.atomic
from tfs_cli.cli.app import main


class Full(io.FileIO):
    def write(self, data):
        if self.tell() + len(data) > 200_000:
            raise OSError(errno.ENOSPC, "No space left on device")
        return super().write(data)


tfs_cli.atomic.open = lambda path, mode: Full(path, mode.replace("b", ""))
main(sys.argv[1:])
"""


@pytest.fixture(scope="module")
def ref(tmp_path_factory):
    """A dataset of two primitives episodes (seeds 0 and 1), recorded once; tests copy it."""
    out = tmp_path_factory.mktemp("reliability") / "ref"
    assert tfs(*COLLECT, "--episodes", "2", "--out", str(out)) == 0
    return out


def copy(ref, dst):
    shutil.copytree(ref, dst)
    return dst


def tree(folder) -> dict[str, str]:
    """Every path under `folder` (hidden ones included) with the SHA-256 of its bytes."""
    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "dir"
            for p in sorted(folder.rglob("*"))}


def warnings(err: str) -> list[str]:
    return [line for line in err.splitlines() if line.startswith("warning:")]


def test_merge_split_drop_report_an_unreadable_file_and_leave_it(ref, tmp_path, capsys):
    x = copy(ref, tmp_path / "x")
    bad = x / "episodes" / "episode_000099.h5"
    bad.write_bytes(GARBAGE)
    code, _, err = run(capsys, "dataset", "merge", str(x), "--out", str(tmp_path / "y"))
    assert code == 0 and bad.read_bytes() == GARBAGE
    assert len(warnings(err)) == 1 and str(bad) in err and "not merged" in err
    assert sorted(p.name for p in (tmp_path / "y" / "episodes").iterdir()) == ["episode_000000.h5", "episode_000001.h5"]
    for argv in (("dataset", "split", str(x), "--valid-ratio", "0.5"), ("dataset", "drop", str(x), "--index", "0")):
        code, _, err = run(capsys, *argv)
        assert code == 0 and bad.read_bytes() == GARBAGE and len(warnings(err)) == 1 and str(bad) in err
    listed = x / "episodes" / "episode_000001.h5"             # a listed file turned unreadable: not copied either
    listed.write_bytes(GARBAGE)
    code, _, err = run(capsys, "dataset", "merge", str(x), "--out", str(tmp_path / "z"))
    assert code == 0 and listed.read_bytes() == GARBAGE and len(warnings(err)) == 2
    assert not list((tmp_path / "z" / "episodes").iterdir())


def test_resume_moves_an_unreadable_episode_to_quarantine_and_records_its_seed_again(ref, tmp_path, capsys):
    x = copy(ref, tmp_path / "x")
    bad = x / "episodes" / "episode_000001.h5"
    bad.write_bytes(GARBAGE)
    stale = [x / "episodes" / ".episode_000003.h5.77.tmp", x / "episodes" / ".episode_000004.h5.ab.tmp.h5",
             x / ".dataset.json.cd.tmp.json"]               # what killed collects and imports leave
    for path in stale:
        path.write_bytes(b"partial")
    code, _, err = run(capsys, *COLLECT, "--episodes", "2", "--out", str(x), "--resume")
    assert code == 0 and "Traceback" not in err
    assert (x / "quarantine" / "episode_000001.h5").read_bytes() == GARBAGE
    assert len(warnings(err)) == 1 and "quarantine" in err and str(bad) in err
    assert read_attrs(bad)["seed"] == 1 and not any(p.exists() for p in stale)
    assert run(capsys, "validate", str(x))[0] == 0


def test_resume_quarantines_an_unlisted_hdf5_without_episode_attributes(ref, tmp_path, capsys):
    x = copy(ref, tmp_path / "x")
    odd = x / "episodes" / "episode_000005.h5"
    with h5py.File(odd, "w") as f:
        f["data"] = np.zeros(3)
    data = odd.read_bytes()
    code, _, err = run(capsys, *COLLECT, "--episodes", "2", "--out", str(x), "--resume")
    assert code == 0 and "Traceback" not in err and str(odd) in err and "KeyError" in err
    assert (x / "quarantine" / "episode_000005.h5").read_bytes() == data and not odd.exists()
    assert run(capsys, "validate", str(x))[0] == 0


def test_a_split_of_zero_valid_episodes_stays_zero_in_the_store(ref, tmp_path, capsys):
    sp = copy(ref, tmp_path / "sp")
    assert run(capsys, "dataset", "split", str(sp), "--valid-ratio", "0")[0] == 0
    code, out, _ = run(capsys, "convert", str(sp), "--to", "store", "--out", str(tmp_path / "sp.h5"),
                       "--valid-ratio", "0.5")                 # the recorded split wins over the ratio
    assert code == 0 and "0 valid" in out
    store = TrainingStore(tmp_path / "sp.h5")
    assert len(store.split("valid")) == 0 and len(store.split("train")) == 2
    store.close()


@pytest.mark.parametrize(("text", "problem"), [
    ("{not json", "invalid JSON"),
    ("[1, 2]", "it is a list, expected an object"),
    ('{"task": "primitives"}', "it lacks setting, preset"),
    (None, "episodes is an integer, expected a list"),
])
def test_a_malformed_manifest_is_one_line_in_every_command(ref, tmp_path, capsys, text, problem):
    x = copy(ref, tmp_path / "x")
    if text is None:
        text = json.dumps({**json.loads((x / "dataset.json").read_text()), "episodes": 5})
    (x / "dataset.json").write_text(text)
    before = tree(x)
    outputs = [tmp_path / "s.h5", tmp_path / "m", tmp_path / "wm"]
    commands = [("convert", str(x), "--to", "store", "--out", str(outputs[0])),
                ("dataset", "merge", str(x), "--out", str(outputs[1])),
                ("dataset", "split", str(x)), ("dataset", "drop", str(x), "--index", "0"),
                (*COLLECT, "--episodes", "3", "--out", str(x), "--resume"),
                ("train", "wm", "--data", str(x), "--preset", "test", "--out", str(outputs[2]))]
    for argv in commands:
        code, _, err = run(capsys, *argv)
        assert code == 2 and len(err.strip().splitlines()) == 1, (argv, err)
        assert f"{x / 'dataset.json'} is not a valid dataset manifest ({problem}" in err and "restore it" in err
    assert tree(x) == before and not any(p.exists() for p in outputs)


def test_validate_calls_an_empty_dataset_not_clean(ref, tmp_path, capsys):
    x = copy(ref, tmp_path / "x")
    assert run(capsys, "dataset", "drop", str(x), "--index", "0,1")[0] == 0
    code, out, _ = run(capsys, "validate", str(x))
    assert code == 1 and "holds no episode files" in out and "clean" not in out
    code, out, _ = run(capsys, "validate", str(x), "--json")
    assert code == 1 and json.loads(out)["clean"] is False


def test_resume_refuses_another_seed_and_accepts_the_same(ref, tmp_path, capsys):
    x = copy(ref, tmp_path / "x")
    code, _, err = run(capsys, *COLLECT, "--episodes", "2", "--out", str(x), "--resume", "--seed", "5")
    assert code == 2 and len(err.strip().splitlines()) == 1 and "--seed 5 differs" in err
    assert run(capsys, *COLLECT, "--episodes", "2", "--out", str(x), "--resume", "--seed", "0")[0] == 0


def test_episode_files_get_the_usual_mode(ref):
    umask = os.umask(0)
    os.umask(umask)
    files = [*(ref / "episodes").iterdir(), ref / "dataset.json"]
    assert {stat.S_IMODE(p.stat().st_mode) for p in files} == {0o666 & ~umask}


def test_read_only_commands_leave_their_inputs_byte_identical(ref, tmp_path, capsys):
    x, clean = copy(ref, tmp_path / "x"), copy(ref, tmp_path / "clean")
    (x / "episodes" / "episode_000099.h5").write_bytes(GARBAGE)              # unreadable
    (x / "episodes" / ".episode_000007.h5.1.tmp.h5").write_bytes(b"partial")  # a killed write's temporary
    before = {x: tree(x), clean: tree(clean)}
    out = tmp_path / "out"
    out.mkdir()
    for argv, expected in [
        (("validate", str(x)), 1), (("validate", str(x), "--json"), 1), (("validate", str(clean)), 0),
        (("info", str(x)), 2), (("info", str(clean), "--json"), 0),
        (("view", str(x / "episodes" / "episode_000099.h5"), "--png", "--out", str(out / "bad.png")), 2),
        (("view", str(clean / "episodes" / "episode_000000.h5"), "--png", "--out", str(out / "v.png")), 0),
        (("convert", str(x), "--to", "store", "--out", str(out / "x.h5")), 2),
        (("convert", str(clean), "--to", "store", "--out", str(out / "c.h5")), 0),
        (("dataset", "merge", str(x), str(clean), "--out", str(out / "m")), 0),
    ]:
        code, _, err = run(capsys, *argv)
        assert code == expected and "Traceback" not in err, (argv, err)
    assert tree(x) == before[x] and tree(clean) == before[clean]
    assert len(list((out / "m" / "episodes").iterdir())) == 4


def test_the_store_writer_removes_the_temporary_a_killed_run_left(ref, tmp_path, capsys):
    killed, other = tmp_path / ".sp.h5.k1ll3d.tmp.h5", tmp_path / ".other.h5.k1ll3d.tmp.h5"
    killed.write_bytes(GARBAGE[:1000])
    other.write_bytes(b"not ours")
    busy = tmp_path / ".sp.h5.busy.tmp.h5"                   # a conversion still running holds its lock
    holder = subprocess.Popen([sys.executable, "-c", HOLD, str(busy)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "ready"
        code = run(capsys, "convert", str(ref), "--to", "store", "--out", str(tmp_path / "sp.h5"))[0]
    finally:
        holder.kill()
        holder.wait()
    assert code == 0 and (tmp_path / "sp.h5").exists()
    assert not killed.exists() and other.exists() and busy.exists()


def test_a_full_disk_while_writing_a_store_is_one_line_and_leaves_nothing(ref, tmp_path):
    """HDF5 cannot close a file it failed to write on a full disk and used to crash the
    interpreter at exit (rc 139); the store is written through a file object that lets it close."""
    out = tmp_path / "sp.h5"
    done = subprocess.run([sys.executable, "-c", FULL_DISK, "convert", str(ref), "--to", "store", "--out", str(out)],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and "No space left on device" in done.stderr and "Traceback" not in done.stderr
    assert list(tmp_path.iterdir()) == []
    assert tfs("convert", str(ref), "--to", "store", "--out", str(out)) == 0            # with space it works
    assert len(TrainingStore(out).episodes["seed"]) == 2
