"""Contact primitives (`primitives`): press, twist or slide a held object on a surface patch.

These are the "diverse pressing/twisting/sliding interactions" the paper pretrains its tactile
world model on. One primitive is drawn per episode (its name is the `primitive` attribute),
with random object shape and size, grip force, patch friction and contact stiffness, and
primitive parameters. The score is the fraction of the primitive's motion spent in contact.
"""

from __future__ import annotations

import mujoco
import numpy as np

from tfs_cli.sim.loop import EpisodeLoop
from tfs_cli.sim.tasks.base import Task, place_in_grasp, settle_to

SHAPES = {"box": mujoco.mjtGeom.mjGEOM_BOX, "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER}


class Primitives(Task):
    """Hold an object and press, twist or slide it on a surface patch."""

    def __post_init__(self) -> None:
        super().__post_init__()
        names = self.params["primitives"]
        self.primitive = names[int(self.rng.integers(len(names)))]

    def add_objects(self, spec: mujoco.MjSpec) -> None:
        obj, surf = self.params["object"], self.params["surface"]
        patch = spec.worldbody.add_body(name="patch", pos=[surf["x"], surf["y"], 0.0])
        patch.add_geom(name="patch", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.08, 0.08, 0.002], pos=[0, 0, 0.002],
                       friction=[surf["friction"], 0.01, 0.0001], solref=[surf["timeconst"], 1.0], priority=2,
                       rgba=[0.45, 0.5, 0.4 + 0.5 * surf["friction"], 1])
        body = spec.worldbody.add_body(name="object", pos=[0, 0, 0.6])
        body.add_freejoint(name="object")
        w, h = obj["half_width"], obj["half_height"]
        size = [obj["half_length"], w, h] if obj["shape"] == "box" else [w, h, 0]
        body.add_geom(name="object", type=SHAPES[obj["shape"]], size=size, mass=obj["mass"],
                      rgba=[0.8, 0.45, 0.3, 1], friction=[1.0, 0.01, 0.0001])

    def bind(self, cell) -> None:
        super().bind(cell)
        m = cell.model
        self.object_geom, self.patch_geom = m.geom("object").id, m.geom("patch").id
        self._object_ids = np.array([m.body("patch").id, m.body("object").id])
        self.bottom_below_tcp = self.params["object"]["grasp_offset"] + self.params["object"]["half_height"]
        self.moving_frames = 0
        self.contact_frames = 0
        self.active = False          # the expert sets this while the primitive's motion runs

    def patch_top(self) -> np.ndarray:
        """The patch's top centre (3,) m."""
        return self.cell.data.geom_xpos[self.patch_geom] + np.array([0.0, 0.0, 0.002])

    def pose(self, offset: np.ndarray, yaw: float, depth: float, top: np.ndarray | None = None,
             ) -> tuple[np.ndarray, np.ndarray]:
        """TCP target with the object's bottom at the patch top + `offset` (m, in the table plane),
        pressed `depth` m into it, turned `yaw` rad about the vertical."""
        top = self.patch_top() if top is None else top
        c, s = np.cos(yaw), np.sin(yaw)
        rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ self.home_rot
        bottom = top + np.array([offset[0], offset[1], -depth])
        return bottom - rot[:, 2] * self.bottom_below_tcp, rot

    def reset(self, loop: EpisodeLoop) -> None:
        loop.reset()
        self.home_rot = loop.cell.tcp_pose()[1]
        obj = self.params["object"]
        place_in_grasp(loop, "object", obj["half_width"], obj["grasp_offset"], obj["grip_force"])
        start = self.params["start"]
        pos, rot = self.pose(np.zeros(2), 0.0, -0.03)
        settle_to(loop, pos + np.array([start["dx"], start["dy"], start["dz"]]), rot)

    def normal_force(self) -> float:
        """Object–patch normal force (N), privileged."""
        m, d = self.cell.model, self.cell.data
        total, f6 = 0.0, np.zeros(6)
        for i in range(d.ncon):
            con = d.contact[i]
            if {int(con.geom1), int(con.geom2)} == {self.object_geom, self.patch_geom}:
                mujoco.mj_contactForce(m, d, i, f6)
                total += f6[0]
        return total

    def after_frame(self, loop: EpisodeLoop) -> None:
        if self.active:
            self.moving_frames += 1
            self.contact_frames += self.normal_force() > self.params["scoring"]["contact_force"]

    @property
    def score(self) -> float:
        return self.contact_frames / self.moving_frames if self.moving_frames else 0.0

    def extra_attrs(self) -> dict:
        return {"primitive": self.primitive}
