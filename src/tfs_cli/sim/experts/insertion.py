"""Scripted demonstrator for Wire Insertion.

Its estimate of the hole is the true (delayed) position plus a random error of up to
`perception_error`, so it finds the hole by touch: descend until the tip touches (F/T), then
follow an outward spiral around the estimate while an integral force controller holds a light
downward force; when it sees the tip drop below the rim (privileged), it pushes straight down
to full depth (back to the search if it jams).
"""

from __future__ import annotations

import numpy as np

from tfs_cli.sim.experts.sweep import DelayedView, TaredForce
from tfs_cli.sim.loop import Frame
from tfs_cli.sim.tasks.insertion import Insertion


class InsertionExpert:
    """act(frame) → (TCP position, TCP rotation, gripper width) for the coming frame."""

    def __init__(self, task: Insertion, frame_hz: int = 30):
        self.task, self.cfg, self.dt = task, task.params["expert"], 1.0 / frame_hz
        self.view = DelayedView(task.rim, self.cfg["reaction_delay"], frame_hz)
        self.force = TaredForce()
        angle = task.rng.uniform(0, 2 * np.pi)
        self.error = self.cfg["perception_error"] * np.sqrt(task.rng.random()) * np.array([np.cos(angle), np.sin(angle)])
        self.phase, self.timer = "approach", 0
        self.height = 0.01            # commanded tip height above the rim (m)
        self.arc = 0.0                # distance travelled along the search spiral (m)
        self.done = False

    def _spiral(self) -> np.ndarray:
        """Offset (2,) m along an Archimedean spiral r = pitch·θ/2π at arc length `arc`."""
        pitch = self.cfg["search_pitch"]
        theta = np.sqrt(4 * np.pi * self.arc / pitch) if self.arc > 0 else 0.0
        radius = pitch * theta / (2 * np.pi)
        return radius * np.array([np.cos(theta), np.sin(theta)])

    def act(self, frame: Frame) -> tuple[np.ndarray, np.ndarray, float]:
        task, cfg = self.task, self.cfg
        rim = self.view.step()
        force = self.force(frame)
        self.timer += 1
        in_hole = task.tip()[2] < task.rim()[2] - 0.002      # privileged: the demonstrator sees the tip drop in
        if self.phase == "approach" and self.timer > 30:
            self.phase = "descend"
        elif self.phase == "descend":
            self.height -= 0.01 * self.dt
            if in_hole:
                self.phase = "insert"
            elif force > cfg["touch_force"]:
                self.phase = "search"
        elif self.phase == "search":
            self.height -= cfg["force_gain"] * (cfg["press_force"] - force)
            self.height = float(np.clip(self.height, -0.006, 0.004))
            self.arc += cfg["search_speed"] * self.dt
            if in_hole:
                self.phase = "insert"
        elif self.phase == "insert":
            self.height -= 0.01 * self.dt
            depth = task.params["socket"]["insertion_depth"]
            if force > 3.0 * cfg["press_force"] and not in_hole:   # stuck on the rim after all: search on
                self.phase, self.height = "search", 0.0
            elif task.inserted or self.height < -depth - 0.012:
                self.phase, self.timer = "hold", 0
        elif self.phase == "hold":
            self.done = self.timer > 10
        xy = rim[:2] + self.error + (self._spiral() if self.phase in ("search", "insert", "hold") else 0.0)
        return (*task.tool_pose(xy, self.height), 0.0)
