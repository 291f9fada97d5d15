"""robomimic and zarr exports: the structure their tools expect."""

import json

import h5py
import numpy as np
import zarr

from tests.data.test_store import datasets  # noqa: F401  (fixture)
from tests.helpers import run
from tfs_cli.data.export import export_robomimic
from tfs_cli.data.store import episode_files


def test_robomimic_structure(datasets, tmp_path):  # noqa: F811
    out = tmp_path / "demo.hdf5"
    summary = export_robomimic(datasets, out, valid_ratio=0.25, seed=1)
    assert summary == {"demos": 8, "samples": 8 * 24, "valid": 2}
    with h5py.File(out) as f:
        data = f["data"]
        demos = sorted(data.keys(), key=lambda k: int(k.split("_")[1]))
        assert demos == [f"demo_{i}" for i in range(8)]                        # robomimic's demo_<int>
        assert data.attrs["total"] == sum(data[d].attrs["num_samples"] for d in demos)
        env = json.loads(data.attrs["env_args"])
        assert {"env_name", "type", "env_kwargs"} <= set(env)
        scale = json.loads(data.attrs["action_scale"])
        for d in demos:
            n = data[d].attrs["num_samples"]
            actions = data[d]["actions"][()]
            assert actions.shape == (n, 7) and actions.min() >= -1 - 1e-6 and actions.max() <= 1 + 1e-6
            assert data[d]["rewards"].shape == (n,) and data[d]["dones"][-1] == 1 and data[d]["states"].shape[0] == n
            for key in ("robot0_eef_pos", "tactile", "wrench", "wrist_image"):
                assert data[d]["obs"][key].shape[0] == n
        masks = {k: [m.decode() for m in f["mask"][k][()]] for k in f["mask"]}
        assert sorted(masks["train"] + masks["valid"]) == sorted(demos) and len(masks["valid"]) == 2
        # the scaling inverts to the original actions
        first = next(iter(episode_files(datasets[0])))
        with h5py.File(first) as ep:
            original = ep["action"][()]
        low, high = np.array(scale["min"]), np.array(scale["max"])
        np.testing.assert_allclose((data["demo_0"]["actions"][()] + 1) / 2 * (high - low) + low, original, atol=1e-5)


def test_zarr_replay_buffer(datasets, tmp_path, capsys):  # noqa: F811
    out = tmp_path / "buffer.zarr"
    code, _, _ = run(capsys, "convert", *map(str, datasets), "--to", "zarr", "--out", str(out))
    assert code == 0
    root = zarr.open_group(str(out), mode="r")
    ends = root["meta/episode_ends"][:]
    np.testing.assert_array_equal(ends, np.arange(1, 9) * 24)
    for key in ("img", "state", "action", "tactile", "wrench"):
        assert root["data"][key].shape[0] == ends[-1]
    assert root["data/wrench"].shape[1:] == (4, 6) and root["data/img"].dtype == np.uint8
    assert not list(tmp_path.glob(".*tmp*"))


def test_lerobot_v3_layout(datasets, tmp_path, capsys):  # noqa: F811
    import cv2
    import pandas as pd
    import pyarrow.parquet as pq

    out = tmp_path / "lerobot"
    assert run(capsys, "convert", *map(str, datasets), "--to", "lerobot", "--out", str(out))[0] == 0
    info = json.loads((out / "meta" / "info.json").read_text())
    assert info["codebase_version"] == "v3.0" and info["fps"] == 30 and info["total_episodes"] == 8
    assert info["total_frames"] == 8 * 24 and info["splits"] == {"train": "0:8"}
    for key in ("chunks_size", "data_files_size_in_mb", "video_files_size_in_mb", "data_path", "video_path"):
        assert key in info
    features = info["features"]
    assert features["observation.images.wrist"]["dtype"] == "video"
    assert features["observation.images.wrist"]["names"] == ["height", "width", "channels"]
    assert features["observation.tactile"]["shape"] == [2, 35, 20, 3]
    assert features["observation.wrench"]["shape"] == [4, 6]
    assert all("/" not in name for f in features.values() for name in (f["names"] or []))
    table = pq.read_table(out / "data" / "chunk-000" / "file-000.parquet")
    for column in ("timestamp", "frame_index", "episode_index", "index", "task_index", "observation.state",
                   "observation.tactile", "observation.wrench", "action"):
        assert column in table.column_names
    first = sorted((datasets[0] / "episodes").glob("*.h5"))[0]
    with h5py.File(first) as f:
        wrench = f["obs/wrench"][()].reshape(-1, 4, 6)
    np.testing.assert_allclose(np.array(table.column("observation.wrench")[3].as_py()), wrench[3], rtol=1e-6)
    assert np.array(table.column("observation.tactile")[0].as_py()).shape == (2, 35, 20, 3)
    tasks = pd.read_parquet(out / "meta" / "tasks.parquet")
    assert tasks.index.name == "task" and "task_index" in tasks.columns
    episodes = pd.read_parquet(out / "meta" / "episodes" / "chunk-000" / "file-000.parquet")
    assert list(episodes["dataset_to_index"] - episodes["dataset_from_index"]) == [24] * 8
    assert "videos/observation.images.wrist/from_timestamp" in episodes.columns
    stats = json.loads((out / "meta" / "stats.json").read_text())
    assert set(stats["action"]) >= {"min", "max", "mean", "std", "count", "q01", "q10", "q50", "q90", "q99"}
    assert np.array(stats["observation.images.wrist"]["mean"]).shape == (3, 1, 1)
    video = cv2.VideoCapture(str(out / "videos" / "observation.images.wrist" / "chunk-000" / "file-000.mp4"))
    assert int(video.get(cv2.CAP_PROP_FRAME_COUNT)) == 8 * 24


def test_a_new_format_is_its_writer_module_and_one_registration_line(datasets, tmp_path, capsys, monkeypatch):  # noqa: F811
    """docs/data.md's recipe: a writer module of its own and one entry in FORMATS, nothing in the CLI."""
    from tfs_cli.data.convert import FORMATS, Format

    plugin = tmp_path / "plugin"
    plugin.mkdir()
    (plugin / "frame_counts.py").write_text(
        "import h5py\n"
        "from tfs_cli.data.store import episode_files\n\n"
        "def export_counts(sources, out, progress=None):\n"
        "    files = [p for s in sources for p in episode_files(s)]\n"
        "    out.write_text(''.join(f\"{h5py.File(p)['action'].shape[0]}\\n\" for p in files))\n"
        "    return {'episodes': len(files)}\n")
    monkeypatch.syspath_prepend(str(plugin))
    monkeypatch.setitem(FORMATS, "counts", Format("frame_counts:export_counts", ".txt", folder=False, split=False))
    code, out, err = run(capsys, "convert", *map(str, datasets), "--to", "counts", "--out", str(tmp_path / "n.txt"))
    assert code == 0, err
    assert (tmp_path / "n.txt").read_text().split() == ["24"] * 8 and "8 episodes" in out
    code, _, err = run(capsys, "convert", *map(str, datasets), "--to", "counts", "--out", str(tmp_path / "n.csv"))
    assert code != 0 and "must end in .txt" in err
