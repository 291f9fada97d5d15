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

import numpy as np

from tfs_cli.sim.spatial import rotation_matrix, rotation_vector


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
    return relative_actions(pos, rot, width, *tcp_pose(state))


def command_from_action(action: np.ndarray, state: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Inverse of `action_from_command` at the measured state: (target pos, target rot, width)."""
    pos, rot, width = absolute_targets(action, *tcp_pose(state))
    return pos, rot, float(width)


def command_from_absolute(action_abs: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """(10,) absolute target → (pos, rot, width)."""
    action_abs = np.asarray(action_abs, float)
    return action_abs[:3], rotation_from_6d(action_abs[3:9]), float(action_abs[9])
