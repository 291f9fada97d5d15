"""Scripted demonstrator for Card Swiping: the sweep expert along the reader's slot.

It tracks the reader's pose (delayed), keeps the card along the slot, presses its lower edge
lightly onto the slot floor, and sweeps a little past both ends because the card lags its
target by the drag over the arm's stiffness.
"""

from __future__ import annotations

import numpy as np

from tfs_cli.sim.experts.sweep import SweepExpert
from tfs_cli.sim.tasks.swiping import Swiping


class SwipingExpert(SweepExpert):
    task: Swiping
    start_depth = -0.02
    descend_speed = 0.015
    touch_force = 0.8
    overshoot = 0.008
    lift_to = -0.03

    def view(self) -> tuple[np.ndarray, float]:
        return self.task.reader_pose()

    def pose(self, s: float, depth: float, view: tuple[np.ndarray, float]) -> tuple[np.ndarray, np.ndarray]:
        return self.task.card_along(s, -depth, view)
