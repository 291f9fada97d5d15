"""The action conventions of the dataset, both ways: a controller command (TCP target position,
rotation, gripper width) ⇄ the stored 7-D `action` (delta from the measured TCP) and the 10-D
`action_abs` (absolute target, rotation as its first two columns).

A 7-D action is a target relative to a reference TCP pose: position difference (m, world frame),
rotation vector (rad, world frame) from the reference to the target rotation, width (m). The
stored `action` refers to the TCP measured at its own frame; a policy chunk may refer to the TCP
at the chunk's first frame instead (`policy.action_frame`, docs/policy.md). `relative_actions`
and `absolute_targets` convert between targets and actions for any reference, vectorised.
"""

from __future__ import annotations

import mujoco
import numpy as np

from tfs_cli.sim.controller import rotation_error

SMALL_ANGLE = 1e-6      # rad, below which the exponential and log maps use their series


def tcp_pose(state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """TCP position (..., 3) m and rotation (..., 3, 3) from state vectors (..., 17) (ee_pos, ee_rot6d, ...)."""
    state = np.asarray(state, float)
    return state[..., :3], rotation_from_6d(state[..., 3:9])


def rotation_from_6d(six: np.ndarray) -> np.ndarray:
    """(..., 6) first two columns of rotations → (..., 3, 3), Gram–Schmidt orthonormalised."""
    six = np.asarray(six, float)
    a = six[..., :3] / np.linalg.norm(six[..., :3], axis=-1, keepdims=True)
    b = six[..., 3:] - a * np.sum(a * six[..., 3:], axis=-1, keepdims=True)
    b = b / np.linalg.norm(b, axis=-1, keepdims=True)
    return np.stack([a, b, np.cross(a, b)], axis=-1)


def _skew(v: np.ndarray) -> np.ndarray:
    zero = np.zeros_like(v[..., 0])
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    return np.stack([np.stack([zero, -z, y], -1), np.stack([z, zero, -x], -1), np.stack([-y, x, zero], -1)], -2)


def rotation_matrix(vec: np.ndarray) -> np.ndarray:
    """(..., 3) rotation vectors (rad) → (..., 3, 3) rotations (Rodrigues' formula)."""
    vec = np.asarray(vec, float)
    angle = np.linalg.norm(vec, axis=-1)[..., None, None]
    small = angle < SMALL_ANGLE
    safe = np.where(small, 1.0, angle)
    sin_term = np.where(small, 1.0 - angle ** 2 / 6, np.sin(safe) / safe)
    cos_term = np.where(small, 0.5 - angle ** 2 / 24, (1.0 - np.cos(safe)) / safe ** 2)
    skew = _skew(vec)
    return np.eye(3) + sin_term * skew + cos_term * (skew @ skew)


def rotation_vector(rot: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotations → (..., 3) rotation vectors (rad), for angles below π."""
    rot = np.asarray(rot, float)
    axis_sin = 0.5 * np.stack([rot[..., 2, 1] - rot[..., 1, 2], rot[..., 0, 2] - rot[..., 2, 0],
                               rot[..., 1, 0] - rot[..., 0, 1]], -1)          # sin θ · axis
    sin = np.linalg.norm(axis_sin, axis=-1, keepdims=True)
    cos = 0.5 * (np.trace(rot, axis1=-2, axis2=-1)[..., None] - 1.0)
    angle = np.arctan2(sin, cos)
    return axis_sin * np.where(sin < SMALL_ANGLE, 1.0, angle / np.maximum(sin, SMALL_ANGLE))


def relative_actions(target_pos: np.ndarray, target_rot: np.ndarray, width: np.ndarray, ref_pos: np.ndarray,
                     ref_rot: np.ndarray) -> np.ndarray:
    """Targets (pos (..., 3), rot (..., 3, 3), width (...)) as 7-D actions (..., 7) relative to the
    reference TCP poses (pos (..., 3), rot (..., 3, 3))."""
    turn = rotation_vector(target_rot @ np.swapaxes(ref_rot, -1, -2))
    return np.concatenate([target_pos - ref_pos, turn, np.asarray(width, float)[..., None]], -1).astype(np.float32)


def absolute_targets(actions: np.ndarray, ref_pos: np.ndarray, ref_rot: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inverse of `relative_actions`: 7-D actions (..., 7) at reference poses → (pos, rot, width)."""
    actions = np.asarray(actions, float)
    return ref_pos + actions[..., :3], rotation_matrix(actions[..., 3:6]) @ ref_rot, actions[..., 6]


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
