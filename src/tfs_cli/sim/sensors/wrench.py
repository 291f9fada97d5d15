"""Wrist force/torque sensor: the external wrench on the gripper, in the sensor frame.

A real F/T sensor reads the wrench link7 transmits to the tool (MuJoCo: cfrc_int of the `ft`
body); that raw reading contains the gripper's weight and inertial forces, which a payload
model removes. With an exact payload model the compensated reading equals, by Newton–Euler
for the subtree below the sensor,

    w_ext = Σ_subtree (I_b a_b + v_b ×* I_b v_b) − cfrc_int[ft] = Σ_subtree cfrc_ext[b],

the wrench that contacts and applied forces exert on the F/T body and gripper. We evaluate the
right-hand side (it is cheaper), express it in the `ft` site frame (z along the tool axis, away
from the flange) with torque about the site origin, and add white noise per sample (std in
the preset): (fx, fy, fz) N, (tx, ty, tz) N·m.
"""

from __future__ import annotations

import mujoco
import numpy as np

from tfs_cli.sim.cell import Cell
from tfs_cli.sim.spatial import cross


class WristFT:
    """Samples the compensated external wrench (6,) float32; call after the dynamics are computed."""

    def __init__(self, cell: Cell, cfg: dict, rng: np.random.Generator):
        self.cell = cell
        self.rng = rng
        self.noise = np.r_[[cfg["force_noise"]] * 3, [cfg["torque_noise"]] * 3]
        m, d = cell.model, cell.data
        self.subtree = np.array([b for b in range(m.nbody) if _descends(m, b, cell.ft_body)])
        if not np.array_equal(self.subtree, np.arange(self.subtree[0], self.subtree[-1] + 1)):
            raise ValueError("the bodies below the F/T sensor must be contiguous")
        # views into MjData, so that a sample does no lookups
        self._cfrc_ext = d.cfrc_ext[self.subtree[0]: self.subtree[-1] + 1]
        self._site_pos = d.site_xpos[cell.ft_site]
        self._site_mat = d.site_xmat[cell.ft_site].reshape(3, 3)
        self._ref = d.subtree_com[m.body_rootid[cell.ft_body]]
        self._ext = np.empty(6)

    def true_wrench(self, out: np.ndarray | None = None) -> np.ndarray:
        """Noise-free external wrench (6,) in the site frame: force N, torque N·m about the site
        (written into `out`, a float64 (6,) array, where given)."""
        mujoco.mj_rnePostConstraint(self.cell.model, self.cell.data)
        ext = self._cfrc_ext.sum(0, out=self._ext)          # com-based (torque, force)
        force = ext[3:]
        torque = ext[:3] - cross(self._site_pos - self._ref, force)
        out = np.empty(6) if out is None else out
        np.matmul(force, self._site_mat, out=out[:3])       # Rᵀ f
        np.matmul(torque, self._site_mat, out=out[3:])
        return out

    def sample(self) -> np.ndarray:
        """One noisy sample (6,) float32."""
        return self.add_noise(self.true_wrench())

    def add_noise(self, wrench: np.ndarray) -> np.ndarray:
        """Noisy float32 samples from noise-free ones (..., 6), drawn in order: the same numbers
        as one `sample()` per row."""
        return (wrench + self.rng.standard_normal(wrench.shape) * self.noise).astype(np.float32)


def _descends(m: mujoco.MjModel, body: int, ancestor: int) -> bool:
    while body > 0:
        if body == ancestor:
            return True
        body = m.body_parentid[body]
    return False
