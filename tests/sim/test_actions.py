"""The action conventions: the vectorised conversions agree with MuJoCo's own rotation routines
and invert each other, and a chunk anchored at re-planning executes as fixed targets in the world."""

import mujoco
import numpy as np
import torch

from tfs_cli.inputs import InputSpec
from tfs_cli.runtime.chunk import ChunkRuntime
from tfs_cli.sim.actions import (
    absolute_targets,
    action_from_command,
    command_from_action,
    relative_actions,
    rotation_from_6d,
    tcp_pose,
)
from tfs_cli.sim.controller import rotation_error
from tfs_cli.sim.spatial import rotation_matrix, rotation_vector


def _states(rng: np.random.Generator, n: int) -> np.ndarray:
    rot = rotation_matrix(rng.uniform(-1, 1, (n, 3)))
    return np.concatenate([rng.uniform(-0.5, 0.5, (n, 3)), rot[..., 0], rot[..., 1], np.zeros((n, 8))], 1)


def _mujoco_rotation(vec: np.ndarray) -> np.ndarray:
    quat, mat = np.empty(4), np.empty(9)
    mujoco.mju_axisAngle2Quat(quat, vec / max(np.linalg.norm(vec), 1e-12), float(np.linalg.norm(vec)))
    mujoco.mju_quat2Mat(mat, quat)
    return mat.reshape(3, 3)


def test_conversions_agree_with_mujoco_and_invert_each_other():
    rng = np.random.default_rng(0)
    states = _states(rng, 20)
    actions = np.concatenate([rng.normal(0, 0.01, (20, 3)), rng.uniform(-0.5, 0.5, (20, 3)),
                              rng.uniform(0, 0.08, (20, 1))], 1)
    pos, rot, width = absolute_targets(actions, *tcp_pose(states))
    for k in range(20):
        tcp_pos, tcp_rot = tcp_pose(states[k])
        np.testing.assert_allclose(rot[k], _mujoco_rotation(actions[k, 3:6]) @ tcp_rot, atol=1e-12)
        np.testing.assert_allclose(rotation_error(tcp_rot, rot[k]), actions[k, 3:6], atol=1e-9)
        p, r, w = command_from_action(actions[k], states[k])
        np.testing.assert_allclose(pos[k], p, atol=1e-12)
        np.testing.assert_allclose(action_from_command(p, r, w, states[k]), actions[k], atol=1e-6)
    np.testing.assert_allclose(relative_actions(pos, rot, width, *tcp_pose(states)), actions, atol=1e-6)
    np.testing.assert_allclose(rotation_from_6d(states[:, 3:9])[3], tcp_pose(states[3])[1], atol=1e-12)


def test_rotation_vector_inverts_rotation_matrix_below_pi():
    rng = np.random.default_rng(1)
    axes = rng.normal(size=(500, 3))
    vectors = axes / np.linalg.norm(axes, axis=1, keepdims=True) * rng.uniform(0, 3.1, (500, 1))
    vectors[:5] *= 1e-9                                     # the small-angle series
    np.testing.assert_allclose(rotation_vector(rotation_matrix(vectors)), vectors, atol=1e-9)
    rot = rotation_matrix(vectors)
    np.testing.assert_allclose(rot @ np.swapaxes(rot, 1, 2), np.broadcast_to(np.eye(3), rot.shape), atol=1e-12)


class _Planner:
    """A model that plans the same chunk every time: target 10 mm along +x of the re-planning TCP."""

    def __init__(self, frame: str):
        self.spec = InputSpec(state=1, actions=4, action_frame=frame)

    def eval(self):
        return self

    def sample(self, inputs, noise):
        chunk = np.zeros((len(noise), 4, 7), np.float32)
        chunk[:, :, 0] = 0.010
        return torch.from_numpy(chunk)


def test_a_chunk_target_stays_put_while_the_tcp_moves():
    """Chunk frame: the planned target is fixed in the world, so a TCP that has moved 4 mm toward it
    since re-planning is sent 6 mm on. Step frame: the delta is re-applied at every frame (10 mm on)."""
    state = _states(np.random.default_rng(2), 1).astype(np.float32)
    moved = state.copy()
    moved[0, 0] += 0.004
    for frame, expected in (("chunk", 0.006), ("step", 0.010)):
        runtime = ChunkRuntime(_Planner(frame), execute=4)
        runtime.reset([0])
        first = runtime.act({"state": state})
        second = runtime.act({"state": moved})
        np.testing.assert_allclose(first[0, :3], [0.010, 0, 0], atol=1e-6)
        np.testing.assert_allclose(second[0, :3], [expected, 0, 0], atol=1e-6)
