"""What a benchmark runs: the (method, setting) cells, their checkpoints, and the jobs.

A job is a block of `bench.batch` consecutive trials of one cell (0…9, 10…19, …), stepped in
lockstep by one worker. The blocks are fixed by the batch size alone, not by what is left to do
nor by `--trials`: a resumed block runs all its trials again and records only the missing ones,
and `--trials 4` runs trials 0…9 and records 0…3, so every trial is always simulated in the same
batch, and a policy whose rows are only approximately independent of the batch (floating-point
kernels differ with the batch size) still gives the same records on any number of workers, after
a resume and in a shorter re-run for its video. Cells are in table order; jobs follow the cells.
"""

from __future__ import annotations

from collections.abc import Callable, Collection
from dataclasses import dataclass, field
from pathlib import Path

from tfs_cli.bench.seeds import check_disjoint, check_train_seed, run_meta, trial_seed
from tfs_cli.bench.user import UserPolicy
from tfs_cli.checkpoints import checkpoint_hash
from tfs_cli.errors import TfsError
from tfs_cli.trials import cell_name
from tfs_cli.vocabulary import ABLATION_SETTINGS, OURS, has_run_folder
from tfs_cli.workspace import MODEL, Workspace


@dataclass(frozen=True)
class Job:
    """Trials of one cell for one worker: (trial index, seed) pairs; those in `skip` already have
    a record and run only to keep the batch as it was."""

    method: str
    setting: str
    trials: tuple[tuple[int, int], ...]
    skip: frozenset[int] = frozenset()


@dataclass
class BenchPlan:
    cells: list[tuple[str, str]]          # (method, setting), table order
    specs: dict[str, dict]                # setting → task spec
    preset_name: str
    preset: dict
    out: Path
    runs: Path = Workspace().runs
    trials: int = 20
    seed_base: int = 100000
    batch: int = 10
    workers: int = 1
    backend: str = "local"                # local | ray
    ray_address: str | None = None
    videos: str = "none"                  # none | failures | all
    resume: bool = False
    loader: Callable | None = None        # (method, folder, device, frame_hz) → policy; None: the runtime
    policies: dict[str, UserPolicy] = field(default_factory=dict)      # method → `--policy`
    checkpoints: dict[str, str | None] = field(default_factory=dict)   # cell_name → sha256
    train_seed: int = 0                   # the policies' training seed: runs/policy/<method>/<setting>[-seed<s>]
    warnings: list[str] = field(default_factory=list)                  # found by resolve_checkpoints

    @property
    def methods(self) -> list[str]:
        return list(dict.fromkeys(m for m, _ in self.cells))

    @property
    def settings(self) -> list[str]:
        return list(dict.fromkeys(s for _, s in self.cells))

    def seed_of(self, method: str) -> int | None:
        """The training seed a method's records carry: the plan's for a checkpoint, None without one."""
        return None if not has_run_folder(method) or method in self.policies else self.train_seed

    def cell_name(self, method: str, setting: str) -> str:
        return cell_name(method, setting, self.seed_of(method) or 0)

    def run_folder(self, method: str, setting: str) -> Path:
        return Workspace(runs=self.runs).policy_run(method, setting, self.train_seed)


def parse_list(text: str, valid: Collection[str], option: str, everything: Collection[str] | None = None) -> list[str]:
    """A comma list of names (or `all`), each checked against `valid`."""
    names = [n.strip() for n in text.split(",") if n.strip()]
    if names == ["all"] and everything is not None:
        return list(everything)
    unknown = [n for n in names if n not in valid]
    if unknown:
        raise TfsError(f"{option}: unknown name(s) {', '.join(unknown)}: use {', '.join(valid)}"
                       + (" or all" if everything is not None else ""))
    return names


def plan_cells(methods: list[str], ablations: list[str], settings: list[str]) -> list[tuple[str, str]]:
    """Methods on every setting, plus the ablation variants and TacForeSight on the ablation settings."""
    cells = [(m, s) for m in methods for s in settings]
    if ablations:
        ablation_settings = [s for s in settings if s in ABLATION_SETTINGS]
        if not ablation_settings:
            raise TfsError(f"--ablations run on {', '.join(ABLATION_SETTINGS)}: include one of them in --tasks")
        cells += [(m, s) for m in [OURS, *ablations] for s in ablation_settings if (m, s) not in cells]
    return cells


def train_command(plan: BenchPlan, method: str, setting: str) -> str:
    preset = "" if plan.preset_name == "cpu" else f" --preset {plan.preset_name}"
    seed = f" --set train_policy.seed={plan.train_seed}" if plan.train_seed else ""
    return (f"tfs train policy --method {method} --task {setting} "
            f"--out {plan.run_folder(method, setting)}{preset}{seed}")


def resolve_checkpoints(plan: BenchPlan) -> dict[str, str | None]:
    """Hash every cell's checkpoint (the experts, `zero` and user policies have none); all missing ones are named in
    one error, with the commands that make them. Refuses checkpoints trained on an evaluation seed, and adds a warning to
    `plan.warnings` for each checkpoint whose training data held no demo of the setting it runs on."""
    missing, hashes = [], {}
    padded = -(-plan.trials // plan.batch) * plan.batch          # the unrecorded trials that fill the last block
    seeds = [trial_seed(plan.seed_base, k) for k in range(padded)]
    for method, setting in plan.cells:
        folder = plan.run_folder(method, setting)
        if not has_run_folder(method) or method in plan.policies:
            hashes[plan.cell_name(method, setting)] = None
        elif not (folder / MODEL).is_file():
            missing.append(train_command(plan, method, setting))
        else:
            check_disjoint(folder, seeds, plan.seed_base)
            check_train_seed(folder, plan.train_seed)
            hashes[plan.cell_name(method, setting)] = checkpoint_hash(folder)
            trained_on = run_meta(folder).get("tasks") or []
            if trained_on and setting not in trained_on:
                plan.warnings.append(f"{folder} was trained on {', '.join(trained_on)}, not {setting}: its "
                                     f"{setting} scores measure transfer (retrain: `{train_command(plan, method, setting)}`)")
    if missing:
        raise TfsError(f"{len(missing)} checkpoint(s) missing under {plan.runs}/policy: run "
                       + "; ".join(f"`{c}`" for c in missing))
    return hashes


def pending_jobs(plan: BenchPlan, done: set[tuple[str, str, int, int]]) -> list[Job]:
    """The blocks that hold a trial without a record (`done`: `TrialRecord.key`s), in cell order. A block
    always has `batch` rows: the trials past `trials` run unrecorded, so trial k runs in the same batch whatever
    `--trials` is."""
    jobs = []
    for method, setting in plan.cells:
        seed = plan.seed_of(method) or 0
        for first in range(0, plan.trials, plan.batch):
            block = range(first, first + plan.batch)
            skip = frozenset(k for k in block if (method, setting, seed, k) in done or k >= plan.trials)
            if len(skip) < len(block):
                jobs.append(Job(method, setting, tuple((k, trial_seed(plan.seed_base, k)) for k in block), skip))
    return jobs


def pending_trials(jobs: list[Job]) -> int:
    return sum(len(job.trials) - len(job.skip) for job in jobs)
