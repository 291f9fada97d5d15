"""Presets: nested YAML dictionaries with every size and rate the toolkit uses.

`cpu.yaml` holds every key (it is the schema); other presets name `base: cpu` and override
only what differs. A preset is a name (`test`, `cpu`, `paper`) or a path to a YAML file.
Overrides are `dotted.key=value` strings whose value is parsed as YAML.

Values take the schema's type (an int key takes a whole number, not 96.0), numbers must be
finite, and a number keeps the sign of its schema value: a count, size, rate or scale that is
positive in cpu.yaml must stay positive (the keys in MAY_BE_ZERO may also be 0: weights, noise,
warm-up, latency, ...), a key that is 0 there (the seeds) must not be negative, and the
fractions in AT_MOST_ONE must not exceed 1.
"""

from __future__ import annotations

import copy
import math
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from tfs_cli.errors import TfsError

PRESET_NAMES = ("test", "quick", "cpu", "paper")
TRACKERS = ("none", "tensorboard", "wandb")     # train_*.log: where metrics go beside metrics.jsonl (train/tracker.py)
MAY_BE_ZERO = frozenset({
    "sim.controller.nullspace_stiffness", "sim.controller.nullspace_damping",
    "sim.wrench.force_noise", "sim.wrench.torque_noise",
    "sim.tactile.lateral_gain", "sim.tactile.friction", "sim.tactile.spread", "sim.tactile.time_constant",
    "sim.tactile.latency_frames", "sim.tactile.noise",
    "wm.offset",
    "train_wm.warmup", "train_wm.weight_decay", "train_wm.lambda_dyn", "train_wm.lambda_sig",
    "policy.vision.pose_weight",
    "train_policy.warmup", "train_policy.weight_decay", "train_policy.ema", "train_policy.min_epochs",
    "train_vision.warmup", "train_vision.weight_decay", "train_vision.reconstruction_weight", "train_vision.pose_weight",
    "bench.seed_base",
    "baselines.foar.bce_weight", "baselines.foar.shift",
    "baselines.kinedex.force_weight", "baselines.kinedex.force_gain", "baselines.kinedex.force_limit",
    "baselines.rdp.kl_weight", "baselines.rdp.latent_weight",
    "pipeline.valid_ratio",
})
AT_MOST_ONE = frozenset({"policy.vision.crop", "train_policy.ema", "pipeline.valid_ratio"})


def parse_mapping(text: str, what: str) -> dict[str, Any]:
    """YAML text that must hold a mapping; `what` names it in the one-line error."""
    try:
        data = yaml.safe_load(text) or {}
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise TfsError(f"{what} is not valid YAML{where} ({exc.__class__.__name__}): fix the file") from None
    if not isinstance(data, dict):
        raise TfsError(f"{what} must be a YAML mapping at the top level")
    return data


def _read_yaml(source: str) -> dict[str, Any]:
    path = Path(source)
    if source in PRESET_NAMES:
        text = resources.files("tfs_cli.presets").joinpath(f"{source}.yaml").read_text()
    elif path.suffix in (".yaml", ".yml") and path.is_file():
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            raise TfsError(f"preset {source!r} is not UTF-8 text: give a YAML file") from None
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
    """`value` checked against the schema's `reference` (numbers: see the module docstring)."""
    if isinstance(reference, list) and isinstance(value, list):
        if reference and all(_is_number(r) for r in reference) and value:
            whole = all(isinstance(r, int) for r in reference)
            return [_number(f"{dotted}[{i}]", v, whole, _bound(dotted, reference), reference)
                    for i, v in enumerate(value)]
        if all(isinstance(v, str) for v in value) and (not reference or isinstance(reference[0], str)):
            return value
    elif _is_number(reference):
        return _number(dotted, value, isinstance(reference, int), _bound(dotted, [reference]), reference)
    elif isinstance(reference, (bool, str)) and isinstance(value, type(reference)):
        return value
    raise TfsError(f"preset key {dotted!r} expects a value like {reference!r}, got {value!r}")


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _bound(key: str, reference: list) -> int | None:
    """1: the key's numbers must be positive, 0: not negative, None: any sign."""
    if all(r > 0 for r in reference) and key not in MAY_BE_ZERO:
        return 1
    return 0 if all(r >= 0 for r in reference) else None


def _number(dotted: str, value: Any, whole: bool, bound: int | None, example: Any) -> int | float:
    """A finite number (a whole one for int keys) within `bound`; floats stay floats."""
    if whole and not (_is_number(value) and isinstance(value, int)):
        raise TfsError(f"preset key {dotted!r} expects a value like {example!r} (a whole number), got {value!r}")
    if not _is_number(value) or not math.isfinite(value):
        raise TfsError(f"preset key {dotted!r} expects a value like {example!r} (a finite number), got {value!r}")
    if bound == 1 and value <= 0:
        raise TfsError(f"preset key {dotted!r} must be positive, got {value!r} (e.g. {example!r})")
    if bound == 0 and value < 0:
        raise TfsError(f"preset key {dotted!r} must not be negative, got {value!r} (e.g. {example!r})")
    if dotted in AT_MOST_ONE and value > 1:
        raise TfsError(f"preset key {dotted!r} is a fraction: give at most 1, got {value!r}")
    return value if whole else float(value)


def parse_override(text: str) -> dict[str, Any]:
    """`'sim.camera.width=128'` → `{'sim': {'camera': {'width': 128}}}`."""
    key, sep, raw = text.partition("=")
    if not sep or not key:
        raise TfsError(f"override {text!r} must look like dotted.key=value, e.g. sim.camera.width=128")
    try:
        value = yaml.safe_load(raw) if raw else None
    except yaml.YAMLError:
        raise TfsError(f"override {text!r}: the value is not valid YAML: close its brackets and quotes, "
                       f"e.g. {key}=[1, 2]") from None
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
    preset = _resolve(schema, source, ())
    for text in overrides:
        preset = _merge(schema, preset, parse_override(text))
    _check(preset)
    return preset


def _resolve(schema: dict, source: str, chain: tuple[str, ...]) -> dict[str, Any]:
    """A preset merged onto its `base:` chain (which must end at cpu, without cycles)."""
    identity = source if source in PRESET_NAMES else str(Path(source).resolve())
    if identity in chain:
        raise TfsError(f"preset {source!r} is its own base (through {' → '.join(chain)}): end the chain at cpu")
    data = _read_yaml(source)
    base = data.pop("base", "cpu")
    if not isinstance(base, str):
        raise TfsError(f"preset {source!r}: base must be a preset name or YAML path, got {base!r}")
    below = schema if base == "cpu" else _resolve(schema, base, (*chain, identity))
    return _merge(schema, below, data)


def _check(preset: dict[str, Any]) -> None:
    """The rules that tie keys together."""
    rates = preset["sim"]["rates"]
    if rates["physics_hz"] % rates["wrench_hz"] or rates["wrench_hz"] % rates["frame_hz"]:
        raise TfsError(
            "sim.rates must nest: physics_hz divisible by wrench_hz, wrench_hz by frame_hz (e.g. 600/120/30)"
        )
    if rates["frame_hz"] % preset["bench"]["timeline_hz"]:
        raise TfsError(f"bench.timeline_hz must divide sim.rates.frame_hz ({rates['frame_hz']}), e.g. 5 or 10")
    ctrl = preset["sim"]["controller"]
    if len(ctrl["home"]) != 7:
        raise TfsError(f"sim.controller.home needs 7 joint angles (rad), got {len(ctrl['home'])}")
    if rates["physics_hz"] % ctrl["model_update_hz"]:
        raise TfsError("sim.controller.model_update_hz must divide sim.rates.physics_hz (e.g. 120 of 600)")
    for section in ("train_wm", "train_policy", "train_vision"):
        if preset[section]["log"] not in TRACKERS:
            raise TfsError(f"{section}.log must be one of {', '.join(TRACKERS)}, got {preset[section]['log']!r}")
    widths = preset["policy"]["vision"]["widths"]
    if not widths or any(w % 8 for w in widths):
        raise TfsError(f"policy.vision.widths must be multiples of 8 (small_cnn's GroupNorm has 8 groups), got {widths}")
