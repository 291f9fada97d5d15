"""Reliability of `tfs convert --from hdf5` and of the converters' outputs: idempotent re-runs keyed by
each source file's identity (path and sha256), no stale temporaries, one line for a bad mapping
or an output that cannot be written, and nothing created by a failed command."""

import hashlib
import json
import shutil
from pathlib import Path

import h5py
import pytest
import yaml

from tests.data.test_import import MAPPING, foreign_file
from tests.helpers import locked_folder, run
from tfs_cli.data.episode import read_attrs

START = 1_700_000_000_000_000_000          # ns


def _import(capsys, raw: Path, out: Path, mapping: Path = MAPPING):
    return run(capsys, "convert", str(raw), "--from", "hdf5", "--map", str(mapping), "--out", str(out))


def _takes(folder: Path, *names: str, seconds: float = 1.0) -> Path:
    folder.mkdir(exist_ok=True)
    for i, name in enumerate(names):
        foreign_file(folder / f"{name}.hdf5", START + sum(map(ord, name)) * 10**9 + i, seconds)
    return folder


def _sources(out: Path) -> list[str]:
    """The source file names of the episodes of `out`, in file order."""
    return [Path(read_attrs(p)["source_file"]).name for p in sorted((out / "episodes").glob("episode_*.h5"))]


def _one_line(code: int, err: str, *words: str) -> None:
    assert code == 2 and err.startswith("error:") and len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err and all(w in err for w in words), err


def _valid(capsys, out: Path) -> None:
    code, text, err = run(capsys, "validate", str(out))
    assert code == 0, text + err


# 1. idempotent import keyed by the source file's identity


def test_a_new_file_sorted_first_is_imported_and_none_twice(tmp_path, capsys):
    raw, out = _takes(tmp_path / "raw", "b", "c"), tmp_path / "real"
    assert _import(capsys, raw, out)[0] == 0
    first = {p.name: p.read_bytes() for p in (out / "episodes").glob("*.h5")}
    _takes(raw, "a")
    code, text, err = _import(capsys, raw, out)
    assert code == 0, err
    assert "1 new" in text
    assert sorted(_sources(out)) == ["a.hdf5", "b.hdf5", "c.hdf5"]
    assert all((out / "episodes" / name).read_bytes() == data for name, data in first.items())   # untouched
    for path in (out / "episodes").glob("*.h5"):
        attrs = read_attrs(path)
        assert attrs["source_sha256"] == hashlib.sha256(Path(attrs["source_file"]).read_bytes()).hexdigest()
    seeds = [e["seed"] for e in json.loads((out / "dataset.json").read_text())["episodes"]]
    assert sorted(seeds) == [0, 1, 2]
    _valid(capsys, out)
    manifest = (out / "dataset.json").read_bytes()
    code, text, _ = _import(capsys, raw, out)                                          # nothing new: no change
    assert code == 0 and "0 new" in text and (out / "dataset.json").read_bytes() == manifest


def test_a_renamed_or_copied_source_is_not_imported_again(tmp_path, capsys):
    raw, out = _takes(tmp_path / "raw", "b"), tmp_path / "real"
    assert _import(capsys, raw, out)[0] == 0
    shutil.copy(raw / "b.hdf5", raw / "b_copy.hdf5")
    moved = tmp_path / "moved"
    raw.rename(moved)
    code, text, err = _import(capsys, moved, out)
    assert code == 0 and "0 new" in text, err
    assert _sources(out) == ["b.hdf5"]


def test_a_changed_source_is_refused_in_one_line(tmp_path, capsys):
    raw, out = _takes(tmp_path / "raw", "b", "c"), tmp_path / "real"
    assert _import(capsys, raw, out)[0] == 0
    before = {p.name: p.stat().st_mtime_ns for p in (out / "episodes").glob("*.h5")}
    foreign_file(raw / "c.hdf5", START + 5 * 10**9, 1.0)                          # re-recorded under the same name
    _takes(raw, "a")
    code, _, err = _import(capsys, raw, out)
    _one_line(code, err, "c.hdf5", "changed", "dataset drop", "--index 1")
    assert {p.name: p.stat().st_mtime_ns for p in (out / "episodes").glob("*.h5")} == before   # nothing written
    assert run(capsys, "dataset", "drop", str(out), "--index", "1")[0] == 0           # the fix it names
    assert _import(capsys, raw, out)[0] == 0
    assert sorted(_sources(out)) == ["a.hdf5", "b.hdf5", "c.hdf5"]
    _valid(capsys, out)


def test_an_episode_the_manifest_misses_is_listed_not_imported_again(tmp_path, capsys):
    raw, out = _takes(tmp_path / "raw", "b", "c"), tmp_path / "real"
    assert _import(capsys, raw, out)[0] == 0
    manifest = json.loads((out / "dataset.json").read_text())
    manifest["episodes"] = manifest["episodes"][:1]                         # killed between the two renames
    (out / "dataset.json").write_text(json.dumps(manifest))
    _takes(raw, "a")
    assert _import(capsys, raw, out)[0] == 0
    assert sorted(_sources(out)) == ["a.hdf5", "b.hdf5", "c.hdf5"]
    _valid(capsys, out)


# 2. stale temporaries of a killed import


def test_a_killed_imports_temporaries_are_cleaned(tmp_path, capsys):
    raw, out = _takes(tmp_path / "raw", "b"), tmp_path / "real"
    assert _import(capsys, raw, out)[0] == 0
    episode = out / "episodes" / "episode_000000.h5"
    stale = [out / "episodes" / ".episode_000001.h5.k1ll3d.tmp.h5", out / ".dataset.json.k1ll3d.tmp.json"]
    stale[0].write_bytes(episode.read_bytes()[:5000])                       # half-written at the kill
    stale[1].write_text("{")
    _takes(raw, "c")
    assert _import(capsys, raw, out)[0] == 0
    assert not any(p.exists() for p in stale)
    _valid(capsys, out)


# 3. the mapping file, checked whole before anything is created


def _edit(mapping: dict, path: str, value) -> dict:
    """`mapping` with the dotted key `path` set to `value` (removed for ...)."""
    *parents, last = path.split(".")
    node = mapping
    for key in parents:
        node = node[key]
    if value is ...:
        del node[last]
    else:
        node[last] = value
    return mapping


BAD_MAPPINGS = {
    "streams: 5": (("streams", 5), "streams"),
    "empty streams": (("streams", {}), "streams"),
    "no task": (("task", ...), "task"),
    "time_unit: abc": (("time_unit", "abc"), "time_unit"),
    "time_unit: .nan": (("time_unit", float("nan")), "time_unit"),
    "time_unit: 0": (("time_unit", 0), "time_unit"),
    "files: 5": (("files", 5), "files"),
    "scale: x": (("streams.tactile.scale", "x"), "streams.tactile.scale"),
    "no wrench": (("streams.wrench", ...), "wrench"),
    "stream not a mapping": (("streams.state", "robot/tcp_state"), "streams.state"),
    "no time key": (("streams.action.time", ...), "streams.action.time"),
    "key: 5": (("streams.wrench.key", 5), "streams.wrench.key"),
    "three tactile keys": (("streams.tactile.keys", ["a", "b", "c"]), "streams.tactile.keys"),
    "names not a list": (("streams.state.names", "ee_pos_x"), "streams.state.names"),
    "unknown top-level key": (("stream", {}), "'stream'"),
    "unknown stream": (("streams.tactle", {"key": "x", "time": "t"}), "'streams.tactle'"),
    "unknown stream key": (("streams.wrench.keyy", "x"), "'streams.wrench.keyy'"),
    "unknown attribute": (("attributes.sucess", "success"), "'attributes.sucess'"),
    "attributes: 5": (("attributes", 5), "attributes"),
}


@pytest.mark.parametrize("case", list(BAD_MAPPINGS))
def test_a_bad_mapping_is_one_line_naming_the_key(tmp_path, capsys, case):
    (path, value), word = BAD_MAPPINGS[case]
    raw, out = _takes(tmp_path / "raw", "b"), tmp_path / "real"
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(_edit(yaml.safe_load(MAPPING.read_text()), path, value)))
    code, _, err = _import(capsys, raw, out, bad)
    _one_line(code, err, word)
    assert not out.exists()


@pytest.mark.parametrize("text", ["- task: x\n", "just text\n", b"\x89HDF\r\n\x1a\n\xff\xfe"])
def test_a_mapping_that_is_no_yaml_mapping_is_one_line(tmp_path, capsys, text):
    raw, out = _takes(tmp_path / "raw", "b"), tmp_path / "real"
    bad = tmp_path / "bad.yaml"
    bad.write_bytes(text if isinstance(text, bytes) else text.encode())
    code, _, err = _import(capsys, raw, out, bad)
    _one_line(code, err, str(bad))
    assert not out.exists()


def _scalar_state(raw: Path) -> str:
    with h5py.File(raw / "b.hdf5", "a") as f:
        f["robot/scalar"] = 5.0
    return "streams.state.key=robot/scalar"


def _narrow_wrench(raw: Path) -> str:
    with h5py.File(raw / "b.hdf5", "a") as f:
        f["ft/force"] = f["ft/wrench"][:, :3]
    return "streams.wrench.key=ft/force"


def _group_as_time(raw: Path) -> str:
    return "streams.action.time=robot"


def _not_hdf5(raw: Path) -> str:
    (raw / "a.hdf5").write_bytes(b"not an HDF5 file")
    return ""


BAD_SOURCES = {"scalar stream": (_scalar_state, "'robot/scalar'"), "narrow wrench": (_narrow_wrench, "(N, 6)"),
               "group as timestamps": (_group_as_time, "'robot'"), "not HDF5": (_not_hdf5, "a.hdf5")}


@pytest.mark.parametrize("case", list(BAD_SOURCES))
def test_a_source_file_that_does_not_fit_the_mapping_is_one_line(tmp_path, capsys, case):
    spoil, word = BAD_SOURCES[case]
    raw, out = _takes(tmp_path / "raw", "b"), tmp_path / "real"
    mapping = yaml.safe_load(MAPPING.read_text())
    change = spoil(raw)
    if change:
        key, value = change.split("=")
        _edit(mapping, key, value)
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(mapping))
    code, _, err = _import(capsys, raw, out, bad)
    _one_line(code, err, word)
    assert not out.exists()


# 4. an output that cannot be written


TARGETS = {"import": (), "lerobot": ("--to", "lerobot"), "robomimic": ("--to", "robomimic"), "zarr": ("--to", "zarr")}
SUFFIX = {"import": "", "lerobot": "", "robomimic": ".hdf5", "zarr": ".zarr"}


def _convert(capsys, tmp_path: Path, target: str, out: Path):
    raw = _takes(tmp_path / "raw", "b")
    if target == "import":
        return _import(capsys, raw, out)
    data = tmp_path / "real"
    if not data.exists():
        assert _import(capsys, raw, data)[0] == 0
    return run(capsys, "convert", str(data), *TARGETS[target], "--out", str(out))


@pytest.mark.parametrize("target", list(TARGETS))
def test_an_out_under_a_file_is_one_line(tmp_path, capsys, target):
    blocker = tmp_path / "notes.txt"
    blocker.write_text("a file")
    code, _, err = _convert(capsys, tmp_path, target, blocker / "sub" / f"out{SUFFIX[target]}")
    _one_line(code, err, str(blocker), "--out")
    assert blocker.read_text() == "a file"


@pytest.mark.parametrize("target", list(TARGETS))
def test_an_out_of_the_wrong_kind_is_one_line(tmp_path, capsys, target):
    out = tmp_path / f"taken{SUFFIX[target]}"
    out.mkdir() if target == "robomimic" else out.write_text("a file")
    code, _, err = _convert(capsys, tmp_path, target, out)
    _one_line(code, err, str(out), "--out")


@pytest.mark.parametrize("target", list(TARGETS))
def test_an_out_in_a_read_only_folder_is_one_line(tmp_path, capsys, target):
    with locked_folder(tmp_path / "locked") as locked:
        code, _, err = _convert(capsys, tmp_path, target, locked / f"out{SUFFIX[target]}")
        _one_line(code, err, str(locked), "--out")
        assert list(locked.iterdir()) == []


def test_an_unreadable_episode_in_out_is_reported_and_left_alone(tmp_path, capsys):
    raw, out = _takes(tmp_path / "raw", "b"), tmp_path / "real"
    assert _import(capsys, raw, out)[0] == 0
    damaged = out / "episodes" / "episode_000007.h5"
    damaged.write_bytes(b"\x00" * 4096)
    _takes(raw, "c")
    code, _, err = _import(capsys, raw, out)
    _one_line(code, err, str(damaged), "move it")
    assert damaged.read_bytes() == b"\x00" * 4096
    assert sorted(p.name for p in (out / "episodes").iterdir()) == ["episode_000000.h5", "episode_000007.h5"]


def test_a_killed_robomimic_exports_temporary_is_cleaned(tmp_path, capsys):
    out = tmp_path / "demo.hdf5"
    stale = tmp_path / ".demo.hdf5.k1ll3d.tmp.hdf5"
    stale.write_bytes(b"half")
    code, _, err = _convert(capsys, tmp_path, "robomimic", out)
    assert code == 0 and out.is_file() and not stale.exists(), err
