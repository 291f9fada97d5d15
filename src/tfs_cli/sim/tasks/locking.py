"""Bulb Insertion & Locking (`locking`).

The socket is a ring of box segments on the table (its rim's inner edge chamfered) with two
L-shaped slots (bayonet): a
vertical channel from the rim down to a horizontal channel that runs `lock_angle` degrees
around the ring and ends at a stop. The bulb's base carries two pins. Stage 1 (50%): both
pins are in the horizontal channel's height band inside the ring. Stage 2 (100%): the bulb
has turned to within `lock_tolerance` of the lock angle with the pins in the band; the task
then switches on a weld equality between bulb and socket (the detent), so it stays locked.
"""

from __future__ import annotations

import mujoco
import numpy as np

from tfs_cli.sim.loop import EpisodeLoop
from tfs_cli.sim.spatial import mat_to_quat
from tfs_cli.sim.tasks.base import TwoStageTask, home_start, place_in_grasp, settle_to
from tfs_cli.sim.tasks.chamfer import chamfered_wall

BOX, CYLINDER = mujoco.mjtGeom.mjGEOM_BOX, mujoco.mjtGeom.mjGEOM_CYLINDER


def rot_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def wrap(angle: float) -> float:
    return float((angle + np.pi) % (2 * np.pi) - np.pi)


class Locking(TwoStageTask):
    """Insert the bulb's pins into the bayonet slots and twist it until it locks."""

    def add_objects(self, spec: mujoco.MjSpec) -> None:
        sock, bulb = self.params["socket"], self.params["bulb"]
        yaw = np.deg2rad(sock["yaw"])
        socket = spec.worldbody.add_body(name="socket", pos=[sock["x"], sock["y"], 0.0],
                                         quat=mat_to_quat(rot_z(yaw)))
        friction = [sock["friction"], 0.005, 0.0001]
        outer = sock["inner_radius"] + sock["wall"]
        socket.add_geom(name="socket_floor", type=CYLINDER, size=[outer + 0.004, 0.002, 0], pos=[0, 0, 0.002],
                        rgba=[0.3, 0.3, 0.35, 1], friction=friction)
        floor = 0.004
        n = sock["segments"]
        step = 2 * np.pi / n
        lock = np.deg2rad(sock["lock_angle"])
        low, high = sock["channel"]
        layers = [(floor, floor + low, lambda a: True),                                     # below the channel
                  (floor + low, floor + high, lambda a: not self._in_channel(a, lock, step)),  # the horizontal channel
                  (floor + high, floor + sock["height"], lambda a: not self._in_entry(a, step))]  # the vertical entries
        radius = sock["inner_radius"] + sock["wall"] / 2
        half_t = radius * np.tan(step / 2) + 1e-4
        for layer, (z0, z1, solid) in enumerate(layers):
            for i in range(n):
                angle = (i + 0.5) * step
                if not solid(angle):
                    continue
                if layer == len(layers) - 1:          # the rim: its inner edge chamfered
                    edge = [sock["inner_radius"] * np.cos(angle), sock["inner_radius"] * np.sin(angle), z1]
                    chamfered_wall(socket, f"wall{layer}_{i}", np.array(edge), angle - np.pi / 2, 2 * half_t, sock["wall"],
                                   z1 - z0, sock["chamfer"], rgba=[0.55, 0.55, 0.6, 1], friction=friction)
                    continue
                socket.add_geom(name=f"wall{layer}_{i}", type=BOX, size=[sock["wall"] / 2, half_t, (z1 - z0) / 2],
                                pos=[radius * np.cos(angle), radius * np.sin(angle), (z0 + z1) / 2],
                                quat=mat_to_quat(rot_z(angle)), rgba=[0.55, 0.55, 0.6, 1], friction=friction)
        body = spec.worldbody.add_body(name="bulb", pos=[0, 0, 0.6])
        body.add_freejoint(name="bulb")
        cap, neck, base, pin = bulb["cap"], bulb["neck"], bulb["base"], bulb["pin"]
        body.add_geom(name="cap", type=BOX, size=cap, mass=bulb["mass"] * 0.4, rgba=[0.85, 0.7, 0.3, 1],
                      friction=[1.0, 0.01, 0.0001])
        z_neck = cap[2] + neck[1]
        body.add_geom(name="neck", type=CYLINDER, size=[neck[0], neck[1], 0], pos=[0, 0, z_neck],
                      mass=bulb["mass"] * 0.2, rgba=[0.95, 0.95, 0.8, 0.9])
        z_base = z_neck + neck[1] + base[1]
        # the body frame's z runs down the tool axis; the base's bottom is at z_base + base half height
        body.add_geom(name="base", type=CYLINDER, size=[base[0], base[1], 0], pos=[0, 0, z_base],
                      mass=bulb["mass"] * 0.3, rgba=[0.7, 0.7, 0.72, 1], friction=friction)
        z_pin = z_base + base[1] - bulb["pin_height"]
        for k, angle in enumerate((0.0, np.pi)):
            body.add_geom(name=f"pin{k}", type=BOX, size=pin, mass=bulb["mass"] * 0.05,
                          pos=[(base[0] + pin[0] - 0.001) * np.cos(angle), (base[0] + pin[0] - 0.001) * np.sin(angle), z_pin],
                          quat=mat_to_quat(rot_z(angle)), rgba=[0.8, 0.5, 0.2, 1], friction=friction)
        self.base_bottom = z_base + base[1]              # in the bulb frame, along the tool axis
        spec.add_equality(name="detent", type=mujoco.mjtEq.mjEQ_WELD, name1="socket", name2="bulb",
                          objtype=mujoco.mjtObj.mjOBJ_BODY, active=False)

    @staticmethod
    def _in_entry(angle: float, step: float) -> bool:
        """Segments left out for the vertical channels (at 0 and 180 degrees)."""
        return min(abs(wrap(angle)), abs(wrap(angle - np.pi))) < step

    @staticmethod
    def _in_channel(angle: float, lock: float, step: float) -> bool:
        """Segments left out for the horizontal channels (0 → lock and 180 → 180 + lock)."""
        for start in (0.0, np.pi):
            rel = (angle - start) % (2 * np.pi)
            if rel < lock + step / 2 or rel > 2 * np.pi - step:
                return True
        return False

    def bind(self, cell) -> None:
        super().bind(cell)
        m = cell.model
        self.socket_body, self.bulb_body = m.body("socket").id, m.body("bulb").id
        self.detent = m.equality("detent").id
        self._object_ids = np.array([self.socket_body, self.bulb_body])
        self.pins = [m.geom("pin0").id, m.geom("pin1").id]
        self.stage_reached = 0

    # --- geometry ----------------------------------------------------------------------------
    def socket_pose(self) -> tuple[np.ndarray, float]:
        """Socket origin (3,) m (its floor is 4 mm above) and yaw (rad)."""
        d = self.cell.data
        rot = d.xmat[self.socket_body].reshape(3, 3)
        return d.xpos[self.socket_body].copy(), float(np.arctan2(rot[1, 0], rot[0, 0]))

    def bulb_pose(self, twist: float, lift: float, pose: tuple[np.ndarray, float] | None = None,
                  ) -> tuple[np.ndarray, np.ndarray]:
        """TCP target with the bulb on the socket axis, turned `twist` rad past the entry, its base
        bottom `lift` m above the socket floor."""
        origin, yaw = self.socket_pose() if pose is None else pose
        rot = rot_z(yaw + twist) @ self.home_rot
        bottom = origin + np.array([0.0, 0.0, 0.004 + lift])
        offset = self.params["bulb"]["grasp_offset"] + self.base_bottom
        return bottom - rot[:, 2] * offset, rot

    def pin_state(self) -> tuple[float, bool]:
        """Bulb twist past the entry (rad) and whether both pins are in the channel band inside the ring."""
        d = self.cell.data
        origin, yaw = self.socket_pose()
        low, high = self.params["socket"]["channel"]
        in_band = True
        for pin in self.pins:
            rel = rot_z(yaw).T @ (d.geom_xpos[pin] - origin)
            z = rel[2] - 0.004
            in_band &= bool(low - 0.001 <= z <= high + 0.001 and np.hypot(rel[0], rel[1]) < 0.03)
        bulb_rot = d.xmat[self.bulb_body].reshape(3, 3)
        twist = wrap(np.arctan2(bulb_rot[1, 0], bulb_rot[0, 0]) - np.arctan2(self.home_rot[1, 0], self.home_rot[0, 0])
                     - yaw)
        return twist, in_band

    # --- episode -----------------------------------------------------------------------------
    def reset(self, loop: EpisodeLoop) -> None:
        loop.reset()
        self.home_rot = loop.cell.tcp_pose()[1]
        bulb = self.params["bulb"]
        place_in_grasp(loop, "bulb", bulb["cap"][1], bulb["grasp_offset"], bulb["grip_force"])
        settle_to(loop, home_start(loop, self.params["start"]), self.home_rot)

    def after_frame(self, loop: EpisodeLoop) -> None:
        twist, in_band = self.pin_state()
        if in_band and self.stage_reached < 1:
            self.stage_reached = 1
        lock = np.deg2rad(self.params["socket"]["lock_angle"])
        tolerance = np.deg2rad(self.params["scoring"]["lock_tolerance"])
        if self.stage_reached == 1 and in_band and twist >= lock - tolerance:
            self.stage_reached = 2
            self._lock(loop)

    def _lock(self, loop: EpisodeLoop) -> None:
        """Switch the detent weld on at the current relative pose."""
        m, d = self.cell.model, self.cell.data
        sock, bulb = self.socket_body, self.bulb_body
        rel_pos = d.xmat[sock].reshape(3, 3).T @ (d.xpos[bulb] - d.xpos[sock])
        rel_quat = np.empty(4)
        inv = np.empty(4)
        mujoco.mju_negQuat(inv, d.xquat[sock])
        mujoco.mju_mulQuat(rel_quat, inv, d.xquat[bulb])
        # weld data: anchor on body2 (3), body2's pose in body1's frame (3 + 4), torque scale, and a
        # last flag that is 0 for an explicit pose
        data = m.eq_data[self.detent]
        data[:] = 0.0
        data[3:6], data[6:10], data[10] = rel_pos, rel_quat, 1.0
        d.eq_active[self.detent] = 1


    @property
    def locked(self) -> bool:
        return self.stage_reached == 2
