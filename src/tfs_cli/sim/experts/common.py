"""Pieces every scripted demonstrator uses: a delayed view of the scene with the episode's
estimate error, the tared wrist force, a speed-limited approach, and a touch-driven hole search."""

from __future__ import annotations

from collections import deque
from typing import Any

import numpy as np

from tfs_cli.sim.controller import rotation_error
from tfs_cli.sim.loop import Frame
from tfs_cli.sim.spatial import rotation_matrix


class DelayedView:
    """What a demonstrator sees: `read()` as it was `delay` seconds ago."""

    def __init__(self, read, delay: float, frame_hz: int):
        self.read = read
        frames = max(1, int(round(delay * frame_hz)))
        self.seen = deque([read()] * frames, maxlen=frames)

    def step(self) -> Any:
        """The delayed value; records the current one."""
        value = self.seen[0]
        self.seen.append(self.read())
        return value


class EstimateError:
    """A demonstrator's visual estimate error of an object's pose, drawn once per episode from the
    task's stream: a horizontal offset uniform in a disc of radius `position` (m) and a yaw error
    uniform in ±`yaw` (deg), as a teleoperator's eye misjudges a few millimetres and degrees.
    `cfg` is the expert's `perception` mapping; the error is recorded in the episode."""

    def __init__(self, cfg: dict, rng: np.random.Generator):
        angle, radius = rng.uniform(0, 2 * np.pi), cfg["position"] * np.sqrt(rng.random())
        self.offset = np.array([radius * np.cos(angle), radius * np.sin(angle), 0.0])
        self.yaw = float(np.deg2rad(rng.uniform(-cfg["yaw"], cfg["yaw"])))

    def as_dict(self, prefix: str = "") -> dict[str, float | list[float]]:
        return {f"{prefix}position_m": [float(v) for v in self.offset], f"{prefix}yaw_deg": float(np.rad2deg(self.yaw))}


class TaredForce:
    """Force (N) the surface pushes back along the tool axis (the sensor's −z), tared on the
    first five frames (the tool hanging in free space)."""

    def __init__(self, frames: int = 5):
        self.samples: list[float] = []
        self.frames = frames
        self.bias = 0.0

    def __call__(self, frame: Frame) -> float:
        raw = float(-frame.wrench[:, 2].mean())
        if len(self.samples) < self.frames:
            self.samples.append(raw)
            self.bias = float(np.mean(self.samples))
        return raw - self.bias


class Approach:
    """A commanded position that moves toward a goal at no more than `speed` (m/s), as a
    teleoperator's hand does, instead of jumping to it: every frame's action then points at the
    goal and carries what the camera shows of it, which is what a policy has to learn."""

    def __init__(self, start: np.ndarray, speed: float, dt: float):
        self.position, self.step_m = np.asarray(start, float).copy(), speed * dt

    def step(self, goal: np.ndarray) -> np.ndarray:
        """Advance one frame toward `goal` (3,) m; the new commanded position."""
        gap = np.asarray(goal, float) - self.position
        distance = float(np.linalg.norm(gap))
        self.position = self.position + gap * min(1.0, self.step_m / max(distance, 1e-12))
        return self.position.copy()

    def reached(self, goal: np.ndarray, tolerance: float = 1e-4) -> bool:
        return float(np.linalg.norm(np.asarray(goal, float) - self.position)) <= tolerance


class PoseApproach(Approach):
    """`Approach` for a whole pose: the position at no more than `speed` (m/s), the rotation at
    no more than `turn_speed` (rad/s) along the geodesic."""

    def __init__(self, start: np.ndarray, start_rot: np.ndarray, speed: float, turn_speed: float, dt: float):
        super().__init__(start, speed, dt)
        self.rotation, self.turn_step = np.asarray(start_rot, float).copy(), turn_speed * dt

    def step_pose(self, goal: np.ndarray, goal_rot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Advance one frame toward the goal pose; the new commanded (position, rotation)."""
        turn = rotation_error(self.rotation, goal_rot)
        angle = float(np.linalg.norm(turn))
        self.rotation = rotation_matrix(turn * min(1.0, self.turn_step / max(angle, 1e-12))) @ self.rotation
        return self.step(goal), self.rotation.copy()

    def reached_pose(self, goal: np.ndarray, goal_rot: np.ndarray, tolerance: float = 1e-4) -> bool:
        return self.reached(goal, tolerance) and float(np.linalg.norm(rotation_error(self.rotation, goal_rot))) < 1e-3


class HoleSearch:
    """Find a hole by touch and push in: the part's commanded height above the rim goes down
    until the wrist feels contact, then an outward Archimedean spiral around the estimate runs
    under integral force control (`press_force`) until the part is seen below the rim, then
    the part is pushed down until `done`; a jam (3× the press force while not in) resumes
    the search. `height` (m, above the rim) and `offset()` (m, in the table plane) are the
    commands; `step` advances one frame."""

    def __init__(self, cfg: dict, dt: float, height: float, clip: tuple[float, float] = (-0.006, 0.004)):
        self.cfg, self.dt, self.height, self.clip = cfg, dt, height, clip
        self.phase = "descend"
        self.arc = 0.0

    def step(self, force: float, in_hole: bool, done: bool, floor: float) -> None:
        """One frame: `in_hole` the part is below the rim, `done` the task says inserted, `floor`
        (m, negative) the commanded height at which pushing stops anyway."""
        cfg = self.cfg
        if self.phase == "descend":
            self.height -= 0.01 * self.dt
            self.phase = "insert" if in_hole else "search" if force > cfg["touch_force"] else "descend"
        elif self.phase == "search":
            self.height -= cfg["force_gain"] * (cfg["press_force"] - force)
            self.height = float(np.clip(self.height, *self.clip))
            self.arc += cfg["search_speed"] * self.dt
            self.phase = "insert" if in_hole else "search"
        elif self.phase == "insert":
            self.height -= 0.01 * self.dt
            if force > 3.0 * cfg["press_force"] and not in_hole:
                self.phase, self.height = "search", 0.0
            elif done or self.height < floor:
                self.phase = "finished"

    def offset(self) -> np.ndarray:
        """Spiral offset (2,) m at the current arc length (r = pitch·θ/2π)."""
        pitch = self.cfg["search_pitch"]
        theta = np.sqrt(4 * np.pi * self.arc / pitch) if self.arc > 0 else 0.0
        return pitch * theta / (2 * np.pi) * np.array([np.cos(theta), np.sin(theta)])
