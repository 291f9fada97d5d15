"""Episode schemas 1 and 2: validation, the refusal to mix them (store, merge, resume), their names."""

import json
import re

import h5py
import numpy as np
import pytest

from tests.data.test_validate_info import make_file
from tests.helpers import run
from tfs_cli.collect import CollectPlan, open_dataset
from tfs_cli.data.edit import merge
from tfs_cli.data.episode import SCHEMA_VERSION, SCHEMAS, read_attrs
from tfs_cli.data.info import dataset_info
from tfs_cli.data.manifest import EPISODES, EpisodeEntry, Manifest
from tfs_cli.data.store import TrainingStore, build_store
from tfs_cli.data.validate import validate_file, validate_path
from tfs_cli.errors import TfsError

ERROR = {"position_m": [0.002, -0.001, 0.0], "yaw_deg": 1.5}


def episode_file(path, schema: int, estimate_error=ERROR):
    """A tiny episode of `schema` (schema 2 with `estimate_error` unless it is None)."""
    make_file(path)
    with h5py.File(path, "r+") as f:
        f.attrs["schema_version"] = schema
        f.attrs.update(frames=24, duration_s=0.8, stage=0)
        if schema == 2 and estimate_error is not None:
            f.attrs["estimate_error"] = json.dumps(estimate_error)
    return path


def dataset(folder, schema: int, count: int = 2):
    """A dataset folder of `count` episodes of `schema` with a true manifest."""
    (folder / EPISODES).mkdir(parents=True)
    manifest = Manifest(task="swiping", setting="-", preset="test", rgb=True, base_seed=0, task_spec={}, sim={},
                        schema_version=schema)
    for seed in range(count):
        path = episode_file(folder / EPISODES / f"episode_{seed:06d}.h5", schema)
        manifest.episodes.append(EpisodeEntry.from_attrs(f"{EPISODES}/{path.name}", read_attrs(path)))
    manifest.save(folder)
    return folder


def test_the_schemas_are_named():
    assert SCHEMA_VERSION == 2 and tuple(SCHEMAS) == (1, 2) and SCHEMAS[2] == "task suite v2"


def test_schema_1_and_2_files_validate_as_themselves(tmp_path):
    for schema in (1, 2):
        path = episode_file(tmp_path / f"e{schema}.h5", schema)
        files, problems, schemas = validate_path(path)
        assert problems == [] and schemas == {schema: 1}


@pytest.mark.parametrize(("value", "message"), [
    (None, "'estimate_error' is missing: schema 2 episodes need it"),
    ("[1, 2]", "is a JSON list, expected an object"),
    ("{oops", "not valid JSON"),
    ('{"yaw_deg": "big", "position_m": [0.1, true]}', "estimate_error yaw_deg, position_m: expected finite numbers"),
    ('{"yaw_deg": NaN}', "estimate_error yaw_deg"),
])
def test_a_bad_estimate_error_is_reported(tmp_path, value, message):
    path = episode_file(tmp_path / "e.h5", 2, estimate_error=None)
    if value is not None:
        with h5py.File(path, "r+") as f:
            f.attrs["estimate_error"] = value
    problems = validate_file(path)
    assert len(problems) == 1 and problems[0].check == "attributes" and message in problems[0].message


def test_empty_estimate_error_is_valid_and_reads_back_as_a_dict(tmp_path):
    path = episode_file(tmp_path / "e.h5", 2, estimate_error={})
    assert validate_file(path) == [] and read_attrs(path)["estimate_error"] == {}


def test_numpy_values_are_written_as_json(tmp_path):
    from tests.data.test_episode_io import synthetic
    from tfs_cli.data.episode import write_episode

    episode = synthetic(frames=4)
    episode.attrs["estimate_error"] = {"position_m": np.array([0.001, 0.0, 0.0]), "yaw_deg": np.float32(2.0)}
    write_episode(tmp_path / "e.h5", episode)
    assert read_attrs(tmp_path / "e.h5")["estimate_error"] == {"position_m": [0.001, 0.0, 0.0], "yaw_deg": 2.0}
    entry = EpisodeEntry.from_attrs("e.h5", {**episode.attrs, "frames": 4, "duration_s": 0.1})
    assert json.dumps(entry.estimate_error) == '{"position_m": [0.001, 0.0, 0.0], "yaw_deg": 2.0}'


def test_a_folder_mixing_schemas_is_reported(tmp_path, capsys):
    folder = dataset(tmp_path / "d", 1)
    episode_file(folder / EPISODES / "episode_000002.h5", 2)
    _, problems, schemas = validate_path(folder)
    assert schemas == {1: 2, 2: 1}
    mixed = [p for p in problems if p.check == "schema"]
    assert any("episodes mix schemas 1 (first task suite) × 2, 2 (task suite v2) × 1" in p.message for p in mixed)
    assert any(p.file.endswith("dataset.json") and "its episodes are schema 1 and 2" in p.message for p in mixed)
    code, out, _ = run(capsys, "validate", str(folder))
    assert code == 1 and "mix schemas" in " ".join(out.split())


def test_a_manifest_of_another_schema_is_reported(tmp_path):
    folder = dataset(tmp_path / "d", 2)
    data = json.loads((folder / "dataset.json").read_text())
    (folder / "dataset.json").write_text(json.dumps({**data, "schema_version": 1}))
    _, problems, _ = validate_path(folder)
    assert [p.message for p in problems] == ["schema_version is 1, its episodes are schema 2"]


def test_validate_and_info_name_the_schema(tmp_path, capsys):
    folder = dataset(tmp_path / "d", 2)
    code, out, _ = run(capsys, "validate", str(folder))
    assert code == 0 and "clean: 2 episode files, schema 2 (task suite v2)" in " ".join(out.split())
    code, out, _ = run(capsys, "validate", str(folder), "--json")
    assert code == 0 and json.loads(out)["schemas"] == {"2": 2}
    code, out, _ = run(capsys, "info", str(folder))
    assert code == 0 and re.search(r"schema +│ 2 \(task suite v2\)", out)
    assert dataset_info(dataset(tmp_path / "old", 1)).as_dict()["schemas"] == {1: 2}


def test_a_store_refuses_to_mix_schemas_in_one_line(tmp_path, capsys):
    old, new = dataset(tmp_path / "old", 1), dataset(tmp_path / "new", 2)
    with pytest.raises(TfsError) as error:
        build_store([old, new], tmp_path / "s.h5")
    message = str(error.value)
    assert "\n" not in message and not (tmp_path / "s.h5").exists()
    assert f"{old} has schema 1 (first task suite), {new} has schema 2 (task suite v2)" in message
    assert f"re-collect {old} with this tfs" in message and "build one store per schema" in message
    code, _, err = run(capsys, "convert", str(old), str(new), "--to", "store", "--out", str(tmp_path / "s.h5"))
    assert code == 2 and len(err.strip().splitlines()) == 1 and "different schemas" in err


def test_a_store_records_the_episode_schema(tmp_path):
    build_store([dataset(tmp_path / "new", 2)], tmp_path / "s.h5", valid_ratio=0.0)
    assert TrainingStore(tmp_path / "s.h5").episode_schema == 2
    build_store([dataset(tmp_path / "old", 1)], tmp_path / "old.h5", valid_ratio=0.0)
    with h5py.File(tmp_path / "old.h5", "r+") as f:          # as written before schema 2
        del f.attrs["episode_schema"]
    assert TrainingStore(tmp_path / "old.h5").episode_schema == 1


def test_merge_refuses_to_mix_schemas(tmp_path, capsys):
    old, new = dataset(tmp_path / "old", 1), dataset(tmp_path / "new", 2)
    with pytest.raises(TfsError, match="cannot be merged; re-collect .*old with this tfs"):
        merge([old, new], tmp_path / "m")
    assert not (tmp_path / "m").exists()
    code, _, err = run(capsys, "dataset", "merge", str(old), str(new), "--out", str(tmp_path / "m"))
    assert code == 2 and len(err.strip().splitlines()) == 1
    merged = merge([old, dataset(tmp_path / "old2", 1)], tmp_path / "m")
    assert merged.schema_version == 1 and validate_path(tmp_path / "m")[1] == []


def test_resume_refuses_a_dataset_of_the_old_schema(tmp_path):
    folder = dataset(tmp_path / "d", 1)
    plan = CollectPlan(spec={"name": "swiping", "setting": "-"}, sim_cfg={}, preset="test", out=folder, episodes=3,
                       resume=True)
    with pytest.raises(TfsError, match=r"holds episodes of schema 1 \(first task suite\) and this tfs writes schema 2 "
                                       r"\(task suite v2\): collect into a new folder"):
        open_dataset(plan)
    assert open_dataset(CollectPlan(**{**plan.__dict__, "out": dataset(tmp_path / "e", 2)})).schema_version == 2


def test_import_writes_schema_2_and_refuses_to_extend_a_schema_1_import(tmp_path, capsys):
    from tests.data.test_import import MAPPING, foreign_file

    raw, out = tmp_path / "raw", tmp_path / "real"
    raw.mkdir()
    foreign_file(raw / "take_0.hdf5", 1_700_000_000_000_000_000, seconds=0.5)
    argv = ("convert", str(raw), "--from", "hdf5", "--map", str(MAPPING), "--out", str(out))
    assert run(capsys, *argv)[0] == 0
    assert json.loads((out / "dataset.json").read_text())["schema_version"] == 2
    data = json.loads((out / "dataset.json").read_text())
    (out / "dataset.json").write_text(json.dumps({**data, "schema_version": 1}))      # as imported before schema 2
    assert run(capsys, *argv)[0] == 0                                                 # nothing new: no refusal
    foreign_file(raw / "take_1.hdf5", 1_700_000_100_000_000_000, seconds=0.5)
    code, _, err = run(capsys, *argv)
    assert code == 2 and "holds episodes of schema 1" in err and "import into a new folder" in err
