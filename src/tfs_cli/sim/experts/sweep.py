"""The demonstrator both sliding-contact tasks share: find the surface, sweep the path under
force control until every bin counts, leave.

It sees the scene with a reaction delay (privileged state, as a demonstrator's eyes) and feels
contact through the wrist F/T, tared with the tool hanging in free space. Phases:
  approach  hold above the path's start for one second;
  descend   press toward the surface until the normal force exceeds `touch_force`;
  sweep     advance along the path at `expert.speed` while an integral controller moves the
            tool along the surface normal to hold `expert.force`; reverse at the ends, so
            bins missed after a perturbation are swept again, until the task's coverage is full;
  lift      back off the surface; then done.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from tfs_cli.sim.experts.common import DelayedView, TaredForce
from tfs_cli.sim.loop import Frame
from tfs_cli.sim.tasks.base import Task


class SweepExpert:
    """act(frame) → (TCP position, TCP rotation, gripper width) for the coming frame."""

    start_depth = -0.03       # m: the approach holds the tool this far off the surface
    descend_speed = 0.01      # m/s
    touch_force = 1.0         # N
    overshoot = 0.0           # m past each end of the path
    lift_to = -0.05           # m off the surface when done

    def __init__(self, task: Task, frame_hz: int = 30):
        self.task = task
        self.cfg = task.params["expert"]
        self.dt = 1.0 / frame_hz
        self.phase = "approach"
        self.s = 0.0
        self.direction = 1.0
        self.depth = self.start_depth
        self.seen = DelayedView(self.view, self.cfg["reaction_delay"], frame_hz)
        self.normal_force = TaredForce()
        self.timer = 0
        self.done = False

    # --- what a task supplies ------------------------------------------------------------------
    def view(self) -> Any:
        """The scene state the demonstrator tracks (delayed by `reaction_delay`)."""
        raise NotImplementedError

    def pose(self, s: float, depth: float, view: Any) -> tuple[np.ndarray, np.ndarray]:
        """TCP target at path coordinate `s` (m), pressed `depth` m into the surface."""
        raise NotImplementedError

    @property
    def path_length(self) -> float:
        return self.task.coverage.length

    # --- the shared behaviour ------------------------------------------------------------------
    def act(self, frame: Frame) -> tuple[np.ndarray, np.ndarray, float]:
        view = self.seen.step()
        force = self.normal_force(frame)
        if self.phase == "approach":
            self.timer += 1
            self.phase = "descend" if self.timer > 30 else "approach"
        elif self.phase == "descend":
            self.depth += self.descend_speed * self.dt
            self.phase = "sweep" if force > self.touch_force else "descend"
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
