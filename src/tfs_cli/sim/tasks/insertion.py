"""Wire Insertion (`insertion`): a flexible wire's tip into a socket hole.

The wire is a 1-D flexcomp (vertices joined by elastic edges) whose first two vertices are
pinned inside a rigid ferrule the gripper holds; the rest bends under contact. The socket is a
block of four walls around a square hole with a floor, the rim chamfered (`socket.chamfer`). Success (score 1) when the
wire's last vertex is at least `insertion_depth` below the rim inside the hole. The flex
needs MuJoCo's `discrete` integrator, which this task sets (the cell behaves the same under
it: the probe passes unchanged).
"""

from __future__ import annotations

import mujoco
import numpy as np

from tfs_cli.sim.loop import EpisodeLoop
from tfs_cli.sim.tasks.base import Task, home_start, place_in_grasp, settle_to
from tfs_cli.sim.tasks.chamfer import square_hole

BOX = mujoco.mjtGeom.mjGEOM_BOX


class Insertion(Task):
    """Insert the held wire's tip into the socket hole to full depth."""

    def add_objects(self, spec: mujoco.MjSpec) -> None:
        sock, wire, ferrule = self.params["socket"], self.params["wire"], self.params["ferrule"]
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_DISCRETE
        block = spec.worldbody.add_body(name="socket", pos=[sock["x"], sock["y"], 0.0])
        half, hole, height, depth = sock["half_size"], sock["hole"], sock["height"], sock["depth"]
        friction = [sock["friction"], 0.005, 0.0001]
        colour = [0.35, 0.4, 0.5, 1]
        # stiff contacts: the wire's vertex bodies weigh half a gram, and MuJoCo's soft contacts
        # scale with the effective mass, so default settings let the tip sink into the block
        hard = {"solref": [0.0034, 1.0], "solimp": [0.99, 0.999, 0.0005, 0.5, 2.0]}
        block.add_geom(name="socket_base", type=BOX, size=[half, half, (height - depth) / 2],
                       pos=[0, 0, (height - depth) / 2], friction=friction, rgba=colour, **hard)
        square_hole(block, "socket", half, hole, height, depth, sock["chamfer"], friction=friction, rgba=colour, **hard)
        # no self-collision: a 4 cm wire cannot loop onto itself, and the stiff contacts MuJoCo finds
        # between the neighbouring elements of a bent wire made the solver diverge (mjWARN_BADQACC)
        length = (wire["vertices"] - 1) * wire["spacing"]
        first = ferrule["size"][2] - wire["spacing"]          # vertex 0 inside the ferrule, vertex 1 at its face
        child = mujoco.MjSpec.from_string(f"""
<mujoco><compiler angle="radian"/><worldbody>
  <body name="ferrule" pos="0 0 0.6"><freejoint/>
    <geom name="ferrule" type="box" size="{' '.join(map(str, ferrule['size']))}" mass="{ferrule['mass']}"
          contype="2" conaffinity="2" friction="1 0.01 0.0001" rgba="0.75 0.6 0.2 1"/>
    <flexcomp name="wire" type="grid" count="{wire['vertices']} 1 1" dim="1" radius="{wire['radius']}"
              spacing="{wire['spacing']} {wire['spacing']} {wire['spacing']}" mass="{wire['mass']}"
              pos="0 0 {first + length / 2}" euler="0 -1.5707963267948966 0" rgba="0.8 0.2 0.15 1">
      <elasticity young="{wire['young']}" poisson="{wire['poisson']}" damping="{wire['damping']}"/>
      <edge equality="true" solref="0.0034 1"/>
      <contact selfcollide="none" condim="3" friction="{sock["friction"]} 0.005 0.0001" solref="0.0034 1"
               solimp="0.99 0.999 0.0005"/>
      <pin id="0 1"/>
    </flexcomp>
  </body></worldbody></mujoco>""")
        spec.attach(child, prefix="wire/", frame=spec.worldbody.add_frame())
        self.tip_below_tcp = ferrule["grasp_offset"] + first + length      # along the tool axis

    def bind(self, cell) -> None:
        super().bind(cell)
        m = cell.model
        self.socket_body = m.body("socket").id
        self._object_ids = np.array([self.socket_body, m.body("wire/ferrule").id])
        self.flex = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_FLEX, "wire/wire")
        self.tip_vertex = int(m.flex_vertadr[self.flex] + m.flex_vertnum[self.flex] - 1)
        self.inserted = False

    def rim(self) -> np.ndarray:
        """The hole's centre at the socket's top face (3,) m."""
        return self.cell.data.xpos[self.socket_body] + np.array([0.0, 0.0, self.params["socket"]["height"]])

    def tip(self) -> np.ndarray:
        return self.cell.data.flexvert_xpos[self.tip_vertex].copy()

    def tool_pose(self, xy: np.ndarray, tip_height: float) -> tuple[np.ndarray, np.ndarray]:
        """TCP target that puts the (straight) wire's tip at `xy` (m, world), `tip_height` above the rim."""
        rim = self.rim()
        tip = np.array([xy[0], xy[1], rim[2] + tip_height])
        return tip - self.home_rot[:, 2] * self.tip_below_tcp, self.home_rot

    def reset(self, loop: EpisodeLoop) -> None:
        loop.reset()
        self.home_rot = loop.cell.tcp_pose()[1]
        ferrule = self.params["ferrule"]
        place_in_grasp(loop, "wire/ferrule", ferrule["size"][1], ferrule["grasp_offset"], ferrule["grip_force"])
        settle_to(loop, home_start(loop, self.params["start"]), self.home_rot)

    def after_frame(self, loop: EpisodeLoop) -> None:
        sock = self.params["socket"]
        rel = self.tip() - self.rim()
        inside = max(abs(rel[0]), abs(rel[1])) < sock["hole"]
        self.inserted |= bool(inside and -rel[2] >= sock["insertion_depth"])

    @property
    def score(self) -> float:
        return float(self.inserted)
