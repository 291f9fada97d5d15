"""Shared fixtures: the test preset and one run of the sensor probe per session."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import pytest  # noqa: E402

from tfs_cli.config import load_preset  # noqa: E402


@pytest.fixture(scope="session")
def sim_cfg() -> dict:
    return load_preset("test")["sim"]


@pytest.fixture(scope="session")
def probe_run(sim_cfg):
    """(results, rig) of the full probe: about two seconds of wall time."""
    from tfs_cli.sim.probe import run_probe

    return run_probe(sim_cfg, seed=0)


@pytest.fixture(scope="session")
def probe_results(probe_run) -> dict:
    return probe_run[0]
