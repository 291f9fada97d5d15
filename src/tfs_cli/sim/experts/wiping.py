"""Scripted demonstrator for Vase Wiping: the sweep expert on the vase's arc.

It tracks the vase centre (delayed, with the episode's estimate error in the table plane; the
force loop finds the surface) and keeps the sponge normal to the arc at the path
coordinate s (arc length from the start), sweeping a little past both ends.
"""

from __future__ import annotations

import numpy as np

from tfs_cli.sim.experts.sweep import SweepExpert
from tfs_cli.sim.tasks.wiping import Wiping


class WipingExpert(SweepExpert):
    task: Wiping
    overshoot = 0.012         # m of arc past each end: the contact point trails the tool under friction,
    #                           and the estimate error shifts the path by up to `perception.position`

    def view(self) -> np.ndarray:
        return self.task.vase_centre() + self.estimate.offset

    def pose(self, s: float, depth: float, view: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        task = self.task
        return task.tool_pose(s / task.radius - task.half_angle, depth, view)
