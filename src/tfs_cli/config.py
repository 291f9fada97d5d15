"""Presets: nested YAML dictionaries with every size and rate the toolkit uses.

`cpu.yaml` holds every key (it is the schema); other presets name `base: cpu` and override
only what differs. A preset is a name (`test`, `cpu`, `paper`) or a path to a YAML file.
Overrides are `dotted.key=value` strings whose value is parsed as YAML.
"""

from __future__ import annotations

import copy
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from tfs_cli.errors import TfsError

PRESET_NAMES = ("test", "quick", "cpu", "paper")


def parse_mapping(text: str, what: str) -> dict[str, Any]:
    """YAML text that must hold a mapping; `what` names it in the one-line error."""
    try:
        data = yaml.safe_load(text) or {}
    except yaml.YAMLError as exc:
        raise TfsError(f"{what} is not valid YAML ({exc.__class__.__name__}): fix the file") from None
    if not isinstance(data, dict):
        raise TfsError(f"{what} must be a YAML mapping at the top level")
    return data


def _read_yaml(source: str) -> dict[str, Any]:
    path = Path(source)
    if source in PRESET_NAMES:
        text = resources.files("tfs_cli.presets").joinpath(f"{source}.yaml").read_text()
    elif path.suffix in (".yaml", ".yml") and path.is_file():
        text = path.read_text()
    else:
        raise TfsError(
            f"unknown preset {source!r}: use one of {', '.join(PRESET_NAMES)} or a path to a YAML file"
        )
    return parse_mapping(text, f"preset {source!r}")


def _merge(schema: dict, base: dict, override: dict, prefix: str = "") -> dict:
    """Return `base` with `override` applied, rejecting keys or types absent from `schema`."""
    merged = copy.deepcopy(base)
    for key, value in override.items():
        dotted = f"{prefix}{key}"
        if key not in schema:
            valid = ", ".join(sorted(schema))
            raise TfsError(f"unknown preset key {dotted!r}: valid keys here are {valid}")
        if isinstance(schema[key], dict):
            if not isinstance(value, dict):
                raise TfsError(f"preset key {dotted!r} must be a mapping, got {value!r}")
            merged[key] = _merge(schema[key], base[key], value, f"{dotted}.")
        else:
            merged[key] = _coerce(dotted, schema[key], value)
    return merged


def _coerce(dotted: str, reference: Any, value: Any) -> Any:
    if isinstance(reference, bool) or isinstance(reference, str):
        ok = isinstance(value, type(reference))
    elif isinstance(reference, (int, float)):
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        value = type(reference)(value) if ok and isinstance(reference, float) else value
        ok = ok and (isinstance(reference, float) or float(value).is_integer())
    elif isinstance(reference, list):
        kind = str if reference and isinstance(reference[0], str) else (int, float)
        ok = isinstance(value, list) and (len(value) > 0 or kind is str) and all(isinstance(v, kind) for v in value)
    else:
        ok = True
    if not ok:
        raise TfsError(f"preset key {dotted!r} expects a value like {reference!r}, got {value!r}")
    return value


def parse_override(text: str) -> dict[str, Any]:
    """`'sim.camera.width=128'` → `{'sim': {'camera': {'width': 128}}}`."""
    key, sep, raw = text.partition("=")
    if not sep or not key:
        raise TfsError(f"override {text!r} must look like dotted.key=value, e.g. sim.camera.width=128")
    value = yaml.safe_load(raw) if raw else None
    nested: dict[str, Any] = {}
    node = nested
    parts = key.split(".")
    for part in parts[:-1]:
        node = node.setdefault(part, {})
    node[parts[-1]] = value
    return nested


def load_preset(source: str = "cpu", overrides: list[str] | tuple[str, ...] = ()) -> dict[str, Any]:
    """Load a preset (name or YAML path), apply `dotted.key=value` overrides and validate it."""
    schema = _read_yaml("cpu")
    schema.pop("base", None)
    data = _read_yaml(source)
    base_name = data.pop("base", "cpu")
    base = schema if base_name == "cpu" else load_preset(base_name)
    preset = _merge(schema, base, data)
    for text in overrides:
        preset = _merge(schema, preset, parse_override(text))
    _check(preset)
    return preset


def _check(preset: dict[str, Any]) -> None:
    rates = preset["sim"]["rates"]
    for name, value in rates.items():
        if value <= 0:
            raise TfsError(f"sim.rates.{name} must be positive, got {value}: use e.g. 600/120/30")
    if rates["physics_hz"] % rates["wrench_hz"] or rates["wrench_hz"] % rates["frame_hz"]:
        raise TfsError(
            "sim.rates must nest: physics_hz divisible by wrench_hz, wrench_hz by frame_hz (e.g. 600/120/30)"
        )
    ctrl = preset["sim"]["controller"]
    if len(ctrl["home"]) != 7:
        raise TfsError(f"sim.controller.home needs 7 joint angles (rad), got {len(ctrl['home'])}")
    if rates["physics_hz"] % ctrl["model_update_hz"]:
        raise TfsError("sim.controller.model_update_hz must divide sim.rates.physics_hz (e.g. 120 of 600)")
    for section in ("camera", "tactile", "wrench", "gripper"):
        for name, value in preset["sim"][section].items():
            if isinstance(value, (int, float)) and value < 0:
                raise TfsError(f"sim.{section}.{name} must not be negative, got {value}")
