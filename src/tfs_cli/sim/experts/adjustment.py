"""Scripted demonstrator for Tube Adjustment & Insertion.

It sees the fixture and the rack with a reaction delay and the episode's estimate errors
(`EstimateError`, one per object); touch closes the rest. Stage 1: it sees which way the tube
leans, moves at `approach_speed` above the fixture and lowers the tube's end beside it on the side the end leans away from, loosens the
grip (a wider width command: the gripper's position servo then squeezes about `adjust_grip`),
and pushes the end against the fixture so the tube turns between the pads; when the tube is upright it closes the grip again
and holds still. If it sees the fixture move (more than `replan_shift`: the perturbation of
`adjustment_p`) before the tube is upright, it grips and sets the push up again beside the
fixture's new place; if the tube is upright already, it keeps it so and regrips. A push stops
when the tube is upright or has turned past it. Stage 2: it lifts, carries the tube's end over the rack's hole (seen with a
reaction delay) at `approach_speed`, turned to the hole's yaw, finds the hole by touch (`HoleSearch`), pushes in,
lets go, lifts away.
"""

from __future__ import annotations

import numpy as np

from tfs_cli.sim.actions import tcp_pose
from tfs_cli.sim.experts.common import Approach, DelayedView, EstimateError, HoleSearch, TaredForce
from tfs_cli.sim.loop import Frame
from tfs_cli.sim.tasks.adjustment import Adjustment

GRIPPER_KP = 3000.0      # N/m of the gripper's width servo (gripper.xml)


class AdjustmentExpert:
    """act(frame) → (TCP position, TCP rotation, gripper width) for the coming frame."""

    def __init__(self, task: Adjustment, frame_hz: int = 30):
        self.task, self.cfg, self.dt = task, task.params["expert"], 1.0 / frame_hz
        self.fixture_error = EstimateError(self.cfg["perception"], task.rng)
        self.rack_error = EstimateError(self.cfg["perception"], task.rng)
        self.estimate_error = {**self.fixture_error.as_dict("fixture_"), **self.rack_error.as_dict("rack_")}
        self.view = DelayedView(lambda: self._seen(task.rack_pose(), self.rack_error), self.cfg["reaction_delay"],
                                frame_hz)
        self.fixture_view = DelayedView(lambda: self._seen(task.fixture_pose(), self.fixture_error),
                                        self.cfg["reaction_delay"], frame_hz)
        self.force = TaredForce()
        self.phase, self.timer = "to_fixture", 0
        self.width = 0.0
        self.yaw = 0.0
        self.search: HoleSearch | None = None
        self.done = False
        self.target: np.ndarray | None = None
        self.approach: Approach | None = None
        self.goal: np.ndarray | None = None
        self.planned_on: np.ndarray | None = None      # the seen fixture position the push is set up for

    @staticmethod
    def _seen(pose: tuple[np.ndarray, float], error: EstimateError) -> tuple[np.ndarray, float]:
        return pose[0] + error.offset, pose[1] + error.yaw

    def _plan_push(self, fixture: np.ndarray) -> None:
        """Where the tube's end goes beside the seen fixture. The end leans toward the tool's +x
        when the tilt is positive: bring the fixture to that side of the end and move the gripper
        that way, so the fixture pushes the end back."""
        task = self.task
        self.push_dir = 1.0 if task.tilt() > 0 else -1.0
        face = fixture[0] - self.push_dir * (task.params["fixture"]["size"][0] + task.params["tube"]["radius"] + 0.012)
        self.end_start = np.array([face, fixture[1], 0.012])
        self.planned_on = fixture[:2].copy()

    def _fixture_moved(self, fixture: np.ndarray) -> bool:
        return self.planned_on is not None and float(np.linalg.norm(fixture[:2] - self.planned_on)) > self.cfg["replan_shift"]

    @staticmethod
    def _rack_yaw(rack: tuple[np.ndarray, float]) -> float:
        """The tool yaw (rad) that lines the square tube up with the square hole (mod 90°)."""
        return float((rack[1] + np.pi / 4) % (np.pi / 2) - np.pi / 4)

    def act(self, frame: Frame) -> tuple[np.ndarray, np.ndarray, float]:
        task, cfg = self.task, self.cfg
        rack, fixture = self.view.step(), self.fixture_view.step()[0]
        force = self.force(frame)
        self.timer += 1
        rot = task.tcp_for_end(task.tube_end(), self.yaw)[1]
        upright = abs(task.tilt()) < np.deg2rad(task.params["scoring"]["upright_tolerance"])
        if self.phase in ("lower", "push") and self._fixture_moved(fixture):   # the contact is gone
            if self.phase == "push" and upright:           # the adjustment is done already: keep it
                self.phase, self.timer, self.width = "regrip", 0, 0.0
            else:                                          # set the push up again
                self.phase, self.timer, self.goal, self.width = "lower", 0, None, 0.0
                self.approach = Approach(self.target, cfg["approach_speed"], self.dt)
                self.planned_on = None
        if self.phase in ("to_fixture", "lower"):          # above the fixture's side, then down beside it
            if self.approach is None:
                self.approach = Approach(tcp_pose(frame.state)[0], cfg["approach_speed"], self.dt)
            if self.planned_on is None:
                self._plan_push(fixture)
            if self.goal is None:
                lift = 0.04 if self.phase == "to_fixture" else 0.0
                self.goal = task.tcp_for_end(self.end_start + np.array([0, 0, lift]))[0]
            self.target = self.approach.step(self.goal)
            if not self.approach.reached(self.goal):
                self.timer = 0
            elif self.phase == "to_fixture" and self.timer > 10:
                self.phase, self.timer, self.goal = "lower", 0, None
            elif self.phase == "lower" and self.timer > 30:
                self.phase, self.timer = "push", 0
                self.width = 2 * task.params["tube"]["radius"] - cfg["adjust_grip"] / GRIPPER_KP
        elif self.phase == "push":
            self.target = self.target + np.array([self.push_dir * cfg["push_speed"] * self.dt, 0, 0])
            overshot = task.tilt() * self.push_dir < 0            # turned past upright
            if abs(task.tilt()) < np.deg2rad(cfg["stop_tilt"]) or overshot or self.timer > 150:
                self.phase, self.timer, self.width = "regrip", 0, 0.0
        elif self.phase == "regrip":
            if self.timer > 25:
                self.phase, self.timer = "back_off", 0
        elif self.phase == "back_off":             # leave the fixture before lifting past it
            self.target = self.target - np.array([self.push_dir * 0.015 / 15, 0, 0])
            if self.timer >= 15:
                self.phase, self.timer = "lift", 0
        elif self.phase == "lift":
            self.target = self.target + np.array([0, 0, cfg["approach_speed"] * self.dt])
            if self.timer > 30:
                self.phase, self.timer = "to_rack", 0
                self.approach = Approach(self.target, cfg["approach_speed"], self.dt)
        elif self.phase == "to_rack":
            over = rack[0] + np.array([0, 0, 0.02])
            self.yaw += float(np.clip(self._rack_yaw(rack) - self.yaw, -0.03, 0.03))
            goal, rot = task.tcp_for_end(over, self.yaw)
            self.target = self.approach.step(goal)
            if self.timer > 60 and np.linalg.norm(goal - self.target) < 0.001 and abs(self._rack_yaw(rack) - self.yaw) < 0.01:
                self.phase, self.timer = "insert", 0
                self.search = HoleSearch(cfg, self.dt, height=0.02, clip=(-0.004, 0.004))
        elif self.phase == "insert":
            in_hole = task.tube_end()[2] < rack[0][2] - 0.003
            self.search.step(force, in_hole, task.stage == 2, -task.params["rack"]["insertion_depth"] - 0.006)
            if self.search.phase == "finished":
                self.phase, self.timer, self.width = "release", 0, 0.085
            self.yaw += float(np.clip(self._rack_yaw(rack) - self.yaw, -0.03, 0.03))
            xy = rack[0][:2] + self.search.offset()
            end = np.array([xy[0], xy[1], rack[0][2] + self.search.height])
            self.target, rot = task.tcp_for_end(end, self.yaw)
        elif self.phase == "release":
            if self.timer > 15:
                self.phase, self.timer = "away", 0
        elif self.phase == "away":
            self.target = self.target + np.array([0, 0, cfg["approach_speed"] * self.dt])
            self.done = self.timer > 20
        return self.target, rot, self.width
