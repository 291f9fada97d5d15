"""Scripted demonstrator for Vase Wiping.

Sees the vase pose with a reaction delay (privileged state, as a demonstrator's eyes) and feels
the normal force through the wrist F/T (tared after the grasp). Phases: approach above the
arc's start, descend until the sponge touches (> 1 N), wipe along the arc at constant speed
while an integral force controller holds the target force by moving the sponge along the
surface normal, sweep back and forth until every bin is wiped (after a perturbation this
re-wipes what was missed), lift off.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from tfs_cli.sim.loop import Frame
from tfs_cli.sim.tasks.wiping import Wiping


class WipingExpert:
    """act(frame) → (TCP position, TCP rotation, gripper width) for the coming frame."""

    def __init__(self, task: Wiping, frame_hz: int = 30):
        self.task = task
        self.cfg = task.params["expert"]
        self.dt = 1.0 / frame_hz
        self.phase = "approach"
        self.phi = -task.half_angle
        self.direction = 1.0
        self.depth = -0.03                     # m the sponge face is commanded into the surface
        self.tare: list[float] = []
        self.bias = 0.0
        delay = max(1, int(round(self.cfg["reaction_delay"] * frame_hz)))
        self.seen = deque([task.vase_centre()] * delay, maxlen=delay)
        self.timer = 0
        self.done = False

    def normal_force(self, frame: Frame) -> float:
        """Normal force (N) along the tool axis: the surface pushes the sponge against the tool's +z."""
        return float(-frame.wrench[:, 2].mean() - self.bias)

    def act(self, frame: Frame) -> tuple[np.ndarray, np.ndarray, float]:
        task, cfg = self.task, self.cfg
        centre = self.seen[0]
        self.seen.append(task.vase_centre())
        if len(self.tare) < 5:                 # tare the F/T with the tool hanging in free space
            self.tare.append(float(-frame.wrench[:, 2].mean()))
            self.bias = float(np.mean(self.tare))
        force = self.normal_force(frame)
        if self.phase == "approach":
            self.depth = -0.03
            self.timer += 1
            if self.timer > 30:
                self.phase = "descend"
        elif self.phase == "descend":
            self.depth += 0.01 * self.dt
            if force > 1.0:
                self.phase = "wipe"
        elif self.phase in ("wipe", "lift"):
            if self.phase == "wipe":
                self._regulate(force)
                self._advance()
            else:
                self.depth -= 0.05 * self.dt
                self.done = self.depth < -0.05
        return (*task.tool_pose(self.phi, self.depth, centre), 0.0)

    def _regulate(self, force: float) -> None:
        self.depth += self.cfg["force_gain"] * (self.cfg["force"] - force) * self.dt * 30
        self.depth = float(np.clip(self.depth, -0.03, 0.04))

    def _advance(self) -> None:
        task = self.task
        if task.coverage.score >= 1.0 - 1e-9:
            self.phase = "lift"
            return
        self.phi += self.direction * self.cfg["speed"] / task.radius * self.dt
        if abs(self.phi) > task.half_angle:
            self.phi = float(np.clip(self.phi, -task.half_angle, task.half_angle))
            self.direction *= -1.0
