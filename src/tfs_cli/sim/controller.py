"""Operational-space impedance control of the xArm7 on torque actuators.

At every physics step
    τ = Jᵀ (K e − D ẋ) + N (k_n (q_home − q) − d_n q̇) + c(q, q̇)
with e the TCP pose error (position m, rotation vector rad) to the interpolated target,
ẋ = J q̇ the TCP twist, K = diag(k_pos·I₃, k_rot·I₃) a true stiffness (N/m, N·m/rad, so a target
offset δ below a surface commands a contact force K·δ), D = 2ζ·sqrt(K·diag Λ) critical damping
of the apparent mass Λ = (J M⁻¹ Jᵀ)⁻¹, N = I − Jᵀ J̄ᵀ the dynamically consistent nullspace
projector with J̄ = M⁻¹ Jᵀ Λ, and c the bias forces (gravity, Coriolis) plus the joints' modelled
viscous damping. J, Λ and N are refreshed at `model_update_hz` and folded into one gain
matrix, so each physics step is one small mat-vec.

The pose target is set at the frame rate and interpolated (linear in position, geodesic in
rotation) across the physics steps of one frame.
"""

from __future__ import annotations

import mujoco
import numpy as np

from tfs_cli.sim.cell import Cell
from tfs_cli.sim.spatial import rotation_matrix


def rotation_error(current: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Rotation vector (3,) rad, world frame, that turns `current` (3, 3) into `target` (3, 3)."""
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, (target @ current.T).ravel())
    vec = np.empty(3)
    mujoco.mju_quat2Vel(vec, quat, 1.0)
    return vec


def interpolate_rotation(start: np.ndarray, end: np.ndarray, fractions: np.ndarray) -> np.ndarray:
    """Rotations (n, 3, 3) along the geodesic from `start` to `end` (3, 3) at `fractions` (n,) in [0, 1]:
    `start` turned by the fractions of start⁻¹·end's rotation vector (body frame)."""
    delta = start.T @ rotation_error(start, end)
    return start @ rotation_matrix(np.asarray(fractions, dtype=float)[:, None] * delta)


class ImpedanceController:
    """Task-space impedance controller; call `set_target` once per frame, `apply` every step."""

    def __init__(self, cell: Cell, cfg: dict, physics_hz: int, frame_hz: int):
        self.cell = cell
        self.stiffness = np.r_[[cfg["stiffness_pos"]] * 3, [cfg["stiffness_rot"]] * 3]
        self.damping_ratio = cfg["damping_ratio"]
        self.null_k = cfg["nullspace_stiffness"]
        self.null_d = cfg["nullspace_damping"]
        self.home = np.asarray(cfg["home"], dtype=float)
        self.update_every = physics_hz // cfg["model_update_hz"]
        self.substeps = physics_hz // frame_hz
        # the rotation error enters the gain as sin(θ)·axis = ½·vee(R − Rᵀ): the ½ is folded into
        # the stiffness of the rotation columns (a power of two, so the torques are unchanged)
        self._gain_stiffness = self.stiffness * np.r_[1.0, 1.0, 1.0, 0.5, 0.5, 0.5]
        nv = cell.model.nv
        self._jac = np.zeros((6, nv))
        self._jac_pos, self._jac_rot = self._jac[:3], self._jac[3:]
        self._two_zeta = 2.0 * self.damping_ratio
        self._minv_jt = np.zeros((6, nv))
        self._frac = np.arange(1, self.substeps + 1) / self.substeps
        self._path_pos = np.zeros((self.substeps, 3))
        self._path_rot = np.zeros((self.substeps, 3, 3))
        self._path_key: tuple[bytes, bytes] | None = None    # (start, end) rotations of _path_rot
        self._rows = [(self._path_pos[k], self._path_rot[k]) for k in range(self.substeps)]
        self._step = 0
        self._gain = np.zeros((7, 20))     # τ per unit of [pose error (6), q̇ (7), q (7)]
        self._offset = np.zeros(7)
        self._feedback = np.zeros(20)
        self._x_pos, self._x_rot = self._feedback[:3], self._feedback[3:6]
        self._x_qvel, self._x_qpos = self._feedback[6:13], self._feedback[13:]
        self._rot = np.zeros((3, 3))       # target · currentᵀ at this step
        self._rot_t = self._rot.T
        self._skew = np.zeros(9)           # R − Rᵀ, flattened
        self._skew_m = self._skew.reshape(3, 3)
        self._tau = np.zeros(7)
        # views into MjData (valid across mj_resetData): no lookups on the per-step path
        d = cell.data
        self._qvel = d.qvel[_as_slice(cell.arm_dof)]
        self._qpos = d.qpos[_as_slice(cell.arm_qpos)]
        self._bias = d.qfrc_bias[_as_slice(cell.arm_dof)]
        self._ctrl = d.ctrl[_as_slice(cell.arm_act)]
        self._tcp_pos = d.site_xpos[cell.tcp_site]
        self._tcp_mat = d.site_xmat[cell.tcp_site]
        self._tcp_mat_t = self._tcp_mat.reshape(3, 3).T
        self.target_pos, self.target_rot = cell.tcp_pose()
        self._path_pos[:] = self.target_pos
        self._path_rot[:] = self.target_rot

    def reset(self) -> None:
        """Hold the current TCP pose."""
        self.target_pos, self.target_rot = self.cell.tcp_pose()
        self._path_pos[:] = self.target_pos
        self._path_rot[:] = self.target_rot
        self._path_key = None
        self._step = 0

    def set_target(self, pos: np.ndarray, rot: np.ndarray) -> None:
        """New TCP target (m, rotation matrix) reached at the end of the coming frame."""
        start_pos, start_rot = self.target_pos, self.target_rot
        self._path_pos[:] = start_pos + self._frac[:, None] * (pos - start_pos)
        end_rot = np.asarray(rot, float).copy()
        # a held rotation gives the same geodesic frame after frame: computed once
        key = (start_rot.tobytes(), end_rot.tobytes())
        if key != self._path_key:
            self._path_rot[:] = interpolate_rotation(start_rot, rot, self._frac)
            self._path_key = key
        self.target_pos, self.target_rot = np.asarray(pos, float).copy(), end_rot
        self._step = 0

    def _refresh_model(self) -> None:
        m, d, dof = self.cell.model, self.cell.data, self.cell.arm_dof
        mujoco.mj_jacSite(m, d, self._jac_pos, self._jac_rot, self.cell.tcp_site)
        mujoco.mj_solveM(m, d, self._minv_jt, self._jac)                         # (M⁻¹ Jᵀ)ᵀ, (6, nv)
        jac = self._jac[:, dof]
        minv_jt = self._minv_jt[:, dof].T                                         # (7, 6)
        lam = _inverse_apparent_mass(self._jac @ self._minv_jt.T)                 # (6, 6)
        damping = self._two_zeta * np.sqrt(self.stiffness * np.maximum(lam.diagonal(), 1e-6))
        null = _EYE7 - jac.T @ (minv_jt @ lam).T                                  # (7, 7)
        # τ = G · [e; q̇; q] + g0, with the joints' modelled damping compensated
        self._gain[:, :6] = jac.T * self._gain_stiffness
        self._gain[:, 6:13] = -(jac.T * damping) @ jac - self.null_d * null + np.diag(m.dof_damping[dof])
        self._gain[:, 13:] = -self.null_k * null
        self._offset = self.null_k * null @ self.home

    def apply(self) -> None:
        """Write the joint torques for the current physics step into `data.ctrl`."""
        step = self._step
        if step % self.update_every == 0:
            self._refresh_model()
        path_pos, path_rot = self._rows[step if step < self.substeps else -1]
        np.subtract(path_pos, self._tcp_pos, out=self._x_pos)
        np.matmul(path_rot, self._tcp_mat_t, out=self._rot)
        np.subtract(self._rot, self._rot_t, out=self._skew_m)
        self._skew.take(_VEE, out=self._x_rot)       # 2 sin(θ)·axis: the small-angle rotation error
        np.copyto(self._x_qvel, self._qvel)
        np.copyto(self._x_qpos, self._qpos)
        np.matmul(self._gain, self._feedback, out=self._tau)
        np.add(self._tau, self._offset, out=self._ctrl)
        np.add(self._ctrl, self._bias, out=self._ctrl)
        self._step = step + 1


_EYE7 = np.eye(7)
_EYE7.flags.writeable = False
_VEE = np.array([7, 2, 3])           # (R − Rᵀ)[2,1], [0,2], [1,0] of a flattened 3x3


def _inverse_apparent_mass(inv_lam: np.ndarray) -> np.ndarray:
    """Λ = (J M⁻¹ Jᵀ)⁻¹, by pseudo-inverse when J is near a singularity."""
    try:
        lam = np.linalg.inv(inv_lam)
    except np.linalg.LinAlgError:
        return np.linalg.pinv(inv_lam, rcond=1e-4)
    if np.abs(lam).max() > 1e4:   # apparent mass above 10 t: treat as singular
        return np.linalg.pinv(inv_lam, rcond=1e-4)
    return lam


def _as_slice(index: np.ndarray) -> slice:
    """A contiguous index array as a slice, so that indexing gives a view into MjData."""
    if not np.array_equal(index, np.arange(index[0], index[0] + len(index))):
        raise ValueError(f"arm addresses must be contiguous, got {index}")
    return slice(int(index[0]), int(index[0]) + len(index))
