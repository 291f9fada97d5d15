"""The action conventions of the dataset, both ways: a controller command (TCP target position,
rotation, gripper width) ⇄ the stored 7-D `action` (delta from the measured TCP) and the 10-D
`action_abs` (absolute target, rotation as its first two columns)."""

from __future__ import annotations

import mujoco
import numpy as np

from tfs_cli.sim.controller import rotation_error


def tcp_pose(state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """TCP position (3,) m and rotation (3, 3) from a state vector (ee_pos, ee_rot6d, ...)."""
    return np.asarray(state[:3], float), rotation_from_6d(np.asarray(state[3:9], float))


def rotation_from_6d(six: np.ndarray) -> np.ndarray:
    """(6,) first two columns of a rotation → (3, 3), Gram–Schmidt orthonormalised."""
    a = six[:3] / np.linalg.norm(six[:3])
    b = six[3:] - a * (a @ six[3:])
    b /= np.linalg.norm(b)
    return np.stack([a, b, np.cross(a, b)], axis=1)


def action_from_command(pos: np.ndarray, rot: np.ndarray, width: float, state: np.ndarray) -> np.ndarray:
    """(7,) delta position (m), rotation vector (rad, world frame) from the TCP to the target, width (m)."""
    tcp_pos, tcp_rot = tcp_pose(state)
    return np.r_[pos - tcp_pos, rotation_error(tcp_rot, rot), width].astype(np.float32)


def command_from_action(action: np.ndarray, state: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Inverse of `action_from_command` at the measured state: (target pos, target rot, width)."""
    tcp_pos, tcp_rot = tcp_pose(state)
    quat = np.empty(4)
    mujoco.mju_axisAngle2Quat(quat, action[3:6] / max(np.linalg.norm(action[3:6]), 1e-12),
                              float(np.linalg.norm(action[3:6])))
    delta = np.empty(9)
    mujoco.mju_quat2Mat(delta, quat)
    return tcp_pos + np.asarray(action[:3], float), delta.reshape(3, 3) @ tcp_rot, float(action[6])


def command_from_absolute(action_abs: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """(10,) absolute target → (pos, rot, width)."""
    action_abs = np.asarray(action_abs, float)
    return action_abs[:3], rotation_from_6d(action_abs[3:9]), float(action_abs[9])
