"""Marker-displacement tactile sensor: a 35 x 20 x 3 field (dx, dy, dz in mm, pad frame) per finger.

Pad frame (same sensor mounted on both fingers): x across the pad (22 mm, columns), y along
the finger toward the gripper base (37.5 mm, rows), z into the gel. Row i, column j of the
field is taxel (i, j) of MuJoCo's 35 x 20 plate.

Per frame, from the contact state (a Winkler foundation: pressure proportional to the local
indentation, so MuJoCo's penetration depth d gives where the pad is pressed, and the contact
force gives how hard, independent of the touching object's mass):
  pressure   p_ij = F_n · w_ij / A, w = d / Σd, F_n the pad's normal contact force, A the taxel area;
  normal     dz_ij = c_n · p_ij;
  lateral    (dx, dy)_lat = −g_l ∇φ, with −∇²φ = dz, φ = 0 on the border (the gel bulges outward
             from an indentation); solved in the discrete sine basis, factored once;
  shear      (dx, dy)_sh = c_s · t_ij / A, with t the tangential traction carrying the pad's
             measured tangential force F_t and twisting moment M_z about the pressure centre c:
                 t_ij = w_ij [F_t + M_z ẑ × r_ij / Σ w|r|²],  r = x − c,
             capped at the local Coulomb limit μ p_ij A (slipping taxels);
  spreading  a Gaussian kernel (elastic coupling of neighbouring markers);
then a first-order elastomer response (time constant τ), a fixed latency of L frames, and
white noise. Shear therefore points where the contacting surface drags the gel: an object
sliding toward +x across the pad gives shear toward +x.
"""

from __future__ import annotations

from collections import deque

import cv2
import mujoco
import numpy as np

from tfs_cli.sim.cell import Cell
from tfs_cli.sim.spatial import cross

ROWS, COLS = 35, 20


class PoissonGradient:
    """(∂φ/∂x, ∂φ/∂y) of −∇²φ = d on the taxel grid, φ = 0 outside it (5-point stencil).

    The Dirichlet Laplacian is diagonal in the discrete sine basis, so the solve is two pairs
    of small matrix products (factored once). x runs along columns, y along rows; the result
    is in units of d per taxel.
    """

    def __init__(self, rows: int = ROWS, cols: int = COLS):
        self.basis_r, eig_r = _sine_basis(rows)
        self.basis_c, eig_c = _sine_basis(cols)
        self.inv_eig = 1.0 / (eig_r[:, None] + eig_c[None, :])

    def potential(self, depth: np.ndarray) -> np.ndarray:
        """φ (..., rows, cols) for depth maps (..., rows, cols)."""
        spectrum = self.basis_r @ depth @ self.basis_c
        return self.basis_r @ (spectrum * self.inv_eig) @ self.basis_c

    def __call__(self, depth: np.ndarray) -> np.ndarray:
        """Gradient (..., rows, cols, 2) of the potential of `depth` (..., rows, cols)."""
        phi = self.potential(depth)
        grad = np.empty(phi.shape + (2,))
        padded = np.zeros(phi.shape[:-2] + (phi.shape[-2] + 2, phi.shape[-1] + 2))
        padded[..., 1:-1, 1:-1] = phi
        np.subtract(padded[..., 1:-1, 2:], padded[..., 1:-1, :-2], out=grad[..., 0])
        np.subtract(padded[..., 2:, 1:-1], padded[..., :-2, 1:-1], out=grad[..., 1])
        grad *= 0.5
        return grad


def _sine_basis(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Orthonormal DST-I matrix (n, n) and the eigenvalues of the 1-D Dirichlet Laplacian."""
    k = np.arange(1, n + 1)
    basis = np.sqrt(2.0 / (n + 1)) * np.sin(np.pi * np.outer(k, k) / (n + 1))
    return basis, 2.0 - 2.0 * np.cos(np.pi * k / (n + 1))


class TactileSensors:
    """Both fingers' tactile fields; `sample()` once per frame returns (2, 35, 20, 3) float32 mm."""

    def __init__(self, cell: Cell, cfg: dict, frame_hz: int, rng: np.random.Generator):
        self.cell = cell
        self.cfg = cfg
        self.rng = rng
        self.gradient = PoissonGradient()
        self.alpha = 1.0 - np.exp(-1.0 / (frame_hz * cfg["time_constant"])) if cfg["time_constant"] > 0 else 1.0
        self.pad_rot_local, self.taxel_xy = self._pad_geometry()
        self.taxel_xy_m = self.taxel_xy / 1000.0
        self.taxel_area = _taxel_area(self.taxel_xy)          # mm²
        self._perp = np.array([-1.0, 1.0])                    # (y, x) → (−y, x): ẑ × r
        start = cell.tactile_adr
        if start[1] != start[0] + 3 * ROWS * COLS:
            raise ValueError("the two tactile sensors must be adjacent in sensordata")
        # depth of both plates: channel 0 of each (3, 700) block, as one strided view
        self._depth_view = cell.data.sensordata[start[0]: start[0] + 6 * ROWS * COLS].reshape(2, 3, ROWS * COLS)[:, 0]
        self._no_contact = np.zeros((2, ROWS, COLS, 3))        # the field without contact (read-only)
        self._no_contact.flags.writeable = False
        self.reset()

    def reset(self) -> None:
        self.state = np.zeros((2, ROWS, COLS, 3))
        # float32 fields on their way out (each its own array: the noise is added in place)
        self.pipeline = deque(np.zeros((2, ROWS, COLS, 3), np.float32) for _ in range(self.cfg["latency_frames"]))

    def _pad_geometry(self) -> tuple[np.ndarray, np.ndarray]:
        """Pad-frame rotation in each finger body (2, 3, 3) and taxel (x, y) in mm (2, 700, 2)."""
        m = self.cell.model
        d = mujoco.MjData(m)
        mujoco.mj_kinematics(m, d)
        rots, coords = [], []
        for plate in self.cell.plate_geoms:
            mesh = m.geom_dataid[plate]
            verts = m.mesh_vert[m.mesh_vertadr[mesh]: m.mesh_vertadr[mesh] + m.mesh_vertnum[mesh]]
            world = d.geom_xpos[plate] + verts @ d.geom_xmat[plate].reshape(3, 3).T
            grid = world.reshape(ROWS, COLS, 3)
            x_axis = _unit(grid[:, -1].mean(0) - grid[:, 0].mean(0))      # increasing column
            y_axis = _unit(grid[-1].mean(0) - grid[0].mean(0))            # increasing row
            rot_world = np.column_stack([x_axis, y_axis, np.cross(x_axis, y_axis)])
            body_rot = d.xmat[m.geom_bodyid[plate]].reshape(3, 3)
            rots.append(body_rot.T @ rot_world)
            centre = world.mean(0)
            coords.append(1000.0 * (world - centre) @ rot_world[:, :2])
        return np.array(rots), np.array(coords)

    def pad_rotation(self, finger: int) -> np.ndarray:
        """World rotation (3, 3) of a pad frame; columns are the pad's x, y, z axes."""
        body = self.cell.model.geom_bodyid[self.cell.plate_geoms[finger]]
        return self.cell.data.xmat[body].reshape(3, 3) @ self.pad_rot_local[finger]

    def _pad_loads(self) -> tuple[np.ndarray, np.ndarray]:
        """Force (2, 3) N that touching objects apply to each pad and its moment (2, 3) N·m about
        the pad centre, both in the pad frames, summed over the pad geoms' contacts.

        With elliptic friction cones a contact's force in its own frame is its efc_force block
        (normal, two tangents, torsion), as mj_contactForce would return it.
        """
        d, ncon = self.cell.data, self.cell.data.ncon
        con = d.contact
        geom = con.geom[:ncon]
        pads = self.cell.pad_geoms
        # (2, ncon): +1 where the pad is geom2 (the contact force acts on it), −1 where it is geom1
        weight = (geom[None, :, 1] == pads[:, None]).astype(float) - (geom[None, :, 0] == pads[:, None])
        if not weight.any():
            return np.zeros((2, 3)), np.zeros((2, 3))
        components = np.arange(4)
        index = con.efc_address[:ncon, None] + components
        local = np.where(components < con.dim[:ncon, None], d.efc_force[np.minimum(index, d.nefc - 1)], 0.0)
        frame = con.frame[:ncon].reshape(-1, 3, 3)                        # rows: normal, tangent1, tangent2
        f_world = (frame * local[:, :3, None]).sum(1)                     # on geom2, world frame
        t_world = frame[:, 0] * local[:, 3:4]                             # torsional friction torque
        force = weight @ f_world
        centres = d.geom_xpos[self.cell.plate_geoms]
        moment = weight @ (t_world + cross(con.pos[:ncon], f_world)) - cross(centres, force)
        rots = np.stack([self.pad_rotation(f) for f in range(2)])         # (2, 3, 3)
        return np.einsum("fji,fj->fi", rots, force), np.einsum("fji,fj->fi", rots, moment)

    def instantaneous(self) -> np.ndarray:
        """The field (2, 35, 20, 3) mm implied by the current contact state, before gel dynamics
        (without contact a shared read-only array of zeros)."""
        cfg = self.cfg
        depth = 1000.0 * self._depth_view.reshape(2, ROWS * COLS)           # mm, channel 0 of each plate
        if not depth.any():
            return self._no_contact
        field = np.zeros((2, ROWS, COLS, 3))
        loads, moments = self._pad_loads()
        normal = np.maximum(loads[:, 2], 0.0)                               # N pressing into each gel
        total = depth.sum(1, keepdims=True)
        weights = depth / np.where(total > 0, total, 1.0)
        dz = (cfg["normal_compliance"] / self.taxel_area) * normal[:, None] * weights
        field[..., 2] = dz.reshape(2, ROWS, COLS)
        field[..., :2] = -cfg["lateral_gain"] * self.gradient(field[..., 2])
        shear = self._traction(weights, loads[:, :2], moments[:, 2], normal)
        field[..., :2] += (cfg["shear_compliance"] / self.taxel_area) * shear.reshape(2, ROWS, COLS, 2)
        if cfg["spread"] > 0:          # both fingers' six channels in one pass
            stacked = field.transpose(1, 2, 0, 3).reshape(ROWS, COLS, 6)
            blurred = cv2.GaussianBlur(stacked, (0, 0), cfg["spread"], borderType=cv2.BORDER_CONSTANT)
            field = blurred.reshape(ROWS, COLS, 2, 3).transpose(2, 0, 1, 3)
        return field

    def _traction(self, w: np.ndarray, f_t: np.ndarray, m_z: np.ndarray, f_n: np.ndarray) -> np.ndarray:
        """Tangential traction per taxel (2, 700, 2) N, Winkler-distributed and Coulomb-capped.

        `w` (2, 700) are the pressure weights (each row sums to 1, or is 0 without contact);
        f_t (2, 2) N and m_z (2,) N·m (about each pad centre) are the pad-frame tangential forces
        and twisting moments; f_n (2,) N the normal forces.
        """
        xy = self.taxel_xy_m                                                 # (2, 700, 2) m
        c = np.einsum("fk,fkj->fj", w, xy)                                   # pressure centres (2, 2)
        r = xy - c[:, None]
        polar = np.einsum("fk,fk->f", w, _norm2(r))
        m_c = m_z - (c[:, 0] * f_t[:, 1] - c[:, 1] * f_t[:, 0])              # moments about c
        spin = np.where(polar > 1e-12, m_c / np.where(polar > 1e-12, polar, 1.0), 0.0)
        # t = w (F_t + spin · (ẑ × r)), evaluated in place
        t = np.multiply(spin[:, None, None], r[..., ::-1])
        t *= self._perp
        np.add(f_t[:, None], t, out=t)
        np.multiply(w[..., None], t, out=t)
        limit = (self.cfg["friction"] * f_n)[:, None] * w
        mag = np.sqrt(_norm2(t))
        slipping = mag > limit
        t[slipping] *= (limit[slipping] / mag[slipping])[:, None]
        return t

    def sample(self) -> np.ndarray:
        """Advance one frame: gel response, latency, noise. Returns (2, 35, 20, 3) float32 mm."""
        field = self.instantaneous()
        if field is self._no_contact:       # s + α(0 − s) ≡ s − α·s, bit for bit
            self.state -= self.alpha * self.state
        else:
            self.state += self.alpha * (field - self.state)
        self.pipeline.append(self.state.astype(np.float32))
        out = self.pipeline.popleft()
        if self.cfg["noise"] > 0:
            out += np.float32(self.cfg["noise"]) * self.rng.standard_normal(out.shape, dtype=np.float32)
        return out


def _norm2(v: np.ndarray) -> np.ndarray:
    """Squared length over a last axis of 2, v₀² + v₁² (what .sum(-1) gives, at a third of its cost)."""
    x, y = v[..., 0], v[..., 1]
    return x * x + y * y


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _taxel_area(xy: np.ndarray) -> float:
    grid = xy[0].reshape(ROWS, COLS, 2)
    dx = np.linalg.norm(grid[0, 1] - grid[0, 0])
    dy = np.linalg.norm(grid[1, 0] - grid[0, 0])
    return float(dx * dy)
