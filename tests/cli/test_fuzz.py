"""Property-based fuzzing of what users hand the commands: dataset manifests, `--map` files,
presets and `--set` values. Every generated input must give success or exit code 2 with one
`error:` line (never a traceback or another exception), and no file outside the command's
output may change."""

from __future__ import annotations

import hashlib
import json
import shutil
import tempfile
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.data.test_import import MAPPING, foreign_file
from tests.helpers import run
from tfs_cli.cli.app import main
from tfs_cli.config import load_preset

FUZZ = settings(max_examples=30, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])

scalars = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6), st.floats(allow_nan=True, allow_infinity=True),
                    st.text(max_size=8))
values = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                       st.dictionaries(st.text(max_size=6), inner, max_size=3)),
                      max_leaves=6)


def tree_digest(root: Path) -> dict[str, str]:
    """sha256 of every file under `root` (hidden ones included), by relative path."""
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*")) if p.is_file()}


def assert_clean_exit(code: int, err: str, allowed: tuple[int, ...] = (0,)) -> None:
    """Success (or an `allowed` code), or exit 2 with exactly one error line; no traceback."""
    assert "Traceback" not in err, err
    assert code in (*allowed, 2), (code, err)
    if code == 2:
        errors = [line for line in err.splitlines() if line.startswith("error:")]
        assert len(errors) == 1 and len(err.strip().splitlines()) == len(errors) + err.count("warning:"), err


def flat_keys(tree: dict, prefix: str = "") -> list[str]:
    keys = []
    for key, value in tree.items():
        keys += flat_keys(value, f"{prefix}{key}.") if isinstance(value, dict) else [f"{prefix}{key}"]
    return keys


PRESET_KEYS = flat_keys(load_preset("test"))


def mutate(tree: dict, path: list[str], action: str, value) -> dict:
    """`tree` with the key at `path` replaced by `value`, deleted, or given an unknown sibling."""
    tree = json.loads(json.dumps(tree))
    node = tree
    for key in path[:-1]:
        node = node[key]
    if action == "replace":
        node[path[-1]] = value
    elif action == "delete":
        node.pop(path[-1], None)
    else:
        node["unknown_key"] = value
    return tree


def paths_of(tree, prefix=()) -> list[list[str]]:
    found = []
    if isinstance(tree, dict):
        for key, value in tree.items():
            found.append([*prefix, key])
            found += paths_of(value, (*prefix, key))
    return found


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    """A dataset folder with one real episode (primitives, test preset, no RGB)."""
    root = tmp_path_factory.mktemp("fuzz") / "base"
    main(["collect", "--task", "primitives", "--episodes", "1", "--preset", "test", "--no-rgb", "--out", str(root)])
    return root


manifest_edits = st.one_of(
    st.tuples(st.just("text"), st.text(max_size=40)),
    st.tuples(st.just("json"), values),
    st.tuples(st.sampled_from(["replace", "delete", "unknown"]), st.integers(0, 10**6), values),
)


def edited_manifest(base: dict, edit: tuple) -> str:
    if edit[0] == "text":
        return edit[1]
    if edit[0] == "json":
        return json.dumps(edit[1])
    paths = paths_of(base)
    return json.dumps(mutate(base, paths[edit[1] % len(paths)], edit[0], edit[2]))


@FUZZ
@given(edit=manifest_edits, command=st.sampled_from(["validate", "info", "convert", "merge", "split"]))
def test_fuzzed_manifests(dataset, tmp_path, capsys, edit, command):
    work = Path(tempfile.mkdtemp(dir=tmp_path))
    folder = work / "data"
    shutil.copytree(dataset, folder)
    base = json.loads((dataset / "dataset.json").read_text())
    (folder / "dataset.json").write_text(edited_manifest(base, edit))
    before = tree_digest(folder)
    argv = {"validate": ["validate", str(folder)], "info": ["info", str(folder)],
            "convert": ["convert", str(folder), "--to", "store", "--out", str(work / "store.h5")],
            "merge": ["dataset", "merge", str(folder), "--out", str(work / "merged")],
            "split": ["dataset", "split", str(folder), "--valid-ratio", "0.5"]}[command]
    code, _, err = run(capsys, *argv)
    assert_clean_exit(code, err, allowed=(0, 1) if command == "validate" else (0,))
    after = tree_digest(folder)
    if command == "split" and code == 0:             # split's output is its own manifest
        before.pop("dataset.json"), after.pop("dataset.json")
    assert after == before
    if code != 0:
        assert not (work / "store.h5").exists() and not (work / "merged").exists()


@pytest.fixture(scope="module")
def raw_folder(tmp_path_factory):
    raw = tmp_path_factory.mktemp("fuzz_raw") / "raw"
    raw.mkdir()
    foreign_file(raw / "take_0.hdf5", 1_700_000_000_000_000_000, seconds=1.0)
    return raw


@FUZZ
@given(action=st.sampled_from(["replace", "delete", "unknown"]), index=st.integers(0, 10**6), value=values)
def test_fuzzed_mapping_files(raw_folder, tmp_path, capsys, action, index, value):
    work = Path(tempfile.mkdtemp(dir=tmp_path))
    base = yaml.safe_load(MAPPING.read_text())
    paths = paths_of(base)
    mapping = work / "map.yaml"
    mapping.write_text(yaml.safe_dump(mutate(base, paths[index % len(paths)], action, value)))
    before = tree_digest(raw_folder)
    code, _, err = run(capsys, "convert", str(raw_folder), "--from", "hdf5", "--map", str(mapping),
                       "--out", str(work / "real"))
    assert_clean_exit(code, err)
    assert tree_digest(raw_folder) == before
    if code != 0:
        assert not (work / "real").exists()


def train_on_missing_store(capsys, work: Path, *extra: str) -> tuple[int, str]:
    """`tfs train policy` on a store that does not exist: a valid preset ends in the missing store's
    error line, an invalid one in its own; both exit 2 and write nothing."""
    code, _, err = run(capsys, "train", "policy", "--method", "dp", "--task", "wiping", "--data",
                       str(work / "missing.h5"), "--out", str(work / "run"), *extra)
    return code, err


@FUZZ
@given(key=st.one_of(st.sampled_from(PRESET_KEYS), st.text(max_size=12)),
       value=st.one_of(st.text(max_size=12), values.map(lambda v: yaml.safe_dump(v, default_flow_style=True).strip())))
def test_fuzzed_set_values(tmp_path, capsys, key, value):
    work = Path(tempfile.mkdtemp(dir=tmp_path))
    code, err = train_on_missing_store(capsys, work, "--preset", "test", "--set", f"{key}={value}")
    assert_clean_exit(code, err, allowed=())
    assert list(work.iterdir()) == []


@FUZZ
@given(base=st.one_of(st.sampled_from(["test", "cpu", "self"]), values), key=st.sampled_from(PRESET_KEYS),
       value=values, binary=st.one_of(st.none(), st.binary(min_size=1, max_size=40)))
def test_fuzzed_presets(tmp_path, capsys, base, key, value, binary):
    work = Path(tempfile.mkdtemp(dir=tmp_path))
    preset = work / "preset.yaml"
    if binary is not None:
        preset.write_bytes(binary)
    else:
        tree: dict = {"base": str(preset) if base == "self" else base}
        node = tree
        *parents, leaf = key.split(".")
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = value
        preset.write_text(yaml.safe_dump(tree))
    before = tree_digest(work)
    code, err = train_on_missing_store(capsys, work, "--preset", str(preset))
    assert_clean_exit(code, err, allowed=())
    assert tree_digest(work) == before and not (work / "run").exists()
