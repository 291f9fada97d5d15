"""Scripted demonstrator for the contact primitives.

Descends until it feels the surface, then runs the episode's primitive under integral force
control of the object's normal force (a press follows a raised-cosine force profile; a twist
turns about the vertical and back; a slide travels along a heading and back), then lifts.
"""

from __future__ import annotations

import numpy as np

from tfs_cli.sim.experts.common import DelayedView, TaredForce
from tfs_cli.sim.loop import Frame
from tfs_cli.sim.tasks.primitives import Primitives


class PrimitivesExpert:
    """act(frame) → (TCP position, TCP rotation, gripper width) for the coming frame."""

    def __init__(self, task: Primitives, frame_hz: int = 30):
        self.task, self.cfg, self.dt, self.hz = task, task.params["expert"], 1.0 / frame_hz, frame_hz
        self.view = DelayedView(task.patch_top, self.cfg["reaction_delay"], frame_hz)
        self.force = TaredForce()
        self.phase, self.timer, self.t = "approach", 0, 0.0
        self.depth, self.offset, self.yaw = -0.03, np.zeros(2), 0.0
        self.done = False
        p = task.params[task.primitive]
        self.motion = p
        if task.primitive == "press":
            self.duration = p["cycles"] * p["period"]
        elif task.primitive == "twist":
            self.sign = 1.0 if task.rng.random() < 0.5 else -1.0
            self.duration = 2 * p["angle"] / p["speed"]
        else:
            self.duration = 2 * p["distance"] / p["speed"]

    def target_force(self) -> float:
        p, t = self.motion, self.t
        if self.task.primitive == "press":
            return 1.0 + (p["peak_force"] - 1.0) * 0.5 * (1 - np.cos(2 * np.pi * t / p["period"]))
        return p["force"]

    def _move(self) -> None:
        p, t, half = self.motion, self.t, self.duration / 2
        travel = 1.0 - abs(t - half) / half                      # 0 → 1 → 0 over the motion
        if self.task.primitive == "twist":
            self.yaw = self.sign * np.deg2rad(p["angle"]) * travel
        elif self.task.primitive == "slide":
            heading = np.deg2rad(p["heading"])
            self.offset = p["distance"] * travel * np.array([np.cos(heading), np.sin(heading)])

    def act(self, frame: Frame) -> tuple[np.ndarray, np.ndarray, float]:
        task, cfg = self.task, self.cfg
        top = self.view.step()
        force = self.force(frame)
        self.timer += 1
        if self.phase == "approach" and self.timer > 30:
            self.phase = "descend"
        elif self.phase == "descend":
            self.depth += 0.01 * self.dt
            if force > cfg["touch_force"]:
                self.phase, task.active = "act", True
        elif self.phase == "act":
            self.depth += cfg["force_gain"] * (self.target_force() - force)
            self.depth = float(np.clip(self.depth, -0.02, 0.03))
            self.t += self.dt
            self._move()
            if self.t >= self.duration:
                self.phase, task.active = "lift", False
        elif self.phase == "lift":
            self.depth -= 0.05 * self.dt
            self.done = self.depth < -0.04
        return (*task.pose(self.offset, self.yaw, self.depth, top), 0.0)
