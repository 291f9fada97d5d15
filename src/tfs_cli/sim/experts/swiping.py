"""Scripted demonstrator for Card Swiping: the sweep expert along the reader's slot.

It tracks the reader's pose (delayed, with the episode's estimate error in position and yaw),
keeps the card along the slot, presses its lower edge
lightly onto the slot floor, and sweeps a little past both ends because the card lags its
target by the drag over the arm's stiffness. A card that lands on a wall's top (the touch comes
more than half the slot's depth early) is lifted and set down again beside the estimate, a
step further out each time, until it drops in; the chamfered rim guides it the last millimetre.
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
    overshoot = 0.016         # m: the card lags its target by the drag, and the estimate is off along the slot
    lift_to = -0.03

    def __init__(self, task: Swiping, frame_hz: int = 30):
        self.miss_depth = -task.params["reader"]["slot_depth"] / 2
        super().__init__(task, frame_hz)

    def view(self) -> tuple[np.ndarray, float]:
        origin, yaw = self.task.reader_pose()
        return origin + self.estimate.offset, yaw + self.estimate.yaw

    def pose(self, s: float, depth: float, view: tuple[np.ndarray, float]) -> tuple[np.ndarray, np.ndarray]:
        origin, yaw = view
        across = np.array([-np.sin(yaw), np.cos(yaw), 0.0]) * self.lateral
        return self.task.card_along(s, -depth, (origin + across, yaw))
