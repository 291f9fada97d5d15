"""Shared fixtures: the test preset and one run of the sensor probe per session."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("COLUMNS", "400")         # rich wraps nothing the tests read (long temporary paths)
if os.environ.get("PYTEST_XDIST_WORKER"):        # one thread per worker: the workers share the cores
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    os.environ.setdefault("MKL_NUM_THREADS", "1")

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


@pytest.fixture(scope="session")
def demos(tmp_path_factory, sim_cfg):
    """(store, world-model run) shared by the policy tests: five swiping demos with RGB in a
    training store, and a small wrench world model (test preset, 20 steps) with its latents."""
    from tests.helpers import policy_preset
    from tfs_cli.data.episode import write_episode
    from tfs_cli.data.store import build_store
    from tfs_cli.sim.episode import Recorder
    from tfs_cli.sim.tasks.spec import load_task_spec
    from tfs_cli.train.wm import train_wm

    root = tmp_path_factory.mktemp("policy")
    folder = root / "swiping"
    (folder / "episodes").mkdir(parents=True)
    recorder = Recorder(load_task_spec("swiping"), sim_cfg, rgb=True)
    for seed in range(5):
        write_episode(folder / "episodes" / f"episode_{seed:06d}.h5", recorder.record(seed))
    store = root / "store.h5"
    build_store([folder], store, valid_ratio=0.0)
    wm = root / "wm"
    train_wm(store, policy_preset(train_wm={"steps": 20}), "wrench", wm)
    return store, wm
