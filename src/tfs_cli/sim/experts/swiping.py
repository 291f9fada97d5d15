"""Scripted demonstrator for Card Swiping.

Sees the reader's pose with a reaction delay and feels the card touching the slot floor
through the wrist F/T (tared after the grasp). Phases: approach above the slot's start with
the card along the slot, descend until the card touches the floor (> 0.8 N), swipe along the
slot at constant speed while an integral force controller holds a light downward force,
sweep back and forth until every bin counts (after a perturbation this re-swipes what was
missed), lift out.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from tfs_cli.sim.loop import Frame
from tfs_cli.sim.tasks.swiping import Swiping


OVERSHOOT = 0.008      # m


class SwipingExpert:
    """act(frame) → (TCP position, TCP rotation, gripper width) for the coming frame."""

    def __init__(self, task: Swiping, frame_hz: int = 30):
        self.task = task
        self.cfg = task.params["expert"]
        self.dt = 1.0 / frame_hz
        self.phase = "approach"
        self.s = 0.0
        self.direction = 1.0
        self.lift = 0.02
        self.tare: list[float] = []
        self.bias = 0.0
        delay = max(1, int(round(self.cfg["reaction_delay"] * frame_hz)))
        self.seen = deque([task.reader_pose()] * delay, maxlen=delay)
        self.timer = 0
        self.done = False

    def act(self, frame: Frame) -> tuple[np.ndarray, np.ndarray, float]:
        task, cfg = self.task, self.cfg
        pose = self.seen[0]
        self.seen.append(task.reader_pose())
        if len(self.tare) < 5:
            self.tare.append(float(-frame.wrench[:, 2].mean()))
            self.bias = float(np.mean(self.tare))
        force = float(-frame.wrench[:, 2].mean() - self.bias)
        if self.phase == "approach":
            self.timer += 1
            if self.timer > 30:
                self.phase = "descend"
        elif self.phase == "descend":
            self.lift -= 0.015 * self.dt
            if force > 0.8:
                self.phase = "swipe"
        elif self.phase == "swipe":
            self.lift -= cfg["force_gain"] * (cfg["force"] - force) * self.dt * 30
            self.lift = float(np.clip(self.lift, -0.01, 0.01))
            self._advance()
        elif self.phase == "lift":
            self.lift += 0.05 * self.dt
            self.done = self.lift > 0.03
        return (*task.card_along(self.s, self.lift, pose), 0.0)

    def _advance(self) -> None:
        task = self.task
        if task.coverage.score >= 1.0 - 1e-9:
            self.phase = "lift"
            return
        # sweep a little past both ends: the card lags its target by the drag over the arm's stiffness
        start, end = -OVERSHOOT, task.travel + OVERSHOOT
        self.s += self.direction * self.cfg["speed"] * self.dt
        if not start <= self.s <= end:
            self.s = float(np.clip(self.s, start, end))
            self.direction *= -1.0
