import numpy as np

from tfs_cli.sim.cell import Cell
from tfs_cli.sim.loop import EpisodeLoop


def test_free_space_reads_only_noise(probe_results):
    free = probe_results["free_space"]
    assert free["force_norm_max_n"] < 0.3
    assert free["torque_norm_max_nm"] < 0.03


def test_weight_and_inertia_are_compensated_while_moving(sim_cfg):
    """Fast free-space motion: the raw load on the sensor is large, the external wrench is zero."""
    loop = EpisodeLoop(Cell.build(sim_cfg), sim_cfg)
    loop.reset()
    pos, rot = loop.cell.tcp_pose()
    worst = 0.0
    for k in range(30):
        loop.observe()
        loop.advance(pos + [0.0, 0.1 * np.sin(k / 3), 0.05 * np.sin(k / 2)], rot, 0.085)
        worst = max(worst, float(np.linalg.norm(loop.ft.true_wrench())))
    raw = np.linalg.norm(loop.cell.data.cfrc_int[loop.cell.ft_body][3:])
    assert raw > 5.0          # the gripper's weight is in the raw reading
    assert worst < 1e-6


def test_press_matches_mujoco_contact_force(probe_results):
    press = probe_results["fingertip_press"]
    assert press["rel_error"] < 0.10
    # the anvil pushes up; the sensor's z points down the tool, so the external force is −z
    assert press["ft_normal_n"] > 5.0


def _inertial_wrench(d, bodies) -> np.ndarray:
    """Σ (I a + v ×* I v) over `bodies` in MuJoCo's com-based (torque, force) convention."""
    total = np.zeros(6)
    for b in bodies:
        c = d.cinert[b]
        inertia = np.array([[c[0], c[3], c[4]], [c[3], c[1], c[5]], [c[4], c[5], c[2]]])
        moment, mass = c[6:9], c[9]

        def mul(vec, inertia=inertia, moment=moment, mass=mass):
            ang, lin = vec[:3], vec[3:]
            return np.r_[inertia @ ang + np.cross(moment, lin), mass * lin - np.cross(moment, ang)]

        w, v = d.cvel[b][:3], d.cvel[b][3:]
        acc, mom = mul(d.cacc[b]), mul(d.cvel[b])
        total += acc + np.r_[np.cross(w, mom[:3]) + np.cross(v, mom[3:]), np.cross(w, mom[3:])]
    return total


def test_compensated_reading_is_newton_euler_of_the_raw_one(sim_cfg):
    """While squeezing and twisting the post: Σ cfrc_ext == Σ (I a + v×*Iv) − cfrc_int[ft]."""
    import mujoco

    from tfs_cli.sim import probe

    rig = probe.Rig.build(sim_cfg)
    pos, rot = rig.home_pose
    rig.set_grip_force(10.0)
    rig.hold(15, pos, rot, 0.0, "grip")
    rig.ramp_stage(0.004, 5, "slide")
    d, ft = rig.cell.data, rig.loop.ft
    mujoco.mj_rnePostConstraint(rig.cell.model, d)
    external = d.cfrc_ext[ft.subtree].sum(0)
    compensated = _inertial_wrench(d, ft.subtree) - d.cfrc_int[rig.cell.ft_body]
    assert np.linalg.norm(external[3:]) > 0.5          # the post drags the gripper
    np.testing.assert_allclose(compensated, external, atol=1e-6 * max(1.0, np.abs(external).max()))
