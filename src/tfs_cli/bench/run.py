"""`run_bench`: check the checkpoints and user policies, open the results folder, run the pending
jobs on the chosen backend, and append each trial's record the moment it arrives."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from tfs_cli.bench.jobs import Context
from tfs_cli.bench.plan import BenchPlan, pending_jobs, pending_trials, resolve_checkpoints
from tfs_cli.bench.records import COST, add_cost, open_results, save_summary
from tfs_cli.bench.user import check_user_policies
from tfs_cli.trials import TrialRecord


@dataclass
class RunStats:
    """This run's trials and their summed cost (s)."""

    trials: int = 0
    pending: int = 0                  # trials this run had to do
    cost: dict[str, float] = field(default_factory=lambda: dict.fromkeys(COST, 0.0))


def run_bench(plan: BenchPlan, on_start: Callable[[int], None] | None = None,
              on_record: Callable[[TrialRecord], None] | None = None) -> RunStats:
    """Run every trial of `plan` without a record. `on_start(pending trials)` is called once the
    checks have passed, `on_record(record)` after each new record is on disk."""
    plan.checkpoints = resolve_checkpoints(plan)           # every missing checkpoint named before anything runs
    check_user_policies(plan.policies, plan.cells, plan.preset)
    if plan.backend == "ray":
        from tfs_cli.bench.ray_backend import import_ray

        import_ray()                                        # the one-line install hint, before anything runs
    log, done, summary = open_results(plan)
    jobs = pending_jobs(plan, done)
    stats = RunStats(pending=pending_trials(jobs))
    if on_start is not None:
        on_start(stats.pending)

    def emit(record: TrialRecord, cost: dict[str, float]) -> None:
        log.append(record)
        add_cost(summary, record, cost)
        save_summary(plan.out, summary)                     # bench.json's counts follow the records
        stats.trials += 1
        for key in COST:
            stats.cost[key] += cost[key]
        if on_record is not None:
            on_record(record)

    ctx = Context.of(plan)
    try:
        if not jobs:
            return stats
        if plan.backend == "ray":
            from tfs_cli.bench.ray_backend import run_ray

            run_ray(ctx, jobs, plan.workers, emit, plan.ray_address)
        else:
            from tfs_cli.bench.local import run_local

            run_local(ctx, jobs, plan.workers, emit)
    finally:
        log.close()
    return stats
