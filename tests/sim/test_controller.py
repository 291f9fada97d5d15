import numpy as np

from tfs_cli.sim.cell import Cell
from tfs_cli.sim.controller import interpolate_rotation, rotation_error
from tfs_cli.sim.loop import EpisodeLoop


def rot_z(deg: float) -> np.ndarray:
    a = np.deg2rad(deg)
    return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])


def test_home_pose_points_the_tool_down(sim_cfg):
    cell = Cell.build(sim_cfg)
    cell.reset(np.array(sim_cfg["controller"]["home"]))
    pos, rot = cell.tcp_pose()
    np.testing.assert_allclose(pos, [0.40, 0.0, 0.33], atol=0.005)
    np.testing.assert_allclose(rot[:, 2], [0, 0, -1], atol=1e-6)


def test_holds_still_against_gravity(sim_cfg):
    loop = EpisodeLoop(Cell.build(sim_cfg), sim_cfg)
    loop.reset()
    pos, rot = loop.cell.tcp_pose()
    loop.hold(60, pos, rot, 0.085)
    now, _ = loop.cell.tcp_pose()
    assert np.linalg.norm(now - pos) < 1e-4


def test_step_response(probe_results):
    step = probe_results["controller_step"]
    assert step["step_m"] == 0.10 and step["step_deg"] == 10.0
    assert step["pos_error_mm_at_1s"] < 2.0
    assert step["rot_error_deg_at_1s"] < 1.0


def test_commanded_force_from_impedance_offset(probe_results):
    press = probe_results["fingertip_press"]
    assert abs(press["mujoco_contact_n"] - press["commanded_n"]) < 1.0


def test_rotation_interpolation_is_geodesic():
    start, end = rot_z(10), rot_z(50)
    path = interpolate_rotation(start, end, np.array([0.0, 0.25, 0.5, 1.0]))
    angles = np.rad2deg(np.arctan2(path[:, 1, 0], path[:, 0, 0]))
    np.testing.assert_allclose(angles, [10, 20, 30, 50], atol=1e-9)
    np.testing.assert_allclose(rotation_error(start, end), [0, 0, np.deg2rad(40)], atol=1e-12)
