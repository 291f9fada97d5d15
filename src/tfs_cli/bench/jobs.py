"""What a worker does with a job, whichever backend runs it: load the cell's policy (kept
while the next job uses the same one), run the trials in lockstep, write videos, and emit one
(record, cost) per trial as it ends.

A worker process that dies takes its job's unrecorded trials with it: the backend reruns each
of them alone (`after_crash`), and a trial whose worker dies alone is recorded as a failure.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

from tfs_cli.bench.plan import BenchPlan, Job
from tfs_cli.bench.records import Outcome, cost_of
from tfs_cli.bench.user import UserPolicy, make_user_policy
from tfs_cli.errors import TfsError, file_error
from tfs_cli.trials import TrialRecord, cell_name, failure_class
from tfs_cli.vocabulary import is_expert, is_learned, is_reference
from tfs_cli.workspace import VIDEOS, Workspace

Emit = Callable[[TrialRecord, dict], None]        # (record, cost) of one trial


@dataclass
class Context:
    """Everything a worker needs (picklable): task specs, the preset, where checkpoints and
    videos are, and how to load a policy (a user policy travels as its import string)."""

    specs: dict[str, dict]
    sim_cfg: dict
    runs: Path
    out: Path
    device: str
    videos: str
    checkpoints: dict[str, str | None]
    threads: int = 1                  # math threads per worker: fixed, so results do not depend on --workers
    loader: Callable | None = None
    policies: dict[str, UserPolicy] = field(default_factory=dict)
    preset: dict = field(default_factory=dict)      # the bench's preset (its `bench` section is read)
    train_seeds: dict[str, int | None] = field(default_factory=dict)   # method → its records' training seed

    @classmethod
    def of(cls, plan: BenchPlan) -> Context:
        return cls(specs=plan.specs, sim_cfg=plan.preset["sim"], runs=plan.runs, out=plan.out,
                   device=plan.preset["bench"]["device"], videos=plan.videos, checkpoints=plan.checkpoints,
                   loader=plan.loader, policies=plan.policies, preset=plan.preset,
                   train_seeds={m: plan.seed_of(m) for m in plan.methods})

    @property
    def frame_hz(self) -> int:
        return self.sim_cfg["rates"]["frame_hz"]


def setup_worker(threads: int) -> None:
    """Headless rendering and `threads` math threads per worker, before mujoco or torch load."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    for name in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        os.environ[name] = str(threads)


def load_method(method: str, folder: Path, device: str, frame_hz: int):
    """The policy of a method: the scripted experts, a reference method (no torch), or a
    checkpoint through the runtime."""
    if is_expert(method):
        from tfs_cli.bench.expert import ExpertPolicy

        return ExpertPolicy(frame_hz)
    if is_reference(method):
        from tfs_cli.methods.reference.runtime import load_reference

        return load_reference(method, folder)
    from tfs_cli.methods.load import load_policy

    return load_policy(folder, device=device)


_worker: dict = {"key": None, "policy": None, "cameras": None}     # this process's policy and cameras


def _policy(ctx: Context, job: Job):
    key = (job.method, job.setting)
    if _worker["key"] != key:
        _worker["policy"] = None                       # free the last one first
        if job.method in ctx.policies:
            _worker["policy"] = make_user_policy(ctx.policies[job.method], job.setting, ctx.preset)
        else:
            loader = ctx.loader or load_method
            folder = Workspace(runs=ctx.runs).policy_run(*key, ctx.train_seeds.get(job.method) or 0)
            _worker["policy"] = loader(job.method, folder, ctx.device, ctx.frame_hz)
        if ctx.preset["bench"]["row_wise"] and is_learned(job.method):
            from tfs_cli.bench.rowwise import RowWise

            _worker["policy"] = RowWise(_worker["policy"])
        _worker["key"] = key
        if "torch" in sys.modules:
            sys.modules["torch"].set_num_threads(ctx.threads)
    return _worker["policy"]


def run_job(ctx: Context, job: Job, emit: Emit) -> None:
    from tfs_cli.bench.rollout import CameraPool, run_trials

    policy = _policy(ctx, job)
    videos = ctx.videos != "none"
    cameras = None
    if getattr(policy, "needs_rgb", True) or videos:
        camera = ctx.sim_cfg["camera"]
        _worker["cameras"] = _worker["cameras"] or CameraPool(camera["width"], camera["height"])
        cameras = _worker["cameras"]
    spec = ctx.specs[job.setting]

    def on_outcome(outcome: Outcome) -> None:
        if outcome.result.trial in job.skip:
            return
        if outcome.episode is not None and (ctx.videos == "all" or not outcome.result.success):
            write_trial_video(ctx, job, outcome)
        emit(trial_record(ctx, job, outcome), cost_of(outcome))

    run_trials(policy, spec, ctx.sim_cfg, list(job.trials), on_outcome, cameras, keep_frames=videos,
               timeline_hz=ctx.preset["bench"]["timeline_hz"])


def trial_record(ctx: Context, job: Job, outcome: Outcome) -> TrialRecord:
    """The record of one trial, with its failure class (`tfs_cli.trials.failure_class`)."""
    spec = ctx.specs[job.setting]
    seed = ctx.train_seeds.get(job.method)
    record = TrialRecord.of(job.method, job.setting, spec["type"], outcome,
                            ctx.checkpoints.get(cell_name(job.method, job.setting, seed or 0)), ctx.frame_hz, seed)
    return replace(record, failure_class=failure_class(record, ctx.preset["bench"]["stall_s"],
                                                       spec.get("perturbation") is not None))


def write_trial_video(ctx: Context, job: Job, outcome: Outcome) -> None:
    """`tfs view`'s video of a trial: videos/<method>/<setting>/trial_<k>.mp4."""
    from tfs_cli.data.view import EpisodeFrames, write_video

    path = ctx.out / VIDEOS / job.method / job.setting / f"trial_{outcome.result.trial:03d}.mp4"
    write_video(EpisodeFrames(outcome.episode), path, ctx.frame_hz)
    outcome.episode = None


def user_error(exc: BaseException) -> TfsError | None:
    """The one-line error a worker's exception stands for (a TfsError, a full disk or read-only
    folder writing a video), or None: then the job failed outside its trials."""
    if isinstance(exc, TfsError):
        return exc
    return file_error(exc) if isinstance(exc, OSError) else None


def after_crash(ctx: Context, job: Job, recorded: set[int],
                reason: str) -> tuple[list[Job], list[tuple[TrialRecord, dict]]]:
    """A worker died during `job`: (jobs rerunning its unrecorded trials one by one, records for
    a trial that died alone)."""
    left = [(k, seed) for k, seed in job.trials if k not in recorded | job.skip]
    if len(job.trials) > 1:
        return [Job(job.method, job.setting, (trial,)) for trial in left], []
    died = [Outcome(TrialRecord(trial=k, seed=seed, failure=reason)) for k, seed in left]
    return [], [(trial_record(ctx, job, outcome), cost_of(outcome)) for outcome in died]
