"""Options shared by the command groups."""

from __future__ import annotations

import typer

PRESET = typer.Option("cpu", "--preset", help="Preset name (test, cpu, paper) or a YAML file.")
OVERRIDES = typer.Option(None, "--set", help="Override a preset key, e.g. --set sim.camera.width=128 (repeatable).")
SEED = typer.Option(0, "--seed", help="Random seed; the same seed gives bit-identical arrays.")
