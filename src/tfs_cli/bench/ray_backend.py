"""The Ray backend (`--backend ray`): each job is a Ray task (one CPU), for clusters that
outgrow one machine. Records stream back through a Ray queue as each trial ends; a task
whose worker died is handled as the local backend handles a dead process (`after_crash`).

Ray is an optional extra (`pip install tfs-cli[ray]`), imported only here. Without
`--ray-address` a local Ray instance is started (and stopped at the end) with `--workers`
CPUs; an instance already initialised in this process is used as it is.
"""

from __future__ import annotations

from tfs_cli.bench.jobs import Context, Emit, Job, after_crash, run_job, setup_worker, user_error
from tfs_cli.errors import TfsError


def import_ray():
    try:
        import ray
        from ray.util.queue import Queue
    except ImportError:
        # the CLI prints errors as rich markup, where a bare [ray] would vanish
        raise TfsError("--backend ray needs Ray: pip install tfs-cli[ray]") from None
    return ray, Queue


def _task(ctx: Context, job: Job, queue, ident: int) -> None:
    setup_worker(ctx.threads)
    run_job(ctx, job, lambda record, cost: queue.put((ident, record, cost)))


def run_ray(ctx: Context, jobs: list[Job], workers: int, emit: Emit, address: str | None = None) -> None:
    """Run `jobs` as Ray tasks; `emit(record, cost)` per finished trial."""
    ray, Queue = import_ray()
    started = not ray.is_initialized()
    if started:
        ray.init(address=address, num_cpus=None if address else workers, include_dashboard=False,
                 log_to_driver=False)
    queue = Queue()
    remote = ray.remote(num_cpus=1, max_retries=0)(_task)
    pending: dict = {}                                  # ref → (id, job)
    recorded: dict[int, set[int]] = {}                  # id → trials recorded

    def submit(job: Job) -> None:
        ident = len(recorded)
        recorded[ident] = set()
        pending[remote.remote(ctx, job, queue, ident)] = (ident, job)

    def drain() -> None:
        while not queue.empty():
            for ident, record, cost in queue.get_nowait_batch(queue.qsize()):
                recorded[ident].add(record.trial)
                emit(record, cost)

    try:
        for job in jobs:
            submit(job)
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1, timeout=1.0)
            drain()
            for ref in ready:
                ident, job = pending.pop(ref)
                try:
                    ray.get(ref)
                except ray.exceptions.RayTaskError as exc:          # outside any trial: the policy would not load
                    if (error := user_error(exc.cause)) is not None:
                        raise TfsError(f"{job.method}/{job.setting}: {error}") from None
                    raise TfsError(f"{job.method}/{job.setting} failed outside its trials ({exc.cause!r}): "
                                   "check its checkpoint, then rerun with --resume") from None
                except ray.exceptions.RayError as exc:               # the worker died
                    reruns, records = after_crash(ctx, job, recorded[ident], f"ray worker died ({type(exc).__name__})")
                    for record, cost in records:
                        emit(record, cost)
                    for rerun in reruns:
                        submit(rerun)
    finally:
        for ref in pending:
            ray.cancel(ref, force=True)
        if started:
            ray.shutdown()
