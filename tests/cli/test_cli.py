import json

import pytest

from tests.helpers import run
from tfs_cli import __version__


def test_help_lists_every_group(capsys):
    code, out, _ = run(capsys, "--help")
    assert code == 0
    for group in ("sim", "doctor"):
        assert group in out


def test_version(capsys):
    code, out, _ = run(capsys, "--version")
    assert code == 0 and out.strip() == f"tfs {__version__}"


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["frobnicate"], "No such command 'frobnicate'"),
        (["sim", "render", "--preset", "fast"], "unknown preset 'fast'"),
        (["sim", "render", "--set", "sim.camera.colour=red"], "unknown preset key"),
        (["sim", "render", "--set", "sim.rates.frame_hz=-30"], "must be positive"),
        (["sim", "render", "--bogus"], "No such option"),
        (["sim", "render", "--out", "cell.gif"], "must end in .png or .pdf"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(capsys, argv, needle):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert len(err.strip().splitlines()) == 1, err
    assert needle in err and err.startswith("error:")
    assert "Traceback" not in err + out


def test_doctor_reports_rendering(capsys):
    code, out, _ = run(capsys, "doctor")
    assert code == 0
    for item in ("python", "torch", "mujoco", "MUJOCO_GL", "rendering", "cpu threads", "gpu"):
        assert item in out


def test_sim_render_writes_a_png(capsys, tmp_path):
    out = tmp_path / "cell.png"
    code, _, _ = run(capsys, "sim", "render", "--preset", "test", "--out", str(out), "--settle-frames", "2")
    assert code == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob(".*tmp*"))


def test_sim_probe_writes_figure_and_passing_json(capsys, tmp_path):
    code, out, _ = run(capsys, "sim", "probe", "--preset", "test", "--out", str(tmp_path))
    report = json.loads((tmp_path / "probe.json").read_text())
    assert code == 0, out
    assert (tmp_path / "probe.png").stat().st_size > 10_000
    assert len(report["checks"]) >= 12 and all(c["passed"] for c in report["checks"])
    assert report["wrench_samples"] == 4 * report["frames"]
