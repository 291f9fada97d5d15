"""The multi-rate episode loop: physics at 600 Hz, wrench at 120 Hz, frames at 30 Hz.

Per frame k (t_k = k·Δt_frame): the dynamics are evaluated once with every sensor enabled
(RGB, tactile, state and the first wrench sample of the frame, all at t_k); then the frame's
physics steps run with the controller applied at every step and the remaining wrench samples
taken at t_k + j·Δt_wrench (j = 1..n−1) from the dynamics each step computes. MuJoCo's own
sensor stage stays disabled on the other steps, so the 700-taxel plates cost nothing there.
An episode of T frames therefore holds exactly T frames and n·T wrench samples (n = 4).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from tfs_cli.sim.cell import Cell
from tfs_cli.sim.controller import ImpedanceController
from tfs_cli.sim.sensors.camera import Camera
from tfs_cli.sim.sensors.tactile import TactileSensors
from tfs_cli.sim.sensors.wrench import WristFT

SENSOR_OFF = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
UNSTABLE = (mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL)


class SimulationUnstable(RuntimeError):
    """MuJoCo met a NaN/inf or huge value and reset the state; the episode cannot go on."""


@dataclass
class Frame:
    """One 30 Hz observation and the wrench samples of its frame period."""

    time: float                 # s
    rgb: np.ndarray | None      # uint8 (H, W, 3)
    tactile: np.ndarray         # float32 (2, 35, 20, 3) mm
    state: np.ndarray           # float32 (D,), names in STATE_NAMES
    wrench: np.ndarray          # float32 (n, 6) N, N·m
    wrench_time: np.ndarray     # float64 (n,) s


STATE_NAMES = (
    [f"ee_pos_{a}" for a in "xyz"]
    + [f"ee_rot6d_{i}" for i in range(6)]
    + ["gripper_width"]
    + [f"joint{i}" for i in range(1, 8)]
)


@dataclass
class Recording:
    """Arrays of a recorded run, stacked over frames."""

    frames: list[Frame] = field(default_factory=list)

    def stack(self) -> dict[str, np.ndarray]:
        out = {
            "time/frame": np.array([f.time for f in self.frames]),
            "obs/tactile": np.stack([f.tactile for f in self.frames]),
            "obs/state": np.stack([f.state for f in self.frames]),
            "obs/wrench": np.concatenate([f.wrench for f in self.frames]),
            "time/wrench": np.concatenate([f.wrench_time for f in self.frames]),
        }
        if self.frames and self.frames[0].rgb is not None:
            out["obs/rgb"] = np.stack([f.rgb for f in self.frames])
        return out


class EpisodeLoop:
    """Runs a cell at the preset's rates; `observe()` then `advance(target)` once per frame."""

    def __init__(self, cell: Cell, sim_cfg: dict, seed: int = 0, camera: Camera | None = None):
        rates = sim_cfg["rates"]
        self.cell = cell
        self.cfg = sim_cfg
        self.steps_per_frame = rates["physics_hz"] // rates["frame_hz"]
        self.steps_per_wrench = rates["physics_hz"] // rates["wrench_hz"]
        self.frame_dt = 1.0 / rates["frame_hz"]
        self.camera = camera
        self.rng = np.random.default_rng(seed)
        self.controller = ImpedanceController(cell, sim_cfg["controller"], rates["physics_hz"], rates["frame_hz"])
        self.ft = WristFT(cell, sim_cfg["wrench"], self.rng)
        self.tactile = TactileSensors(cell, sim_cfg["tactile"], rates["frame_hz"], self.rng)
        self.frame_index = 0
        self._pending: Frame | None = None
        per_frame = self.steps_per_frame // self.steps_per_wrench
        # after which physics steps of a frame a wrench sample is taken (row 0 comes from observe)
        self._sample_row = [step // self.steps_per_wrench if step and step % self.steps_per_wrench == 0 else 0
                            for step in range(self.steps_per_frame)]
        self._truth = np.empty((per_frame, 6))            # noise-free samples 1..n−1 of a frame
        self._wrench_offsets = np.arange(per_frame) * (self.steps_per_wrench * cell.model.opt.timestep)
        self._warnings = [(kind, cell.data.warning[kind]) for kind in UNSTABLE]   # views, valid across resets

    def reset(self, home: np.ndarray | None = None, width: float = 0.085) -> None:
        """Arm to `home` (default: the preset's), gripper open to `width` m, sensors cleared."""
        home = np.asarray(self.cfg["controller"]["home"] if home is None else home, dtype=float)
        self.cell.reset(home, width)
        self.controller.reset()
        self.tactile.reset()
        self.frame_index = 0
        self._pending = None

    def restart_clock(self) -> None:
        """Make the current instant t = 0, frame 0 (after an unrecorded lead-in)."""
        self.cell.data.time = 0.0
        self.frame_index = 0
        self._pending = None

    def observe(self) -> Frame:
        """Evaluate the dynamics at t_k with sensors on and return frame k (wrench filled by advance)."""
        m, d = self.cell.model, self.cell.data
        m.opt.disableflags &= ~SENSOR_OFF
        mujoco.mj_forward(m, d)
        m.opt.disableflags |= SENSOR_OFF
        first = self.ft.sample()
        cell = self.cell
        rot = d.site_xmat[cell.tcp_site]                    # row-major 3x3: columns 0, 1 are [0::3], [1::3]
        state = np.empty(len(STATE_NAMES), dtype=np.float32)
        state[:3] = d.site_xpos[cell.tcp_site]
        state[3:6] = rot[0::3]
        state[6:9] = rot[1::3]
        state[9] = d.qpos[cell.finger_qpos].sum()
        state[10:] = d.qpos[cell.arm_qpos]
        self._pending = Frame(
            time=d.time,
            rgb=self.camera.render() if self.camera is not None else None,
            tactile=self.tactile.sample(),
            state=state,
            wrench=first[None],
            wrench_time=np.array([d.time]),
        )
        return self._pending

    def advance(self, target_pos: np.ndarray, target_rot: np.ndarray, width: float | None = None) -> Frame:
        """Run one frame period toward the TCP target (m, 3x3) and gripper width (m); return frame k."""
        if self._pending is None:
            self.observe()
        frame, m, d = self._pending, self.cell.model, self.cell.data
        if width is not None:
            d.ctrl[self.cell.gripper_act] = width
        self.controller.set_target(target_pos, target_rot)
        truth = self._truth
        apply, step_physics, measure = self.controller.apply, mujoco.mj_step, self.ft.true_wrench
        for row in self._sample_row:
            apply()
            step_physics(m, d)                 # evaluates the dynamics at t_k + step·dt, then integrates
            if row:
                measure(truth[row])
        # the noise of samples 1..n−1 is drawn after the frame's steps, in sample order: nothing
        # else draws from the generator in between, so the numbers are those of one draw per sample
        wrench = np.empty((len(truth), 6), dtype=np.float32)
        wrench[0] = frame.wrench[0]
        wrench[1:] = self.ft.add_noise(truth[1:])
        frame.wrench = wrench
        frame.wrench_time = frame.time + self._wrench_offsets
        for kind, warning in self._warnings:
            if warning.number:
                raise SimulationUnstable(f"{kind.name} in the frame at t = {frame.time:.3f} s")
        self._pending = None
        self.frame_index += 1
        return frame

    def hold(self, frames: int, target_pos: np.ndarray, target_rot: np.ndarray, width: float | None = None,
             recording: Recording | None = None) -> None:
        """Run `frames` frames toward a fixed target, optionally recording them."""
        for _ in range(frames):
            self.observe()
            frame = self.advance(target_pos, target_rot, width)
            if recording is not None:
                recording.frames.append(frame)
