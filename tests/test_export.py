"""robomimic and zarr exports: the structure their tools expect."""

import json

import h5py
import numpy as np
import zarr

from tests.test_store import datasets  # noqa: F401  (fixture)
from tests.test_validate_info import run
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
