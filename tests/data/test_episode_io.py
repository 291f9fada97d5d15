import numpy as np
import pytest

from tfs_cli.data.episode import (
    TACTILE_SCALE_MM,
    Episode,
    decode_tactile,
    encode_tactile,
    read_attrs,
    read_episode,
    validate_arrays,
    write_episode,
)


def synthetic(frames: int = 20, rgb: bool = True) -> Episode:
    rng = np.random.default_rng(0)
    arrays = {
        "obs/tactile": rng.normal(0, 0.3, (frames, 2, 35, 20, 3)).astype(np.float32),
        "obs/wrench": rng.normal(size=(4 * frames, 6)).astype(np.float32),
        "obs/state": rng.normal(size=(frames, 17)).astype(np.float32),
        "action": rng.normal(size=(frames, 7)), "action_abs": rng.normal(size=(frames, 10)),
        "time/frame": np.arange(frames) / 30, "time/wrench": np.arange(4 * frames) / 120,
        "privileged/object_poses": rng.normal(size=(frames, 2, 7)),
        "privileged/progress": np.linspace(0, 1, frames), "privileged/stage": np.ones(frames),
    }
    if rgb:
        arrays["obs/rgb"] = rng.integers(0, 255, (frames, 16, 16, 3), dtype=np.uint8)
    attrs = {"schema_version": 1, "task": "wiping", "seed": 3, "success": True, "score": 1.0,
             "events": [{"type": "height", "time": 2.0, "magnitude": 0.01, "recovery_time": 0.5}], "sim": {"a": 1}}
    return Episode(arrays, attrs, {"obs/state": [f"s{i}" for i in range(17)]})


def test_round_trip(tmp_path):
    episode = synthetic()
    path = tmp_path / "e.h5"
    write_episode(path, episode)
    back = read_episode(path)
    for key, data in episode.arrays.items():
        if key == "obs/tactile":
            assert np.abs(back.arrays[key] - data).max() <= TACTILE_SCALE_MM / 2 + 1e-6
        else:
            np.testing.assert_allclose(back.arrays[key], data, rtol=1e-6, err_msg=key)
        assert back.arrays[key].dtype == np.dtype(__import__("tfs_cli.data.episode", fromlist=["LAYOUT"]).LAYOUT[key][0]) \
            or key == "obs/tactile"
    assert back.arrays["obs/tactile"].dtype == np.float32
    assert back.attrs["events"][0]["recovery_time"] == 0.5 and back.attrs["sim"] == {"a": 1}
    assert back.names["obs/state"][0] == "s0"
    assert read_attrs(path)["seed"] == 3


def test_tactile_codec_error_is_half_a_count():
    field = np.random.default_rng(1).normal(0, 1, (40, 2, 35, 20, 3))
    decoded = decode_tactile(encode_tactile(field), {"encoding": "delta-t zigzag uint16", "scale_mm": TACTILE_SCALE_MM})
    assert np.abs(decoded - field).max() <= TACTILE_SCALE_MM / 2 + 1e-6


@pytest.mark.parametrize(("key", "rows", "message"), [
    ("obs/wrench", 79, "not a whole multiple"),
    ("obs/state", 19, "obs/state has 19 rows"),
])
def test_validation_names_the_broken_array(key, rows, message):
    arrays = synthetic().arrays
    arrays[key] = arrays[key][:rows]
    if key == "obs/wrench":
        arrays["time/wrench"] = arrays["time/wrench"][:rows]
    with pytest.raises(ValueError, match=message):
        validate_arrays(arrays)
