"""The local backend: worker processes (spawned, one renderer and one policy each), fed one job
at a time over a pipe; every trial's record comes back the moment it ends.

The main process waits on the pipes and on the processes' sentinels together, so a worker
that dies (a segfault, the OOM killer) is noticed at once: what it sent is read first, then
its unrecorded trials are rerun one by one (`after_crash`) on a fresh worker.
"""

from __future__ import annotations

import multiprocessing as mp
import traceback
from collections import deque
from multiprocessing.connection import wait

from tfs_cli.bench.jobs import Context, Emit, Job, after_crash, run_job, setup_worker, user_error
from tfs_cli.errors import TfsError, first_line


def _serve(ctx: Context, conn) -> None:
    """A worker's loop: run jobs until told to stop (None)."""
    setup_worker(ctx.threads)
    while (job := conn.recv()) is not None:
        try:
            run_job(ctx, job, lambda record, cost: conn.send(("record", record, cost)))
        except Exception as exc:
            if (error := user_error(exc)) is not None:    # a full disk writing a video: stop the bench
                conn.send(("fatal", str(error), None))
            else:                                        # outside any trial: the policy would not load
                conn.send(("error", f"{type(exc).__name__}: {first_line(exc)}", traceback.format_exc(limit=4)))
        else:
            conn.send(("done", None, None))


class _Worker:
    def __init__(self, context, ctx: Context):
        self.conn, child = context.Pipe()
        self.process = context.Process(target=_serve, args=(ctx, child), daemon=True)
        self.process.start()
        child.close()
        self.job: Job | None = None
        self.recorded: set[int] = set()

    def give(self, job: Job) -> None:
        self.job, self.recorded = job, set()
        self.conn.send(job)

    def messages(self):
        """What the worker has sent so far (also after it died)."""
        try:
            while self.conn.poll():
                yield self.conn.recv()
        except (EOFError, OSError):
            return

    def stop(self) -> None:
        if self.process.is_alive():
            try:
                self.conn.send(None)
            except OSError:
                pass
            self.process.join(5)
        if self.process.is_alive():
            self.process.terminate()
            self.process.join()
        self.conn.close()


def run_local(ctx: Context, jobs: list[Job], workers: int, emit: Emit) -> None:
    """Run `jobs` on up to `workers` processes; `emit(record, cost)` per finished trial."""
    context = mp.get_context("spawn")
    queue = deque(jobs)
    pool = [_Worker(context, ctx) for _ in range(min(workers, len(jobs)))]
    try:
        while queue or any(w.job for w in pool):
            for i, worker in enumerate(pool):
                if worker.job is None and queue:
                    if not worker.process.is_alive():         # died while idle
                        worker.stop()
                        pool[i] = worker = _Worker(context, ctx)
                    worker.give(queue.popleft())
            busy = [w for w in pool if w.job is not None]
            wait([w.conn for w in busy] + [w.process.sentinel for w in busy], timeout=5)
            for i, worker in enumerate(pool):
                if worker.job is None:
                    continue
                _handle(worker, emit)
                if worker.job is not None and not worker.process.is_alive():
                    _handle(worker, emit)                # anything that arrived as it died
                    reruns, records = after_crash(ctx, worker.job, worker.recorded,
                                                  f"worker process died (exit code {worker.process.exitcode})")
                    queue.extendleft(reversed(reruns))
                    for record, cost in records:
                        emit(record, cost)
                    worker.stop()
                    pool[i] = _Worker(context, ctx)
    finally:
        for worker in pool:
            worker.stop()


def _handle(worker: _Worker, emit: Emit) -> None:
    for kind, payload, extra in worker.messages():
        if kind == "record":
            worker.recorded.add(payload.trial)
            emit(payload, extra)
        elif kind == "done":
            worker.job = None
        elif kind == "fatal":
            raise TfsError(f"{worker.job.method}/{worker.job.setting}: {payload}")
        else:
            job = worker.job
            raise TfsError(f"{job.method}/{job.setting} failed outside its trials ({payload}): check its checkpoint, "
                           "then rerun with --resume")
