"""The task interface the episode runner, the experts and (later) the benchmark use."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from tfs_cli.sim.cell import Cell
from tfs_cli.sim.controller import interpolate_rotation
from tfs_cli.sim.loop import EpisodeLoop
from tfs_cli.sim.tasks.spec import sample


@dataclass
class Event:
    """An in-process perturbation: what, when (s), how much (m or deg), and the recovery time."""

    type: str
    time: float
    magnitude: float
    recovery_time: float | None = None
    extra: dict[str, float] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        return {"type": self.type, "time": self.time, "magnitude": self.magnitude,
                "recovery_time": self.recovery_time, **self.extra}


@dataclass
class Task:
    """A task setting with its parameters drawn for one episode (seed)."""

    spec: dict
    seed: int
    params: dict = field(init=False)
    events: list[Event] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.rng = np.random.default_rng([self.seed, 7])       # the task's own stream
        self.params = sample(self.spec, self.rng)

    # --- scene ------------------------------------------------------------------------------
    def add_objects(self, spec: mujoco.MjSpec) -> None:
        """Add this episode's objects to the cell spec."""
        raise NotImplementedError

    def bind(self, cell: Cell) -> None:
        """Look up the compiled ids this task reads."""
        self.cell = cell

    def reset(self, loop: EpisodeLoop) -> None:
        """Place everything for frame 0 (the tool in the grasp, the robot at its start pose)."""
        raise NotImplementedError

    # --- per frame --------------------------------------------------------------------------
    def before_frame(self, loop: EpisodeLoop) -> None:
        """Drive scheduled perturbations; called before each frame's observation."""

    def after_frame(self, loop: EpisodeLoop) -> None:
        """Update the score from privileged state after each frame's physics."""
        raise NotImplementedError

    @property
    def score(self) -> float:
        raise NotImplementedError

    @property
    def stage(self) -> int:
        """Stages reached (0, 1, ...); single-stage tasks report 1 once started."""
        return int(self.score > 0)

    @property
    def success(self) -> bool:
        return self.score >= self.params["scoring"]["success_score"] - 1e-9

    @property
    def horizon_frames(self) -> int:
        return int(round(self.params["horizon_s"] * 30))

    def extra_attrs(self) -> dict[str, Any]:
        """Task-specific episode attributes (e.g. the primitive's name)."""
        return {}

    def object_poses(self) -> np.ndarray:
        """Privileged poses (n_objects, 7): position m, quaternion wxyz, in `object_names` order."""
        d = self.cell.data
        return np.concatenate([d.xpos[self._object_ids], d.xquat[self._object_ids]], axis=1)

    @property
    def object_names(self) -> list[str]:
        return [self.cell.model.body(i).name for i in self._object_ids]

    def privileged_poses(self) -> np.ndarray:
        """(n, 7) what the privileged reference row reads: `privileged_from` of the object poses now."""
        return type(self).privileged_from(self.object_poses()[None], self.params)[0]

    @classmethod
    def privileged_from(cls, poses: np.ndarray, params: dict) -> np.ndarray:
        """(T, n, 7) object poses of an episode and its task parameters → the privileged row's poses: the
        objects', and for a task whose goal is no body (Wiping's strip) the goal's pose after them."""
        return poses

    def held_contact(self) -> bool:
        """Whether the held object (the second of `object_names`: the tool, card, tube, bulb or the wire's
        ferrule) touches anything but the robot and the rest of its own body tree (the table or a task object)."""
        m, d = self.cell.model, self.cell.data
        held = int(self._object_ids[1])
        ignored = {int(m.body_rootid[held]), int(m.body_rootid[m.site_bodyid[self.cell.tcp_site]])}
        for geom1, geom2 in zip(d.contact.geom1, d.contact.geom2, strict=True):
            body1, body2 = int(m.geom_bodyid[geom1]), int(m.geom_bodyid[geom2])
            if held in (body1, body2) and int(m.body_rootid[body2 if body1 == held else body1]) not in ignored:
                return True
        return False


def place_in_grasp(loop: EpisodeLoop, body: str, half_thickness: float, below_tcp: float, grip_force: float) -> None:
    """Put a free body between the pads at the home pose and close the gripper on it.

    The body's free joint is set so its centre is `below_tcp` m down the tool axis with the
    tool's orientation; the fingers start just touching it and the grip force is applied.
    """
    cell = loop.cell
    m, d = cell.model, cell.data
    pos, rot = cell.tcp_pose()
    joint = m.body(body).jntadr[0]
    adr = m.jnt_qposadr[joint]
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, rot.ravel())
    d.qpos[adr: adr + 3] = pos + rot[:, 2] * below_tcp
    d.qpos[adr + 3: adr + 7] = quat
    d.qpos[cell.finger_qpos] = half_thickness
    m.actuator_forcerange[cell.gripper_act] = [-grip_force, grip_force]
    d.ctrl[cell.gripper_act] = 0.0
    mujoco.mj_forward(m, d)


def home_start(loop: EpisodeLoop, start: dict) -> np.ndarray:
    """The TCP start position (3,) m: the home pose's plus this episode's offsets `dx, dy, dz` (m).
    It is drawn independently of where the objects are, so the start pose tells a policy nothing
    about them (task suite v2: a start relative to the objects let blind replay succeed)."""
    return loop.cell.tcp_pose()[0] + np.array([start["dx"], start["dy"], start["dz"]])


def settle_to(loop: EpisodeLoop, pos: np.ndarray, rot: np.ndarray, frames: int = 45) -> None:
    """Unrecorded lead-in: let the grasp settle, move to the start pose, restart the clock at 0."""
    start_pos, start_rot = loop.cell.tcp_pose()
    loop.hold(10, start_pos, start_rot)
    fractions = np.clip(np.arange(1, frames + 1) / (frames - 10), 0, 1)
    for f, r in zip(fractions, interpolate_rotation(start_rot, rot, fractions), strict=True):
        loop.observe()
        loop.advance(start_pos + f * (pos - start_pos), r)
    loop.restart_clock()


class TwoStageTask(Task):
    """A task scored 50% per completed stage (Adjustment, Locking); subclasses advance
    `stage_reached` from 0 to 2."""

    stage_reached: int = 0

    @property
    def stage(self) -> int:
        return self.stage_reached

    @property
    def score(self) -> float:
        return 0.5 * self.stage_reached
