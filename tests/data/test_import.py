"""Importing foreign HDF5 episodes by a mapping: resampling, validation, resume."""

from pathlib import Path

import h5py
import numpy as np

from tests.helpers import run
from tfs_cli.data.episode import SCHEMA_VERSION, read_episode
from tfs_cli.data.validate import validate_path

MAPPING = Path(__file__).parents[2] / "examples" / "real_xarm_mapping.yaml"


def foreign_file(path: Path, start_ns: int, seconds: float = 3.0) -> None:
    """A file as a real rig might write it: ns clocks, one rate per stream, per-finger tactile keys."""
    rng = np.random.default_rng(start_ns % 1000)

    def clock(hz: float, offset: float) -> np.ndarray:
        return (start_ns + (offset + np.arange(int(seconds * hz)) / hz) * 1e9).astype(np.int64)

    with h5py.File(path, "w") as f:
        t = clock(15, 0.02)
        f["camera/wrist/stamp"] = t
        f["camera/wrist/color"] = rng.integers(0, 255, (len(t), 48, 64, 3), dtype=np.uint8)
        t = clock(25, 0.0)
        f["xense/stamp"] = t
        f["xense/left/displacement"] = np.full((len(t), 35, 20, 3), 0.1, np.float32) * np.arange(len(t))[:, None, None, None]
        f["xense/right/displacement"] = -f["xense/left/displacement"][()]
        t = clock(200, 0.01)
        f["ft/stamp"] = t
        seconds_since = (t - start_ns) / 1e9
        f["ft/wrench"] = np.stack([seconds_since * k for k in range(1, 7)], 1)        # linear in time
        t = clock(50, 0.005)
        f["robot/stamp"] = t
        f["robot/tcp_state"] = rng.normal(size=(len(t), 10))
        f["robot/action"] = rng.normal(size=(len(t), 7)) * 0.01
        f.attrs["success"] = True


def test_import_resamples_validates_and_resumes(tmp_path, capsys):
    raw = tmp_path / "raw"
    raw.mkdir()
    for i, start in enumerate((1_700_000_000_000_000_000, 1_700_000_100_000_000_000)):
        foreign_file(raw / f"take_{i}.hdf5", start)
    out = tmp_path / "real"
    code, out_text, err = run(capsys, "convert", str(raw), "--from", "hdf5", "--map", str(MAPPING), "--out", str(out))
    assert code == 0, err
    files, problems, schemas = validate_path(out)
    assert len(files) == 2 and problems == [] and schemas == {SCHEMA_VERSION: 2}
    episode = read_episode(files[0])
    arrays = episode.arrays
    frames = episode.frames
    # every stream covers 0.02 s (the camera's first image) to 2.953 s (its last): 89 frames at 30 Hz
    assert frames == 89
    assert arrays["obs/wrench"].shape == (4 * frames, 6) and arrays["obs/rgb"].shape[1:] == (48, 64, 3)
    np.testing.assert_allclose(np.diff(arrays["time/wrench"]), 1 / 120, atol=1e-9)
    # the wrench was linear in time: interpolation on the 120 Hz clock is exact
    start = 0.02                                                   # the latest first sample (camera)
    np.testing.assert_allclose(arrays["obs/wrench"][:, 2], 3 * (start + arrays["time/wrench"]), rtol=1e-5)
    # tactile holds the latest sample: values are multiples of 0.1 mm, left = −right
    np.testing.assert_allclose(arrays["obs/tactile"][:, 0], -arrays["obs/tactile"][:, 1])
    np.testing.assert_allclose(np.round(arrays["obs/tactile"][:, 0, 0, 0, 0] / 0.1), arrays["obs/tactile"][:, 0, 0, 0, 0] / 0.1,
                               atol=0.02)
    assert episode.names["obs/state"][0] == "ee_pos_x" and episode.attrs["task"] == "real_wiping"
    assert episode.attrs["estimate_error"] == {}                    # no scripted demonstrator
    # resume: a third take arrives; the first two are not imported again
    foreign_file(raw / "take_2.hdf5", 1_700_000_200_000_000_000)
    before = files[0].stat().st_mtime_ns
    assert run(capsys, "convert", str(raw), "--from", "hdf5", "--map", str(MAPPING), "--out", str(out))[0] == 0
    assert len(validate_path(out)[0]) == 3 and files[0].stat().st_mtime_ns == before


def test_a_bad_mapping_is_one_line(tmp_path, capsys):
    raw = tmp_path / "raw"
    raw.mkdir()
    foreign_file(raw / "take.hdf5", 1_700_000_000_000_000_000)
    bad = tmp_path / "bad.yaml"
    bad.write_text(MAPPING.read_text().replace("ft/wrench", "ft/force_torque"))
    code, _, err = run(capsys, "convert", str(raw), "--from", "hdf5", "--map", str(bad), "--out", str(tmp_path / "o"))
    assert code == 2 and "has no 'ft/force_torque'" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()                       # nothing created by a failed import
