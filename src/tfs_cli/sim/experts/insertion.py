"""Scripted demonstrator for Wire Insertion.

Its estimate of the hole is the true (delayed) position plus a random error of up to
`perception.position` (`EstimateError`), so it finds the hole by touch (`HoleSearch`): approach 1 cm above the
estimate at `approach_speed` and hold there one second, descend until the wire pushes back,
spiral around the estimate under light force until it sees the tip drop below the rim
(privileged), push to full depth, hold.
"""

from __future__ import annotations

import numpy as np

from tfs_cli.sim.actions import tcp_pose
from tfs_cli.sim.experts.common import Approach, DelayedView, EstimateError, HoleSearch, TaredForce
from tfs_cli.sim.loop import Frame
from tfs_cli.sim.tasks.insertion import Insertion


class InsertionExpert:
    """act(frame) → (TCP position, TCP rotation, gripper width) for the coming frame."""

    def __init__(self, task: Insertion, frame_hz: int = 30):
        self.task, self.cfg, self.dt = task, task.params["expert"], 1.0 / frame_hz
        self.view = DelayedView(task.rim, self.cfg["reaction_delay"], frame_hz)
        self.force = TaredForce()
        estimate = EstimateError(self.cfg["perception"], task.rng)
        self.error, self.estimate_error = estimate.offset[:2], estimate.as_dict()
        self.search = HoleSearch(self.cfg, self.dt, height=0.01)
        self.phase, self.timer = "approach", 0
        self.approach: Approach | None = None
        self.done = False

    def act(self, frame: Frame) -> tuple[np.ndarray, np.ndarray, float]:
        task = self.task
        rim = self.view.step()
        force = self.force(frame)
        self.timer += 1
        if self.phase == "approach":
            goal, rot = task.tool_pose(rim[:2] + self.error, self.search.height)
            if self.approach is None:
                self.approach = Approach(tcp_pose(frame.state)[0], self.cfg["approach_speed"], self.dt)
            target = self.approach.step(goal)
            if not self.approach.reached(goal):
                self.timer = 0
            elif self.timer > 30:
                self.phase = "search"
            return target, rot, 0.0
        if self.phase == "search":
            in_hole = task.tip()[2] < task.rim()[2] - 0.002      # the demonstrator sees the tip drop in
            self.search.step(force, in_hole, task.inserted, -task.params["socket"]["insertion_depth"] - 0.012)
            if self.search.phase == "finished":
                self.phase, self.timer = "hold", 0
        elif self.phase == "hold":
            self.done = self.timer > 10
        xy = rim[:2] + self.error + self.search.offset()
        return (*task.tool_pose(xy, self.search.height), 0.0)
