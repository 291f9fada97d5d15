"""Evaluation seeds: fixed per (task setting, trial index), the same for every method.

Trial k of every setting runs seed `seed_base + k` (the preset's `bench.seed_base`, 100000, or
`--seed-base`). The seed fixes the task's draw (initial state, perturbation trigger, magnitude
and sign) and the sensor noise, so all methods face the same trials: a paired design. `tfs
collect` numbers its seeds from `--seed` (0 by default), so the two sets stay apart; a policy
whose training store holds one of the evaluation seeds is refused.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from tfs_cli.errors import TfsError
from tfs_cli.workspace import CONFIG


def trial_seed(seed_base: int, trial: int) -> int:
    """The seed of trial `trial` (0-based) of any task setting."""
    return seed_base + trial


def run_meta(folder: Path) -> dict:
    """The `meta` block of a policy run's config.yaml (store, tasks, statistics); {} without one."""
    path = folder / CONFIG
    config = (yaml.safe_load(path.read_text()) or {}) if path.is_file() else {}
    return config.get("meta") or {}


def run_train_seed(folder: Path) -> int:
    """The `train_policy.seed` a policy run was trained with (0 when its config.yaml names none)."""
    path = folder / CONFIG
    config = (yaml.safe_load(path.read_text()) or {}) if path.is_file() else {}
    return int(((config.get("preset") or {}).get("train_policy") or {}).get("seed") or 0)


def check_train_seed(folder: Path, seed: int) -> None:
    """Refuse a run whose training seed is not the one its records would carry."""
    trained = run_train_seed(folder)
    if trained != seed:
        raise TfsError(f"{folder} was trained with train_policy.seed {trained}, not {seed}: bench it with "
                       f"--train-seed {trained} (from runs/policy/<method>/<setting>-seed{trained} when {trained} > 0)")


def training_seeds(folder: Path) -> set[int]:
    """Seeds of the episodes a policy run trained on: those of the store its config.yaml names
    (`meta.store`; empty when it names none or the store is gone)."""
    store = run_meta(folder).get("store")
    if not store or not Path(store).is_file():
        return set()
    import h5py

    with h5py.File(store, "r") as f:
        return set(f["episodes/seed"][:].tolist()) if "episodes/seed" in f else set()


def check_disjoint(folder: Path, seeds: list[int], seed_base: int) -> None:
    """Refuse evaluation seeds that a policy trained on."""
    trained = training_seeds(folder)
    shared = sorted(trained & set(seeds))
    if shared:
        raise TfsError(f"{folder} was trained on evaluation seed(s) {shared[:3]}: choose a --seed-base above "
                       f"{max(trained)} (now {seed_base})")
