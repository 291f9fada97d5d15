"""Compose the robot cell (scene + xArm7 + F/T + gripper) with MjSpec and index its parts.

Names in the compiled model carry the attach prefixes `arm/` and `gripper/`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from importlib import resources

import mujoco
import numpy as np

ARM_JOINTS = tuple(f"arm/joint{i}" for i in range(1, 8))
FINGERS = ("left", "right")


def _asset(name: str) -> str:
    return str(resources.files("tfs_cli.sim").joinpath("assets", name))


def cell_spec(sim_cfg: dict, add_objects: Callable[[mujoco.MjSpec], None] | None = None) -> mujoco.MjSpec:
    """The cell as an editable MjSpec; `add_objects(spec)` may add task bodies to the world."""
    spec = mujoco.MjSpec.from_file(_asset("scene.xml"))
    spec.option.timestep = 1.0 / sim_cfg["rates"]["physics_hz"]
    spec.attach(mujoco.MjSpec.from_file(_asset("xarm7.xml")), prefix="arm/", site=spec.site("arm_mount"))
    spec.attach(mujoco.MjSpec.from_file(_asset("gripper.xml")), prefix="gripper/", site=spec.site("arm/flange"))
    force = sim_cfg["gripper"]["force_limit"]
    spec.actuator("gripper/gripper").forcerange = [-force, force]
    spec.camera("gripper/wrist").fovy = sim_cfg["camera"]["fovy"]
    if add_objects is not None:
        add_objects(spec)
    return spec


@dataclass
class Cell:
    """A compiled cell with the addresses the controller and sensors read."""

    model: mujoco.MjModel
    data: mujoco.MjData
    arm_qpos: np.ndarray      # (7,) qpos addresses of the arm joints
    arm_dof: np.ndarray       # (7,) dof addresses of the arm joints
    arm_act: np.ndarray       # (7,) actuator ids of the joint motors
    gripper_act: int          # actuator id of the width position actuator
    finger_qpos: np.ndarray   # (2,) qpos addresses of the finger slides (left, right)
    tcp_site: int
    ft_site: int
    ft_body: int
    pad_geoms: np.ndarray     # (2,) collision geoms of the pads (left, right)
    plate_geoms: np.ndarray   # (2,) taxel plate geoms (left, right)
    ft_adr: np.ndarray        # (6,) sensordata addresses: force xyz, torque xyz
    tactile_adr: np.ndarray   # (2,) sensordata start of each tactile sensor (3 x 700 values)

    @classmethod
    def build(cls, sim_cfg: dict, add_objects: Callable[[mujoco.MjSpec], None] | None = None) -> Cell:
        model = cell_spec(sim_cfg, add_objects).compile()
        return cls.from_model(model)

    @classmethod
    def from_model(cls, model: mujoco.MjModel) -> Cell:
        def sensor_adr(name: str) -> int:
            return int(model.sensor_adr[model.sensor(name).id])

        joints = [model.joint(n) for n in ARM_JOINTS]
        fingers = [model.joint(f"gripper/{f}_finger") for f in FINGERS]
        force, torque = sensor_adr("gripper/ft_force"), sensor_adr("gripper/ft_torque")
        return cls(
            model=model,
            data=mujoco.MjData(model),
            arm_qpos=np.array([model.jnt_qposadr[j.id] for j in joints]),
            arm_dof=np.array([model.jnt_dofadr[j.id] for j in joints]),
            arm_act=np.array([model.actuator(n.replace("arm/", "arm/")).id for n in ARM_JOINTS]),
            gripper_act=model.actuator("gripper/gripper").id,
            finger_qpos=np.array([model.jnt_qposadr[j.id] for j in fingers]),
            tcp_site=model.site("gripper/tcp").id,
            ft_site=model.site("gripper/ft").id,
            ft_body=model.body("gripper/ft").id,
            pad_geoms=np.array([model.geom(f"gripper/{f}_pad").id for f in FINGERS]),
            plate_geoms=np.array([model.geom(f"gripper/{f}_plate").id for f in FINGERS]),
            ft_adr=np.r_[force:force + 3, torque:torque + 3],
            tactile_adr=np.array([sensor_adr(f"gripper/{f}_tactile") for f in FINGERS]),
        )

    def reset(self, home: np.ndarray, width: float = 0.085) -> None:
        """Put the arm at joint configuration `home` (rad) with the gripper open to `width` (m)."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self.arm_qpos] = home
        self.data.qpos[self.finger_qpos] = width / 2
        self.data.ctrl[self.gripper_act] = width
        mujoco.mj_forward(self.model, self.data)

    def gripper_width(self) -> float:
        """Distance between the two pad faces (m)."""
        return float(self.data.qpos[self.finger_qpos].sum())

    def tcp_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """TCP position (3,) m and rotation matrix (3, 3), world frame."""
        return self.data.site_xpos[self.tcp_site].copy(), self.data.site_xmat[self.tcp_site].reshape(3, 3).copy()
