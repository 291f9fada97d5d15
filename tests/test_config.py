import pytest

from tfs_cli.config import load_preset, parse_override
from tfs_cli.errors import TfsError


def test_presets_share_the_schema():
    cpu, test, paper = (load_preset(name) for name in ("cpu", "test", "paper"))
    assert cpu["sim"]["rates"] == {"physics_hz": 600, "wrench_hz": 120, "frame_hz": 30}
    assert test.keys() == cpu.keys() == paper.keys()
    assert paper["render"]["width"] > cpu["render"]["width"] > test["render"]["width"]


def test_override_sets_a_nested_value():
    cfg = load_preset("cpu", ["sim.camera.width=128", "sim.tactile.latency_frames=2"])
    assert cfg["sim"]["camera"]["width"] == 128
    assert cfg["sim"]["tactile"]["latency_frames"] == 2
    assert parse_override("a.b=[1, 2]") == {"a": {"b": [1, 2]}}


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("sim.camera.colour=1", "unknown preset key 'sim.camera.colour'"),
        ("sim.rates.wrench_hz=-120", "must be positive"),
        ("sim.rates.wrench_hz=100", "must nest"),
        ("sim.camera.width=wide", "expects a value like 96"),
        ("sim.camera", "must look like dotted.key=value"),
        ("policy.vision.widths=[8, 12]", "multiples of 8"),
    ],
)
def test_bad_overrides_name_the_problem(override, message):
    with pytest.raises(TfsError, match=message):
        load_preset("cpu", [override])


def test_unknown_preset_lists_the_valid_ones():
    with pytest.raises(TfsError, match="test, quick, cpu, paper"):
        load_preset("fast")


def test_user_yaml_preset(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text("base: test\nsim:\n  camera:\n    width: 64\n")
    cfg = load_preset(str(path))
    assert cfg["sim"]["camera"]["width"] == 64
    assert cfg["render"]["width"] == load_preset("test")["render"]["width"]
