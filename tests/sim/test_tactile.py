import numpy as np
import pytest

from tfs_cli.sim.cell import Cell
from tfs_cli.sim.loop import EpisodeLoop
from tfs_cli.sim.sensors.tactile import COLS, ROWS, PoissonGradient, TactileSensors


@pytest.fixture(scope="module")
def sensors(sim_cfg):
    cell = Cell.build(sim_cfg)
    cell.reset(np.array(sim_cfg["controller"]["home"]))
    return TactileSensors(cell, sim_cfg["tactile"], 30, np.random.default_rng(0))


def test_zero_without_contact(probe_results):
    free = probe_results["free_space"]
    assert free["tactile_noise_free_max_mm"] == 0.0
    assert free["tactile_abs_max_mm"] < 6 * free["tactile_noise_std_mm"]


def test_normal_field_rises_with_press_force(probe_results):
    sums = np.array(probe_results["squeeze"]["dz_sum_mm"])      # (levels, fingers)
    assert probe_results["squeeze"]["forces_n"] == [2.0, 5.0, 10.0, 15.0, 20.0]
    assert np.all(np.diff(sums, axis=0) > 0)
    assert sums[-1].min() > 3 * sums[0].max()


def test_slide_direction_sets_shear_sign(probe_results):
    assert all(v > 0 for v in probe_results["slide"]["+x"]["mean_shear_along_world_x_mm"])
    assert all(v < 0 for v in probe_results["slide"]["-x"]["mean_shear_along_world_x_mm"])


def test_twist_gives_curl_of_opposite_sense_on_facing_pads(probe_results):
    left, right = probe_results["twist"]["circulation"]
    assert left > 0.5 and right < -0.5


def test_fingers_mirror_on_a_centred_squeeze(probe_results):
    assert probe_results["squeeze"]["mirror_corr"] > 0.95
    assert probe_results["squeeze"]["mirror_rel_diff"] < 0.05


def test_force_leads_touch(probe_results):
    touch = probe_results["touch_down"]
    assert touch["lead_frames"] >= 1.0


def test_pad_frames_face_each_other_into_the_gel(sensors):
    cell = sensors.cell
    d = cell.data
    for finger in range(2):
        rot = sensors.pad_rotation(finger)
        body = cell.model.geom_bodyid[cell.pad_geoms[finger]]
        pad_to_body = d.xpos[body] + d.xmat[body].reshape(3, 3) @ [0, 0.01 * (1 - 2 * finger), 0]
        # z points from the pad face into the pad (toward the finger link behind it)
        face = d.geom_xpos[cell.pad_geoms[finger]] - rot[:, 2] * cell.model.geom_size[cell.pad_geoms[finger]][1]
        assert np.dot(pad_to_body - face, rot[:, 2]) > 0
        # rows run toward the gripper base (world +z at the home pose), columns across the pad
        np.testing.assert_allclose(rot[:, 1], [0, 0, 1], atol=1e-6)
        np.testing.assert_allclose(np.abs(rot[:, 0]), [1, 0, 0], atol=1e-6)
    np.testing.assert_allclose(sensors.pad_rotation(0)[:, 2], -sensors.pad_rotation(1)[:, 2], atol=1e-9)


def test_taxel_plate_lies_on_the_pad_face(sensors):
    cell = sensors.cell
    m, d = cell.model, cell.data
    for finger in range(2):
        plate = cell.plate_geoms[finger]
        mesh = m.geom_dataid[plate]
        verts = m.mesh_vert[m.mesh_vertadr[mesh]: m.mesh_vertadr[mesh] + m.mesh_vertnum[mesh]]
        world = d.geom_xpos[plate] + verts @ d.geom_xmat[plate].reshape(3, 3).T
        pad = cell.pad_geoms[finger]
        normal = sensors.pad_rotation(finger)[:, 2]
        face = d.geom_xpos[pad] - normal * m.geom_size[pad][1]
        assert np.abs((world - face) @ normal).max() < 1e-6
        assert world.shape == (ROWS * COLS, 3)
        span = sensors.taxel_xy[finger].max(0) - sensors.taxel_xy[finger].min(0)
        np.testing.assert_allclose(span, [22.0 * 19 / 20, 37.5 * 34 / 35], rtol=1e-3)


def test_taxel_order_matches_the_field_layout(sim_cfg):
    """A small fixed box pressed on one pad corner lights exactly the taxels inside it, at the
    (row, column) the pad frame predicts."""
    import mujoco

    from tfs_cli.sim.probe import add_probe_objects  # noqa: F401  (same cell family)

    def add_marker(spec):
        body = spec.worldbody.add_body(name="marker", pos=[0.405, 0.0, 0.335])
        body.add_joint(name="marker_x", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1], range=[-1e-3, 1e-3])
        body.add_geom(name="marker", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.004, 0.003, 0.004])

    cell = Cell.build(sim_cfg, add_marker)
    loop = EpisodeLoop(cell, sim_cfg)
    loop.reset(width=0.085)
    pos, rot = cell.tcp_pose()
    loop.hold(25, pos, rot, 0.0)           # close on the marker: it sits at +x, toward the base
    depth = cell.data.sensordata[cell.tactile_adr[0]: cell.tactile_adr[0] + ROWS * COLS].reshape(ROWS, COLS)
    rows, cols = np.nonzero(depth)
    assert rows.size > 4
    # world +x is pad +x (columns) on the left finger; world +z (toward the base) is pad +y (rows)
    assert cols.mean() > COLS / 2 + 1 and rows.mean() > ROWS / 2 + 1


def test_poisson_gradient_matches_a_dense_solve():
    rng = np.random.default_rng(1)
    depth = rng.random((ROWS, COLS))
    n = ROWS * COLS
    lap = 4 * np.eye(n)
    for i in range(ROWS):
        for j in range(COLS):
            for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                if 0 <= i + di < ROWS and 0 <= j + dj < COLS:
                    lap[i * COLS + j, (i + di) * COLS + j + dj] = -1
    phi = np.linalg.solve(lap, depth.ravel()).reshape(ROWS, COLS)
    gradient = PoissonGradient()
    np.testing.assert_allclose(gradient.potential(depth), phi, atol=1e-10)
    grad = gradient(depth)
    np.testing.assert_allclose(grad[5, 5], [(phi[5, 6] - phi[5, 4]) / 2, (phi[6, 5] - phi[4, 5]) / 2], atol=1e-10)
    # a central bump pushes markers outward: the lateral field −∇φ points away from the centre
    bump = np.zeros((ROWS, COLS))
    bump[15:20, 8:12] = 1.0
    g = gradient(bump)
    assert g[17, 4, 0] > 0 and g[17, 15, 0] < 0 and g[5, 10, 1] > 0 and g[30, 10, 1] < 0


def test_traction_carries_the_load_and_caps_at_friction(sensors):
    depth = np.zeros((2, ROWS * COLS))
    patch = np.zeros((ROWS, COLS))
    patch[10:25, 5:15] = 1.0
    depth[:] = patch.ravel() / patch.sum()         # pressure weights
    f_t = np.array([[0.5, -0.2], [0.0, 0.0]])
    m_z = np.array([0.0, 2e-3])
    t = sensors._traction(depth, f_t, m_z, np.array([10.0, 10.0]))
    np.testing.assert_allclose(t[0].sum(0), f_t[0], atol=1e-12)         # sticking: carries F_t exactly
    xy = sensors.taxel_xy_m[1]
    torque = (xy[:, 0] * t[1, :, 1] - xy[:, 1] * t[1, :, 0]).sum()
    np.testing.assert_allclose(torque, m_z[1], rtol=1e-9)                  # and the twisting moment
    sliding = sensors._traction(depth, np.array([[20.0, 0.0], [0.0, 0.0]]), m_z, np.array([10.0, 10.0]))
    np.testing.assert_allclose(sliding[0].sum(0), [10.0, 0.0], atol=1e-9)  # capped at μ·F_n (μ = 1)


def test_gel_lag_and_latency(sim_cfg):
    cfg = dict(sim_cfg["tactile"], noise=0.0, latency_frames=2, time_constant=0.05)
    cell = Cell.build(sim_cfg)
    cell.reset(np.array(sim_cfg["controller"]["home"]))
    sensors = TactileSensors(cell, cfg, 30, np.random.default_rng(0))
    step = np.ones((2, ROWS, COLS, 3))
    sensors.instantaneous = lambda: step
    out = [float(sensors.sample()[0, 0, 0, 2]) for _ in range(6)]
    alpha = 1 - np.exp(-1 / (30 * 0.05))
    expected = [0.0, 0.0] + [1 - (1 - alpha) ** k for k in range(1, 5)]
    np.testing.assert_allclose(out, expected, rtol=1e-6)


def test_normal_field_follows_force_not_contact_softness(sim_cfg):
    """MuJoCo's soft-contact penetration at a given force depends on the bodies involved (here
    about 3x between a post fixed across the grip and a free block); the gel's field must not."""
    from tfs_cli.sim import probe

    rig = probe.Rig.build(sim_cfg)
    rig.set_grip_force(10.0)
    post = rig.hold(25, *rig.home_pose, 0.0, "squeeze post")[-5:]
    post_depth = rig.cell.data.sensordata[rig.cell.tactile_adr[0]: rig.cell.tactile_adr[0] + ROWS * COLS].sum()
    rig.hold(10, *rig.home_pose, 0.085, "release")
    grasp_z = probe.PUCK_POS[2] + probe.PUCK_HALF[2] - 0.01
    rig.travel(probe.PUCK_POS[:2], grasp_z, 0.085, "to block")
    block = rig.hold(25, np.array([*probe.PUCK_POS[:2], grasp_z]), rig.home_rot, 0.0, "squeeze block")[-5:]
    block_depth = rig.cell.data.sensordata[rig.cell.tactile_adr[0]: rig.cell.tactile_adr[0] + ROWS * COLS].sum()
    assert block_depth > 1.5 * post_depth                       # the raw penetration differs
    sums = [np.mean([f.tactile[..., 2].sum() for f in frames]) for frames in (post, block)]
    assert sums[0] > 100
    np.testing.assert_allclose(sums[0], sums[1], rtol=0.05)
