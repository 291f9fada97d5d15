import numpy as np
import pytest

from tfs_cli.sim.cell import Cell
from tfs_cli.sim.loop import STATE_NAMES, EpisodeLoop, Recording
from tfs_cli.sim.sensors.camera import Camera


def record(sim_cfg, seed: int, frames: int = 12, camera: bool = True) -> dict[str, np.ndarray]:
    cell = Cell.build(sim_cfg)
    loop = EpisodeLoop(cell, sim_cfg, seed=seed, camera=Camera(cell, 32, 32) if camera else None)
    loop.reset()
    pos, rot = cell.tcp_pose()
    recording = Recording()
    for k in range(frames):
        loop.observe()
        recording.frames.append(loop.advance(pos + [0.002 * k, 0.0, -0.001 * k], rot, 0.085 - 0.003 * k))
    return recording.stack()


def test_counts_and_clocks(sim_cfg):
    arrays = record(sim_cfg, seed=0, frames=12)
    assert arrays["obs/tactile"].shape == (12, 2, 35, 20, 3) and arrays["obs/tactile"].dtype == np.float32
    assert arrays["obs/wrench"].shape == (48, 6)
    assert arrays["obs/rgb"].shape == (12, 32, 32, 3) and arrays["obs/rgb"].dtype == np.uint8
    assert arrays["obs/state"].shape == (12, len(STATE_NAMES))
    np.testing.assert_allclose(arrays["time/frame"], np.arange(12) / 30, atol=1e-9)
    np.testing.assert_allclose(arrays["time/wrench"], np.arange(48) / 120, atol=1e-9)
    assert np.all(np.diff(arrays["time/wrench"]) > 0) and np.all(np.diff(arrays["time/frame"]) > 0)


def test_same_seed_same_arrays_other_seed_other_noise(sim_cfg):
    first, again, other = record(sim_cfg, 3), record(sim_cfg, 3), record(sim_cfg, 4)
    for key in first:
        np.testing.assert_array_equal(first[key], again[key], err_msg=key)
    assert not np.array_equal(first["obs/wrench"], other["obs/wrench"])
    np.testing.assert_array_equal(first["obs/state"], other["obs/state"])   # noise does not feed back


@pytest.mark.parametrize("rates", [(600, 120, 30), (600, 60, 30)])
def test_other_nested_rates(sim_cfg, rates):
    import copy

    cfg = copy.deepcopy(sim_cfg)
    cfg["rates"] = dict(zip(("physics_hz", "wrench_hz", "frame_hz"), rates, strict=True))
    arrays = record(cfg, 0, frames=6, camera=False)
    assert len(arrays["time/wrench"]) == 6 * rates[1] // rates[2]


def test_wrench_samples_are_the_dynamics_at_their_timestamps(sim_cfg):
    """Each wrench sample equals the F/T model evaluated on the state at its own timestamp."""
    import copy

    import mujoco

    from tfs_cli.sim import probe

    cfg = copy.deepcopy(sim_cfg)
    cfg["wrench"].update(force_noise=0.0, torque_noise=0.0)
    rig = probe.Rig.build(cfg)
    pos, rot = rig.home_pose
    rig.set_grip_force(10.0)
    rig.hold(10, pos, rot, 0.0, "grip")
    loop, m, d = rig.loop, rig.cell.model, rig.cell.data
    d.ctrl[m.actuator("stage").id] = 0.003                 # the post starts moving: a changing load
    loop.observe()
    seen = {}
    original_step = mujoco.mj_step

    def spy(model, data):                                  # record the wrench each step starts from
        mujoco.mj_forward(model, data)
        seen[round(data.time * 600)] = loop.ft.true_wrench()
        original_step(model, data)

    loop_module = __import__("tfs_cli.sim.loop", fromlist=["mujoco"])
    loop_module.mujoco.mj_step, saved = spy, original_step
    try:
        frame = loop.advance(pos, rot, 0.0)
    finally:
        loop_module.mujoco.mj_step = saved
    for j in range(1, 4):
        expected = seen[round(frame.wrench_time[j] * 600)]
        np.testing.assert_allclose(frame.wrench[j], expected, rtol=1e-3, atol=1e-4)
    assert np.ptp(frame.wrench[:, :3], axis=0).max() > 1e-3     # the load does change within the frame
