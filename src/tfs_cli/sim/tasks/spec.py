"""Task specs: YAML files in `src/tfs_cli/sim/tasks/specs/` (package data `tfs_cli.sim.tasks.specs`),
beside the task classes that read them.

A spec names its `type` (the Python task class), a `setting`, and the scene, randomisation,
horizon, scoring and perturbation parameters. A spec may name `base: <task>` and override
only what differs; its keys must exist in the base. `{uniform: [lo, hi]}` marks a value
sampled per episode from the seed, `{choice: [a, b, ...]}` one drawn from a list. A user's own YAML file is accepted wherever a task name is.
"""

from __future__ import annotations

import copy
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from tfs_cli.config import parse_mapping
from tfs_cli.errors import TfsError

SPECS = "tfs_cli.sim.tasks.specs"          # the package holding the shipped settings' YAML


def task_names() -> list[str]:
    """The shipped task settings, sorted."""
    folder = resources.files(SPECS)
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".yaml"))


def _read(source: str) -> tuple[str, dict]:
    path = Path(source)
    if path.suffix in (".yaml", ".yml"):
        if not path.is_file():
            raise TfsError(f"task file {source} does not exist")
        text, name = path.read_text(), path.stem
    elif source in task_names():
        text, name = resources.files(SPECS).joinpath(f"{source}.yaml").read_text(), source
    else:
        raise TfsError(f"unknown task {source!r}: use one of {', '.join(task_names())} or a YAML file")
    return name, parse_mapping(text, f"task {source!r}")


def _merge(base: dict, override: dict, where: str) -> dict:
    merged = copy.deepcopy(base)
    for key, value in override.items():
        if key not in base:
            raise TfsError(f"unknown task key {where}{key!r}: valid keys here are {', '.join(sorted(base))}")
        if isinstance(base[key], dict) and isinstance(value, dict) and not set(base[key]) & {"uniform", "choice"}:
            merged[key] = _merge(base[key], value, f"{where}{key}.")
        else:
            merged[key] = copy.deepcopy(value)
    return merged


def load_task_spec(source: str) -> dict[str, Any]:
    """The merged spec of a task name or YAML path, with `name` set."""
    name, data = _read(source)
    base_name = data.pop("base", None)
    if base_name is not None:
        spec = _merge(load_task_spec(base_name), data, "")
    else:
        spec = data
    if "type" not in spec:
        raise TfsError(f"task {source!r} names no `type` (e.g. type: wiping)")
    spec["name"] = name
    return spec


def sample(value: Any, rng: np.random.Generator) -> Any:
    """Draw every `{uniform: [lo, hi]}` and `{choice: [...]}` in `value` (recursively)."""
    if isinstance(value, dict):
        if set(value) == {"uniform"}:
            lo, hi = value["uniform"]
            return float(rng.uniform(lo, hi))
        if set(value) == {"choice"}:
            options = value["choice"]
            return options[int(rng.integers(len(options)))]
        return {k: sample(v, rng) for k, v in value.items()}
    if isinstance(value, list):
        return [sample(v, rng) for v in value]
    return value
