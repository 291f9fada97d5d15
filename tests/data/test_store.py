"""The training store: round trip against the episode files, splits, statistics."""

import numpy as np
import pytest

from tests.data.test_validate_info import make_file
from tests.helpers import run
from tfs_cli.data.episode import read_episode
from tfs_cli.data.store import TrainingStore, build_store


@pytest.fixture()
def datasets(tmp_path):
    folders = []
    for name, count in (("a", 5), ("b", 3)):
        folder = tmp_path / name / "episodes"
        folder.mkdir(parents=True)
        for i in range(count):
            path = make_file(folder / f"episode_{i:06d}.h5")
            import h5py

            with h5py.File(path, "r+") as f:
                f.attrs["seed"] = i
                f["obs/state"][:] = np.random.default_rng(i + 10 * len(folders)).normal(size=(24, 17))
        folders.append(tmp_path / name)
    return folders


def test_round_trip_equals_the_episode_files(datasets, tmp_path):
    out = tmp_path / "store.h5"
    summary = build_store(datasets, out, valid_ratio=0.25, split_seed=3)
    assert summary == {"episodes": 8, "frames": 8 * 24, "valid": 2}
    store = TrainingStore(out)
    files = [f for d in datasets for f in sorted((d / "episodes").glob("*.h5"))]
    for index, path in enumerate(files):
        episode = read_episode(path)
        for key in store.streams:
            expected = episode.arrays[key]
            if key == "obs/wrench":
                expected = expected.reshape(-1, 4, 6)
            np.testing.assert_array_equal(store.episode(key, index), expected, err_msg=f"{key} of {path.name}")
    assert len(store.split("valid")) == 2 and len(store.split("train")) == 6
    assert set(store.episodes["source"]) == {0, 1}


def test_statistics_cover_the_train_split_only(datasets, tmp_path):
    out = tmp_path / "store.h5"
    build_store(datasets, out, valid_ratio=0.25)
    store = TrainingStore(out)
    train = np.concatenate([store.episode("obs/state", i) for i in store.split("train")])
    stats = store.stats("obs/state")
    np.testing.assert_allclose(stats["mean"], train.astype(np.float64).mean(0), rtol=1e-6, atol=1e-7)
    np.testing.assert_allclose(stats["std"], train.astype(np.float64).std(0), rtol=1e-5)
    assert np.all(stats["q01"] <= stats["mean"]) and np.all(stats["mean"] <= stats["q99"])


def test_convert_cli_errors_are_one_line(tmp_path, capsys):
    code, _, err = run(capsys, "convert", str(tmp_path), "--to", "parquet", "--out", str(tmp_path / "x.h5"))
    assert code == 2 and "unknown format" in err
