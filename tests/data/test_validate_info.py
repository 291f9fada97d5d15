"""`tfs validate` and `tfs info` on real, damaged and fuzzed episode files."""

import json
import shutil

import h5py
import numpy as np
import pytest

from tests.data.test_episode_io import synthetic
from tests.helpers import run
from tfs_cli.data.episode import write_episode
from tfs_cli.data.info import dataset_info
from tfs_cli.data.manifest import EpisodeEntry, Manifest
from tfs_cli.data.validate import validate_file, validate_path


def make_file(path, **changes):
    episode = synthetic(frames=24)
    episode.attrs.update(frame_hz=30, wrench_hz=120, task_params={})
    write_episode(path, episode)
    return path


def damage(path, kind: str, rng: np.random.Generator) -> None:
    """Apply one kind of damage to an episode file in place."""
    if kind.startswith("truncate"):
        data = path.read_bytes()
        path.write_bytes(data[: int(len(data) * float(kind.split(":")[1]))])
        return
    if kind == "fuzz":
        data = bytearray(path.read_bytes())
        for i in rng.integers(0, len(data), 400):
            data[i] = rng.integers(0, 256)
        path.write_bytes(bytes(data))
        return
    with h5py.File(path, "r+") as f:
        if kind == "missing":
            del f["obs/wrench"]
        elif kind == "nan":
            f["obs/state"][3, 2] = np.nan
        elif kind == "clock":
            f["time/frame"][5] = f["time/frame"][4]
        elif kind == "ratio":
            del f["time/wrench"]
            f["time/wrench"] = np.arange(90) / 120
        elif kind == "shape":
            del f["obs/state"]
            f["obs/state"] = np.zeros((24, 5), np.float32)
        elif kind == "json":
            f.attrs["events"] = "{not json"
        elif kind == "dtype":
            data = f["action"][()]
            del f["action"]
            f["action"] = data.astype(np.float64)
        elif kind == "version":
            f.attrs["schema_version"] = 7


KINDS = ["truncate:0.1", "truncate:0.3", "truncate:0.5", "truncate:0.7", "truncate:0.9", "truncate:0.99",
         "fuzz", "fuzz", "fuzz", "fuzz", "missing", "nan", "clock", "ratio", "shape", "json", "dtype", "version",
         "truncate:0.02", "fuzz"]


def test_a_clean_file_is_clean(tmp_path):
    assert validate_file(make_file(tmp_path / "ok.h5")) == []


def test_twenty_damaged_files_are_each_reported_never_raised(tmp_path, capsys):
    folder = tmp_path / "broken"
    folder.mkdir()
    rng = np.random.default_rng(0)
    for i, kind in enumerate(KINDS):
        damage(make_file(folder / f"ep_{i:02d}.h5"), kind, rng)
    files, problems, _ = validate_path(folder)
    assert len(files) == 20
    reported = {p.file for p in problems}
    missed = [f.name for f in files if str(f) not in reported]
    assert not missed, f"damage not reported in {missed}"
    code, out, err = run(capsys, "validate", str(folder), "--json")
    report = json.loads(out)
    assert code == 1 and report["clean"] is False and report["files"] == 20 and "Traceback" not in err


def test_manifest_mismatch_is_reported(tmp_path):
    folder = tmp_path / "d"
    (folder / "episodes").mkdir(parents=True)
    make_file(folder / "episodes" / "episode_000000.h5")
    manifest = Manifest(task="wiping", setting="-", preset="test", rgb=True, base_seed=0, task_spec={}, sim={},
                        episodes=[EpisodeEntry("episodes/episode_000001.h5", 1, True, 1.0, 24, 0.8)])
    manifest.save(folder)
    _, problems, _ = validate_path(folder)
    messages = " ".join(p.message for p in problems)
    assert "not on disk" in messages and "does not list episodes/episode_000000.h5" in messages
    (folder / "dataset.json").write_text(json.dumps({"episodes": [{"file": "episodes/episode_000001.h5"}]}))
    _, problems, _ = validate_path(folder)            # what every command refuses, validate reports
    assert [p.message for p in problems] == ["not a valid dataset manifest (it lacks task, setting, preset, rgb, "
                                             "base_seed, task_spec, sim)"]


def test_info_streams_statistics_match_numpy(tmp_path):
    folder = tmp_path / "d"
    folder.mkdir()
    episodes = []
    for seed in range(3):
        path = make_file(folder / f"e{seed}.h5")
        with h5py.File(path, "r+") as f:
            f["obs/wrench"][:] = np.random.default_rng(seed).normal(seed, 1.0, (96, 6))
            f.attrs["seed"] = seed
            episodes.append(f["obs/wrench"][()])
    info = dataset_info(folder).as_dict()
    stacked = np.concatenate(episodes)
    stats = info["streams"]["obs/wrench"]
    np.testing.assert_allclose(stats["mean"], stacked.mean(0), rtol=1e-6)
    np.testing.assert_allclose(stats["std"], stacked.std(0), rtol=1e-6)
    np.testing.assert_allclose(stats["max"], stacked.max(0), rtol=1e-6)
    assert info["episodes"] == 3 and info["frames"] == 72 and info["success_rate"] == 1.0


def test_info_on_a_damaged_dataset_is_one_line(tmp_path, capsys):
    folder = tmp_path / "d"
    folder.mkdir()
    damage(make_file(folder / "e.h5"), "truncate:0.5", np.random.default_rng(0))
    code, _, err = run(capsys, "info", str(folder))
    assert code == 2 and len(err.strip().splitlines()) == 1 and "tfs validate" in err


@pytest.mark.parametrize("kind", ["nan", "clock"])
def test_validate_names_the_check(tmp_path, kind):
    path = make_file(tmp_path / "e.h5")
    damage(path, kind, np.random.default_rng(0))
    checks = {p.check for p in validate_file(path)}
    assert {"nan": "finite", "clock": "timestamps"}[kind] in checks
    shutil.rmtree(tmp_path)


def test_view_writes_a_video_and_a_contact_sheet(tmp_path, capsys):
    import cv2

    path = make_file(tmp_path / "e.h5")
    code, out, _ = run(capsys, "view", str(path), "--out", str(tmp_path / "e.mp4"))
    assert code == 0 and "24 frames" in " ".join(out.split())
    video = cv2.VideoCapture(str(tmp_path / "e.mp4"))
    assert int(video.get(cv2.CAP_PROP_FRAME_COUNT)) == 24
    ok, frame = video.read()
    assert ok and frame.std() > 10                     # a real picture, not a blank frame
    assert run(capsys, "view", str(path), "--png", "--out", str(tmp_path / "e.png"))[0] == 0
    sheet = cv2.imread(str(tmp_path / "e.png"))
    assert sheet is not None and sheet.shape[0] > 200
    assert run(capsys, "view", str(path), "--out", str(tmp_path / "e.gif"))[0] == 2
    assert not list(tmp_path.glob(".*tmp*"))


def test_image_statistics_are_exact(tmp_path):
    folder = tmp_path / "d"
    folder.mkdir()
    path = make_file(folder / "e.h5")
    with h5py.File(path) as f:
        rgb = f["obs/rgb"][()].reshape(-1, 3).astype(np.float64)
    stats = dataset_info(folder).as_dict()["streams"]["obs/rgb"]
    np.testing.assert_allclose(stats["mean"], rgb.mean(0), rtol=1e-9)
    np.testing.assert_allclose(stats["std"], rgb.std(0), rtol=1e-9)
    assert stats["min"] == rgb.min(0).tolist() and stats["max"] == rgb.max(0).tolist()
