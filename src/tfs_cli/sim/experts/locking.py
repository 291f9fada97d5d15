"""Scripted demonstrator for Bulb Insertion & Locking.

Sees the socket's pose with a reaction delay and the episode's estimate error (`EstimateError`:
millimetres off and degrees of yaw) and feels contact through the wrist F/T (tared after the
grasp); the chamfered rim and the entries' width take up the error. Phases: approach above the
estimated socket with the pins over the entries, moving at `approach_speed` and turning at
`turn_speed`, then holding one second; descend
until the base seats (the force rises above `insert_force`); if it met the rim instead (the
base still `rim_lift` above the floor: the yaw estimate put the pins beside the entries),
press lightly and turn to and fro, wider each time, until the pins drop into the entries; twist along the channels at
`twist_speed` while an integral force controller holds `press_force` down, until the bulb
locks (it feels the detent click: the task's lock) or the twist reaches 10° past the lock
angle; open the gripper; lift away.
"""

from __future__ import annotations

import numpy as np

from tfs_cli.sim.actions import tcp_pose
from tfs_cli.sim.experts.common import DelayedView, EstimateError, PoseApproach, TaredForce
from tfs_cli.sim.loop import Frame
from tfs_cli.sim.tasks.locking import Locking


class LockingExpert:
    """act(frame) → (TCP position, TCP rotation, gripper width) for the coming frame."""

    def __init__(self, task: Locking, frame_hz: int = 30):
        self.task, self.cfg, self.dt = task, task.params["expert"], 1.0 / frame_hz
        self.estimate = EstimateError(self.cfg["perception"], task.rng)
        self.estimate_error = self.estimate.as_dict()
        self.view = DelayedView(self._seen, self.cfg["reaction_delay"], frame_hz)
        self.force = TaredForce()
        self.phase, self.timer = "approach", 0
        self.approach: PoseApproach | None = None
        self.lift, self.twist, self.width = 0.03, 0.0, 0.0
        self.entry = 0.0                               # twist (rad) at which the pins went down the entries
        self.seek_dir, self.seek_amplitude = 1.0, np.deg2rad(self.cfg["seek_step"])
        self.done = False

    def _seen(self) -> tuple[np.ndarray, float]:
        origin, yaw = self.task.socket_pose()
        return origin + self.estimate.offset, yaw + self.estimate.yaw

    def _press(self, force: float, ceiling: float) -> None:
        """Integral force control of the bulb's height: hold `press_force` down."""
        self.lift -= self.cfg["force_gain"] * (self.cfg["press_force"] - force)
        self.lift = float(np.clip(self.lift, -0.01, ceiling))

    def _seek(self) -> None:
        """Turn at `seek_speed` between ±amplitude around the estimate, the amplitude growing by
        `seek_step` at each reversal up to `seek_range` (all deg)."""
        cfg = self.cfg
        self.twist += self.seek_dir * np.deg2rad(cfg["seek_speed"]) * self.dt
        if abs(self.twist) >= self.seek_amplitude:
            self.twist = float(np.sign(self.twist) * self.seek_amplitude)
            self.seek_dir *= -1.0
            self.seek_amplitude = min(self.seek_amplitude + np.deg2rad(cfg["seek_step"]), np.deg2rad(cfg["seek_range"]))

    def act(self, frame: Frame) -> tuple[np.ndarray, np.ndarray, float]:
        task, cfg = self.task, self.cfg
        pose = self.view.step()
        force = self.force(frame)
        lock = np.deg2rad(task.params["socket"]["lock_angle"])
        self.timer += 1
        goal, rot = task.bulb_pose(self.twist, self.lift, pose)
        if self.phase == "approach":
            if self.approach is None:
                self.approach = PoseApproach(*tcp_pose(frame.state), cfg["approach_speed"],
                                             np.deg2rad(cfg["turn_speed"]), self.dt)
            target, turned = self.approach.step_pose(goal, rot)
            if not self.approach.reached_pose(goal, rot):
                self.timer = 0
            elif self.timer > 30:
                self.phase = "descend"
            return target, turned, self.width
        elif self.phase == "descend":
            self.lift -= 0.01 * self.dt
            if force > cfg["insert_force"]:
                self.phase = "seek" if self.lift > cfg["rim_lift"] else "twist"
        elif self.phase == "seek":                    # the pins sit on the rim: turn to and fro until they drop
            self._press(force, 0.03)
            self._seek()
            if self.lift < cfg["rim_lift"] - 0.004:
                self.phase, self.entry = "descend", self.twist
        elif self.phase == "twist":
            self._press(force, 0.01)
            end = self.entry + lock + np.deg2rad(10.0)
            self.twist = min(self.twist + np.deg2rad(cfg["twist_speed"]) * self.dt, end)
            if task.locked or self.twist >= end:
                self.phase, self.timer = "release", 0
        elif self.phase == "release":
            self.width = 0.085
            if self.timer > 15:
                self.phase = "lift"
        elif self.phase == "lift":
            self.lift += 0.05 * self.dt
            self.done = self.lift > 0.06
        return (*task.bulb_pose(self.twist, self.lift, pose), self.width)
