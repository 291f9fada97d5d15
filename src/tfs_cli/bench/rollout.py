"""Trials of one task setting in lockstep: one policy call per 30 Hz step for the whole batch.

Each row has its own task, cell and episode loop, built for its seed exactly as `Recorder`
builds them, so a row evolves as it would alone. Per step: every running row runs
`before_frame` and `observe`; the policy acts once on the stacked observations; every running
row converts its action with `command_from_action`, advances one frame and runs `after_frame`.

A trial ends at the first of: the task's success (scores only grow, so this is the score a
longer run would end with), the policy reporting the row done (the scripted experts), the
task's horizon ("timeout"), a non-finite action, or a simulator instability or error (the
reason is recorded). Rows that have ended are no longer simulated; the policy keeps seeing
their last observation (a fixed batch; rows never influence each other under the protocol).

The observation's `wrench` holds the four most recent 120 Hz samples, the frame's own
first sample last (t_k − 3Δ … t_k, Δ = 1/120 s); at frame 0 that sample is repeated.

When the policy raises, the trials still running are rerun one by one from their seeds (a
row alone evolves as in the batch), so the exception is charged to the trial that raised it.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from tfs_cli import __version__
from tfs_cli.bench.records import Outcome
from tfs_cli.bench.timeline import Timeline
from tfs_cli.data.episode import Episode
from tfs_cli.sim.actions import command_from_action
from tfs_cli.sim.cell import Cell
from tfs_cli.sim.loop import EpisodeLoop, Frame, Recording, SimulationUnstable
from tfs_cli.sim.registry import make_task
from tfs_cli.sim.sensors.camera import Camera
from tfs_cli.trials import TrialRecord


class CameraPool:
    """Wrist cameras for the rows of a batch, kept for the process's life: one GL context per
    row index, pointed at a new cell once per trial (`Camera.use` costs 2–4 ms, as much as a
    frame of simulation, too much to switch one camera between rows every frame)."""

    def __init__(self, width: int, height: int):
        self.width, self.height = width, height
        self.cameras: list[Camera] = []

    def get(self, index: int, cell: Cell) -> Camera:
        if index < len(self.cameras):
            self.cameras[index].use(cell)
        else:
            self.cameras.append(Camera(cell, self.width, self.height))
        return self.cameras[index]

    def close(self) -> None:
        """Free the GL contexts (an env does when it is closed; bench workers keep theirs)."""
        for camera in self.cameras:
            camera.close()
        self.cameras = []


class Row:
    """One trial's simulation (a row of the bench's batch, or the episode of a `tfs_cli.envs` env)."""

    def __init__(self, index: int, trial: int, seed: int, spec: dict, sim_cfg: dict, cameras: CameraPool | None,
                 keep: bool, timeline_hz: int | None = None):
        self.index, self.outcome = index, Outcome(TrialRecord(trial=trial, seed=seed))
        start = time.perf_counter()
        self.task = make_task(spec, seed)
        cell = Cell.build(sim_cfg, self.task.add_objects)
        self.task.bind(cell)
        camera = cameras.get(index, cell) if cameras is not None else None
        self.loop = EpisodeLoop(cell, sim_cfg, seed=seed, camera=camera)
        self.task.reset(self.loop)
        self.horizon = self.task.horizon_frames
        self.timeline = None if timeline_hz is None else Timeline(timeline_hz, sim_cfg["rates"]["frame_hz"],
                                                                   cell.tcp_pose()[0])
        self.recording = Recording() if keep else None
        self.progress: list[float] = []
        self.stages: list[int] = []
        self.previous: np.ndarray | None = None      # last frame's wrench samples
        self.frame: Frame | None = None
        self.observation: dict[str, np.ndarray] = {}
        self.outcome.setup_s = time.perf_counter() - start

    def observe(self, rgb: bool) -> bool:
        """Drive the task's perturbations and observe frame k; True when the trial has ended."""
        start = time.perf_counter()
        try:
            self.task.before_frame(self.loop)
            frame = self.frame = self.loop.observe()
        except Exception as exc:
            return self.end(f"simulation error: {type(exc).__name__}: {exc}")
        finally:
            self.outcome.sim_s += time.perf_counter() - start
        recent = np.repeat(frame.wrench, 4, 0) if self.previous is None else np.r_[self.previous[1:], frame.wrench]
        self.observation = {"tactile": frame.tactile, "wrench": recent, "state": frame.state}
        if rgb:
            self.observation["rgb"] = frame.rgb
        return False

    def step(self, action: np.ndarray, policy_done: bool) -> bool:
        """Advance one frame with `action`; True when the trial has ended."""
        start = time.perf_counter()
        try:
            if not np.all(np.isfinite(action)):
                return self.end(f"non-finite action: NaN or inf at t = {self.frame.time:.3f} s")
            pos, rot, width = command_from_action(action, self.frame.state)
            frame = self.loop.advance(pos, rot, width)
            self.task.after_frame(self.loop)
        except SimulationUnstable as exc:
            return self.end(f"unstable simulation: {exc}")
        except Exception as exc:                       # a MuJoCo error, a task bug: this trial only
            return self.end(f"simulation error: {type(exc).__name__}: {exc}")
        finally:
            self.outcome.sim_s += time.perf_counter() - start
        self.previous = frame.wrench
        self.outcome.frames += 1
        if self.recording is not None:
            self.recording.frames.append(frame)
            self.progress.append(self.task.score)
            self.stages.append(self.task.stage)
        failure = self._ending(policy_done)
        if self.timeline is not None:
            self.timeline.sample(self.outcome.frames, self.task, last=failure is not None)
        return False if failure is None else self.end(failure)

    def _ending(self, policy_done: bool) -> str | None:
        """Why the trial ends after this frame ("" on success), or None while it goes on."""
        if self.task.success:
            return ""
        if policy_done:
            return "the policy finished without success"
        if self.outcome.frames >= self.horizon:
            return "timeout"
        return None

    def end(self, failure: str) -> bool:
        out, task = self.outcome, self.task
        timeline = self.timeline.as_record() if self.timeline is not None and self.timeline.progress else None
        times = (task.events[0].time, task.events[0].recovery_time) if task.events else (None, None)
        out.result = replace(out.result, score=float(task.score), success=bool(task.success) and not failure,
                             stage=int(task.stage), perturbation_time=times[0], recovery_time=times[1],
                             failure=failure, timeline=timeline)
        if self.recording is not None and self.recording.frames:
            out.episode = self._episode()
        return True

    def _episode(self) -> Episode:
        arrays = self.recording.stack()
        arrays.update({"privileged/progress": np.array(self.progress, np.float32),
                       "privileged/stage": np.array(self.stages, np.int8)})
        result = self.outcome.result
        attrs = {"tfs_version": __version__, "task": self.task.spec["name"], "seed": result.seed,
                 "score": result.score, "success": result.success, "failure": result.failure,
                 "events": [e.as_dict() for e in self.task.events]}
        return Episode(arrays, attrs)


class _Rerun(Exception):
    """The policy raised in a batch: rerun these trials alone."""

    def __init__(self, trials: list[tuple[int, int]]):
        self.trials = trials


def run_trials(policy, spec: dict, sim_cfg: dict, trials: list[tuple[int, int]], on_outcome: Callable[[Outcome], None],
               cameras: CameraPool | None = None, keep_frames: bool = False, timeline_hz: int | None = None) -> None:
    """Run (trial, seed) pairs in lockstep; `on_outcome` is called as each trial ends. `cameras`
    renders the wrist view (for a policy that needs RGB, or for videos); `keep_frames` keeps
    each trial's frames in its outcome (for videos); `timeline_hz` samples each trial's timeline
    (`tfs_cli.bench.timeline`; None: none). Each outcome's `batch` is (first trial, rows) of the
    lockstep batch it ran in."""
    try:
        _lockstep(policy, spec, sim_cfg, trials, on_outcome, cameras, keep_frames, timeline_hz)
    except _Rerun as rerun:
        for trial in rerun.trials:
            run_trials(policy, spec, sim_cfg, [trial], on_outcome, cameras, keep_frames, timeline_hz)


def _lockstep(policy, spec, sim_cfg, trials, on_outcome, cameras, keep_frames, timeline_hz) -> None:
    rows = []
    for trial, seed in trials:
        try:
            rows.append(Row(len(rows), trial, seed, spec, sim_cfg, cameras, keep_frames, timeline_hz))
        except Exception as exc:                       # the trial cannot start: recorded, the others run
            on_outcome(Outcome(TrialRecord(trial=trial, seed=seed, failure=f"setup error: {type(exc).__name__}: {exc}")))
    if not rows:
        return
    for row in rows:
        row.outcome.batch = (trials[0][0], len(trials))
    seeds = [row.outcome.result.seed for row in rows]
    if getattr(policy, "privileged", False):
        policy.reset(seeds, [row.task for row in rows])
    else:
        policy.reset(seeds)
    rgb = bool(getattr(policy, "needs_rgb", True))
    running = list(rows)
    while running:
        running = _observe(running, rgb, on_outcome)
        if not running:
            return
        observation = stack_observations(rows, running[0].observation)
        start = time.perf_counter()
        try:
            actions = np.asarray(policy.act(observation), np.float64).reshape(len(rows), 7)
        except Exception as exc:
            if len(rows) > 1:
                raise _Rerun([(row.outcome.result.trial, row.outcome.result.seed) for row in running]) from exc
            running[0].end(f"policy error: {type(exc).__name__}: {exc}")
            on_outcome(running[0].outcome)
            return
        latency = time.perf_counter() - start
        replanned = _replanned(policy)
        done = getattr(policy, "done", None)
        still = []
        for row in running:
            out = row.outcome
            out.policy_s += latency / len(running)
            out.latencies.append(latency)
            if replanned:
                out.replans.append(latency)
            if row.step(actions[row.index], done is not None and bool(done[row.index])):
                on_outcome(out)
            else:
                still.append(row)
        running = still


def _observe(running: list[Row], rgb: bool, on_outcome) -> list[Row]:
    """Observe every running row; those that fail doing so end here."""
    still = []
    for row in running:
        if row.observe(rgb):
            on_outcome(row.outcome)
        else:
            still.append(row)
    return still


def stack_observations(rows: list[Row], reference: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The batch's observation; a row that ended keeps its last one (zeros if it never had one)."""
    return {key: np.stack([row.observation.get(key, np.zeros_like(value)) for row in rows])
            for key, value in reference.items()}


def _replanned(policy) -> bool:
    """Whether the last call re-planned: `last_latency` is (seconds, replanned)."""
    return bool(getattr(policy, "last_latency", (0.0, False))[1])
