"""The demonstrator both sliding-contact tasks share: find the surface, sweep the path under
force control until every bin counts, leave.

It sees the scene with a reaction delay and the episode's estimate error (`EstimateError`: a
few millimetres and degrees, as a demonstrator's eyes) and feels contact through the wrist F/T,
tared with the tool hanging in free space; the contact closes what the estimate misses. Phases:
  approach  move from the start pose to above the path's start at `approach_speed` (and
            `turn_speed`), then hold there for one second;
  descend   press toward the surface until the normal force exceeds `touch_force`; a touch
            more than `miss_depth` short of the estimated surface (the card on a wall's top)
            lifts and retries beside the estimate (`retry`), stepping outward across the path;
  sweep     advance along the path at `expert.speed` while an integral controller moves the
            tool along the surface normal to hold `expert.force`; reverse at the ends, so
            bins missed after a perturbation are swept again, until the task's coverage is full;
  lift      back off the surface; then done.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from tfs_cli.sim.actions import tcp_pose
from tfs_cli.sim.experts.common import DelayedView, EstimateError, PoseApproach, TaredForce
from tfs_cli.sim.loop import Frame
from tfs_cli.sim.tasks.base import Task


class SweepExpert:
    """act(frame) → (TCP position, TCP rotation, gripper width) for the coming frame."""

    start_depth = -0.03       # m: the approach holds the tool this far off the surface
    descend_speed = 0.01      # m/s
    touch_force = 1.0         # N
    overshoot = 0.0           # m past each end of the path
    lift_to = -0.05           # m off the surface when done
    miss_depth: float | None = None   # m: a touch above this depth is a miss (None: never)
    retry_step = 0.0015       # m across the path between retries

    def __init__(self, task: Task, frame_hz: int = 30):
        self.task = task
        self.cfg = task.params["expert"]
        self.dt = 1.0 / frame_hz
        self.phase = "approach"
        self.s = 0.0
        self.direction = 1.0
        self.depth = self.start_depth
        self.lateral, self.retries = 0.0, 0       # m across the path from the estimate
        self.touched_at = self.depth              # m: the depth of the last touch
        self.estimate = EstimateError(self.cfg["perception"], task.rng)
        self.estimate_error = self.estimate.as_dict()
        self.approach: PoseApproach | None = None
        self.seen = DelayedView(self.view, self.cfg["reaction_delay"], frame_hz)
        self.normal_force = TaredForce()
        self.timer = 0
        self.done = False

    # --- what a task supplies ------------------------------------------------------------------
    def view(self) -> Any:
        """The scene state the demonstrator tracks, with `self.estimate`'s error (delayed by
        `reaction_delay`)."""
        raise NotImplementedError

    def pose(self, s: float, depth: float, view: Any) -> tuple[np.ndarray, np.ndarray]:
        """TCP target at path coordinate `s` (m), pressed `depth` m into the surface, shifted
        `self.lateral` m across the path."""
        raise NotImplementedError

    @property
    def path_length(self) -> float:
        return self.task.coverage.length

    # --- the shared behaviour ------------------------------------------------------------------
    def act(self, frame: Frame) -> tuple[np.ndarray, np.ndarray, float]:
        view = self.seen.step()
        force = self.normal_force(frame)
        if self.phase == "approach":
            goal, goal_rot = self.pose(self.s, self.depth, view)
            if self.approach is None:
                self.approach = PoseApproach(*tcp_pose(frame.state), self.cfg["approach_speed"],
                                             np.deg2rad(self.cfg["turn_speed"]), self.dt)
            target = self.approach.step_pose(goal, goal_rot)
            self.timer = self.timer + 1 if self.approach.reached_pose(goal, goal_rot) else 0
            self.phase = "descend" if self.timer > 30 else "approach"
            return (*target, 0.0)
        elif self.phase == "descend":
            self.depth += self.descend_speed * self.dt
            if force > self.touch_force:
                missed = self.miss_depth is not None and self.depth < self.miss_depth
                self.phase = "retry" if missed else "sweep"
                self.touched_at = self.depth
        elif self.phase == "retry":               # lift off the wall, step across, descend again
            self.depth -= self.descend_speed * self.dt
            if self.depth < self.touched_at - 0.004:
                self.retries += 1
                k = (self.retries + 1) // 2
                self.lateral = (1 if self.retries % 2 else -1) * k * self.retry_step
                self.phase = "descend"
        elif self.phase == "sweep":
            self.depth += self.cfg["force_gain"] * (self.cfg["force"] - force)
            self.depth = float(np.clip(self.depth, -0.03, 0.04))
            self._advance()
        elif self.phase == "lift":
            self.depth -= 0.05 * self.dt
            self.done = self.depth < self.lift_to
        return (*self.pose(self.s, self.depth, view), 0.0)

    def _advance(self) -> None:
        if self.task.coverage.score >= 1.0 - 1e-9:
            self.phase = "lift"
            return
        start, end = -self.overshoot, self.path_length + self.overshoot
        self.s += self.direction * self.cfg["speed"] * self.dt
        if not start <= self.s <= end:
            self.s = float(np.clip(self.s, start, end))
            self.direction *= -1.0
