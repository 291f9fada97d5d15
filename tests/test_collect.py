"""`tfs collect`: dataset folder, manifest, resume, and a SIGKILL at a random moment."""

import json
import os
import signal
import subprocess
import sys
import time

import h5py
import pytest

from tests.helpers import run
from tfs_cli.data.episode import SCHEMA_VERSION, read_episode

ARGS = ["collect", "--task", "swiping", "--preset", "test", "--no-rgb", "--workers", "1"]


def tfs(*argv):
    return run(_NoCapture(), *argv)[0]


class _NoCapture:
    """A stand-in for pytest's capsys when the output does not matter."""

    @staticmethod
    def readouterr():
        return type("Out", (), {"out": "", "err": ""})()


def listed(folder) -> set[str]:
    manifest = json.loads((folder / "dataset.json").read_text())
    return {e["file"].split("/")[-1] for e in manifest["episodes"]}


def on_disk(folder) -> set[str]:
    return {p.name for p in (folder / "episodes").glob("episode_*.h5")}


def test_collect_writes_episodes_and_a_matching_manifest(tmp_path, capsys):
    out = tmp_path / "swiping"
    assert tfs(*ARGS, "--episodes", "2", "--out", str(out), "--seed", "10") == 0
    manifest = json.loads((out / "dataset.json").read_text())
    assert manifest["counts"]["episodes"] == 2 and manifest["counts"]["success_rate"] == 1.0
    assert manifest["task"] == "swiping" and manifest["schema_version"] == SCHEMA_VERSION and manifest["rgb"] is False
    assert listed(out) == on_disk(out) == {"episode_000010.h5", "episode_000011.h5"}
    episode = read_episode(out / "episodes" / "episode_000010.h5")
    assert episode.attrs["seed"] == 10 and episode.attrs["success"] and "obs/rgb" not in episode.arrays
    assert "expert success" in capsys.readouterr().out

    # the folder is taken: without --resume this is one clear error
    assert tfs(*ARGS, "--episodes", "3", "--out", str(out)) == 2
    assert "--resume" in capsys.readouterr().err
    assert tfs(*ARGS, "--episodes", "3", "--out", str(out), "--resume") == 0
    assert on_disk(out) == listed(out) and len(on_disk(out)) == 3


def test_resume_refuses_another_task(tmp_path, capsys):
    out = tmp_path / "d"
    assert tfs(*ARGS, "--episodes", "1", "--out", str(out)) == 0
    assert tfs("collect", "--task", "wiping", "--preset", "test", "--no-rgb", "--episodes", "2",
               "--out", str(out), "--resume") == 2
    assert "holds 'swiping'" in capsys.readouterr().err


@pytest.mark.slow
def test_sigkill_leaves_only_complete_files_and_resume_finishes(tmp_path):
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "tfs_cli", *ARGS, "--episodes", "5", "--out", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 120
    while time.time() < deadline and len(on_disk(out) if (out / "episodes").exists() else ()) < 2:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)               # the collector and its worker, mid-episode
    proc.wait()
    files = on_disk(out)
    assert 2 <= len(files) < 5
    for name in files:                                 # every visible episode file is complete
        with h5py.File(out / "episodes" / name) as f:
            assert f.attrs["success"] and len(f["time/frame"]) > 0
    assert listed(out) <= files and len(files - listed(out)) <= 1   # at most the one rename in flight
    assert tfs(*ARGS, "--episodes", "5", "--out", str(out), "--resume") == 0
    manifest = json.loads((out / "dataset.json").read_text())
    seeds = [e["seed"] for e in manifest["episodes"]]
    assert listed(out) == on_disk(out) and len(seeds) == 5 == len(set(seeds))
    assert not list((out / "episodes").glob(".*"))    # no temporaries left behind
