"""Card Swiping (`swiping`) and its angle perturbation (`swiping_p`).

The reader is a base block with a slot between two walls along its local x axis (their inner
top edges chamfered: the flared entry real readers have), on a servoed
vertical hinge (yaw). The card is held by its upper part between the pads. The path
coordinate is the card centre's position along the slot, s ∈ [0, L − card length], so that
s = 0 and s = end keep the whole card inside the slot. A bin counts when the card centre
passes it while the card is seated: its lowest corner at least `seated_depth` below the wall
tops and its centre between the walls.
"""

from __future__ import annotations

import mujoco
import numpy as np

from tfs_cli.sim.loop import EpisodeLoop
from tfs_cli.sim.tasks.base import Event, Task, home_start, place_in_grasp, settle_to
from tfs_cli.sim.tasks.chamfer import chamfered_wall
from tfs_cli.sim.tasks.coverage import PathCoverage

BOX = mujoco.mjtGeom.mjGEOM_BOX
CORNERS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)


def rot_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class Swiping(Task):
    """Swipe the held card through the reader's slot while keeping it seated."""

    def add_objects(self, spec: mujoco.MjSpec) -> None:
        r, card = self.params["reader"], self.params["card"]
        length, width, depth, wall = r["slot_length"], r["slot_width"], r["slot_depth"], r["wall"]
        base_half_w, base_h = r["base"]
        reader = spec.worldbody.add_body(name="reader", pos=[r["x"], r["y"], 0.001])
        reader.add_joint(name="reader_yaw", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1], damping=5.0,
                         ref=0.0)
        friction = [r["friction"], 0.005, 0.0001]
        reader.add_geom(name="reader_base", type=BOX, size=[length / 2 + 0.01, base_half_w, base_h / 2],
                        pos=[0, 0, base_h / 2], mass=1.0, rgba=[0.25, 0.27, 0.32, 1], friction=friction)
        for side, name in ((1, "wall_left"), (-1, "wall_right")):
            chamfered_wall(reader, name, np.array([0.0, side * width / 2, base_h + depth]), 0.0 if side > 0 else np.pi,
                           length, wall, depth, r["chamfer"], friction=friction, mass=0.1, rgba=[0.35, 0.38, 0.45, 1])
        reader.add_geom(name="read_head", type=BOX, contype=0, conaffinity=0, size=[0.006, 0.0015, 0.003],
                        pos=[0, width / 2 + 0.0015, base_h + depth / 2], rgba=[0.9, 0.3, 0.2, 1], mass=0.0)
        actuator = spec.add_actuator(name="reader_yaw", target="reader_yaw", trntype=mujoco.mjtTrn.mjTRN_JOINT)
        actuator.set_to_position(kp=800.0, kv=60.0)
        body = spec.worldbody.add_body(name="card", pos=[0, 0, 0.6])
        body.add_freejoint(name="card")
        body.add_geom(name="card", type=BOX, size=card["size"], mass=card["mass"], rgba=[0.95, 0.95, 0.98, 1],
                      friction=[0.8, 0.005, 0.0001])

    def bind(self, cell) -> None:
        super().bind(cell)
        m, r = cell.model, self.params["reader"]
        self.reader_body, self.card_body = m.body("reader").id, m.body("card").id
        self.yaw_qpos = m.jnt_qposadr[m.joint("reader_yaw").id]
        self.yaw_act = m.actuator("reader_yaw").id
        self._object_ids = np.array([self.reader_body, self.card_body])
        card = self.params["card"]["size"]
        self.card_half = np.array(card)
        self.card_length = 2 * card[0]
        self.floor = r["base"][1]
        self.rim = self.floor + r["slot_depth"]
        self.travel = r["slot_length"] - self.card_length
        self.coverage = PathCoverage(self.travel, self.params["scoring"]["bins"])
        self.seated = False
        self._seated_since: float | None = None

    # --- geometry ----------------------------------------------------------------------------
    def reader_pose(self) -> tuple[np.ndarray, float]:
        """Reader origin (3,) m and total yaw (rad) about world z."""
        d = self.cell.data
        return d.xpos[self.reader_body].copy(), float(self.base_yaw + d.qpos[self.yaw_qpos])

    def card_along(self, s: float, lift: float, pose: tuple[np.ndarray, float] | None = None,
                   ) -> tuple[np.ndarray, np.ndarray]:
        """TCP target that puts the card centre at path coordinate `s` with its lower edge
        `lift` m above the slot floor (negative: pressed into it), card along the slot."""
        origin, yaw = self.reader_pose() if pose is None else pose
        rot = rot_z(yaw)
        u = s - self.travel / 2
        centre = origin + rot @ np.array([u, 0.0, 0.0]) + np.array([0, 0, self.floor + self.card_half[2] + lift])
        tool_rot = rot @ self.home_rot
        return centre - tool_rot[:, 2] * self.params["card"]["grasp_offset"], tool_rot

    def card_state(self) -> tuple[float, bool]:
        """Path coordinate s (m) of the card centre and whether the card is seated."""
        d = self.cell.data
        origin, yaw = self.reader_pose()
        card_pos = d.xpos[self.card_body]
        card_rot = d.xmat[self.card_body].reshape(3, 3)
        local = rot_z(yaw).T @ (card_pos - origin)
        lowest = (card_pos + (CORNERS * self.card_half) @ card_rot.T)[:, 2].min()
        r = self.params["reader"]
        inside = abs(local[1]) < r["slot_width"] / 2 and abs(local[0]) <= r["slot_length"] / 2
        seated = bool(inside and lowest <= origin[2] + self.rim - self.params["scoring"]["seated_depth"])
        return float(local[0] + self.travel / 2), seated

    # --- episode -----------------------------------------------------------------------------
    def reset(self, loop: EpisodeLoop) -> None:
        self.base_yaw = np.deg2rad(self.params["reader"]["yaw"])
        m = loop.cell.model
        m.body_quat[self.reader_body] = [np.cos(self.base_yaw / 2), 0, 0, np.sin(self.base_yaw / 2)]
        loop.reset()
        self.home_rot = loop.cell.tcp_pose()[1]
        card = self.params["card"]
        place_in_grasp(loop, "card", card["size"][1], card["grasp_offset"], card["grip_force"])
        settle_to(loop, home_start(loop, self.params["start"]), self.home_rot)
        pert = self.params.get("perturbation")
        self.perturb_progress = pert["at_progress"] if pert else None
        if pert:
            sign = 1.0 if self.rng.random() < 0.5 else -1.0
            self.perturb_by = sign * np.deg2rad(pert["magnitude"])

    def before_frame(self, loop: EpisodeLoop) -> None:
        if self.perturb_progress is None:
            return
        t, pert = loop.cell.data.time, self.params["perturbation"]
        if not self.events and self.coverage.score >= self.perturb_progress and self.seated:   # mid-contact
            self.events.append(Event("angle", float(t), float(np.rad2deg(self.perturb_by))))
        if self.events:
            frac = min(1.0, (t - self.events[0].time) / pert["duration"])
            loop.cell.data.ctrl[self.yaw_act] = frac * self.perturb_by

    def after_frame(self, loop: EpisodeLoop) -> None:
        s, self.seated = self.card_state()
        self.coverage.update(s, self.seated)
        self._track_recovery(loop.cell.data.time)

    def _track_recovery(self, t: float) -> None:
        if not self.events or self.events[0].recovery_time is not None:
            return
        event, pert = self.events[0], self.params["perturbation"]
        if not self.seated or t < event.time + pert["duration"]:
            self._seated_since = None
            return
        self._seated_since = t if self._seated_since is None else self._seated_since
        if t - self._seated_since >= pert["stable_contact"]:
            event.recovery_time = float(self._seated_since - event.time)

    @property
    def score(self) -> float:
        return self.coverage.score
