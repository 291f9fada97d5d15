"""Tube Adjustment & Insertion (`adjustment`) and its pose perturbation (`adjustment_p`).

The tube (square, 16 mm across: a round one makes a line contact with the flat pads, which
the soft pad contact lets a 40 N grip squeeze through) starts in the grasp tilted in the pads' plane and off-centre across the
pads. Stage 1 (50%): it is upright in the hand — its axis within `upright_tolerance` of the
tool axis — for `upright_hold` seconds while held. Stage 2 (100%): its lower end is at least
`insertion_depth` below the rim inside the rack's square hole, whose rim is chamfered. A low
fixture wall stands on the table to push the tube against; it sits on servoed planar joints so
that `adjustment_p` can push it to a new pose (translation and yaw) while the tube is pressed
against it, which breaks the very contact being adjusted. The rack stands at a random yaw.
"""

from __future__ import annotations

import mujoco
import numpy as np

from tfs_cli.sim.loop import EpisodeLoop
from tfs_cli.sim.spatial import mat_to_quat
from tfs_cli.sim.tasks.base import Event, TwoStageTask, home_start, place_in_grasp, settle_to
from tfs_cli.sim.tasks.chamfer import square_hole

BOX = mujoco.mjtGeom.mjGEOM_BOX


def rot_y(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class Adjustment(TwoStageTask):
    """Make the tilted tube upright in the hand against the fixture, then insert it in the rack."""

    def __post_init__(self) -> None:
        super().__post_init__()
        self.tilt_sign = 1.0 if self.rng.random() < 0.5 else -1.0

    def add_objects(self, spec: mujoco.MjSpec) -> None:
        tube, fix, rack = self.params["tube"], self.params["fixture"], self.params["rack"]
        fixture = spec.worldbody.add_body(name="fixture", pos=[fix["x"], fix["y"], 0.0])
        for name, axis, kind in (("fixture_x", [1, 0, 0], mujoco.mjtJoint.mjJNT_SLIDE),
                                 ("fixture_y", [0, 1, 0], mujoco.mjtJoint.mjJNT_SLIDE),
                                 ("fixture_yaw", [0, 0, 1], mujoco.mjtJoint.mjJNT_HINGE)):
            fixture.add_joint(name=name, type=kind, axis=axis, damping=50.0)
            act = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
            act.set_to_position(kp=20000.0 if kind == mujoco.mjtJoint.mjJNT_SLIDE else 200.0,
                                kv=1500.0 if kind == mujoco.mjtJoint.mjJNT_SLIDE else 15.0)
        fixture.add_geom(name="fixture", type=BOX, size=fix["size"], pos=[0, 0, fix["size"][2] + 0.001], mass=2.0,
                         rgba=[0.5, 0.45, 0.4, 1], friction=[fix["friction"], 0.005, 0.0001])
        yaw = np.deg2rad(rack["yaw"])
        body = spec.worldbody.add_body(name="rack", pos=[rack["x"], rack["y"], 0.0],
                                       quat=[np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])
        half, hole, height, depth = rack["half_size"], rack["hole"], rack["height"], rack["depth"]
        friction, colour = [rack["friction"], 0.005, 0.0001], [0.3, 0.5, 0.45, 1]
        body.add_geom(name="rack_base", type=BOX, size=[half, half, (height - depth) / 2], mass=2.0,
                      pos=[0, 0, (height - depth) / 2 + 0.001], friction=friction, rgba=colour)
        square_hole(body, "rack", half, hole, height + 0.001, depth, rack["chamfer"], friction=friction, rgba=colour,
                    mass=0.5)
        tube_body = spec.worldbody.add_body(name="tube", pos=[0, 0, 0.6])
        tube_body.add_freejoint(name="tube")
        tilt = self.tilt_sign * np.deg2rad(tube["tilt"])
        tube_body.add_geom(name="tube", type=BOX, size=[tube["radius"], tube["radius"], tube["half_length"]],
                           pos=[tube["offset"], 0, 0], quat=mat_to_quat(rot_y(tilt)), mass=tube["mass"],
                           rgba=[0.7, 0.85, 0.95, 1], friction=[1.0, 0.01, 0.0001])

    def bind(self, cell) -> None:
        super().bind(cell)
        m = cell.model
        self.tube_geom, self.rack_body = m.geom("tube").id, m.body("rack").id
        self.fixture_body = m.body("fixture").id
        self._object_ids = np.array([self.rack_body, m.body("tube").id, self.fixture_body])
        self.fixture_act = np.array([m.actuator(n).id for n in ("fixture_x", "fixture_y", "fixture_yaw")])
        self.stage_reached = 0
        self._upright_since: float | None = None
        self.fixture_geom = m.geom("fixture").id
        self.pushing_since: float | None = None        # when the tube first touched the fixture

    # --- geometry ----------------------------------------------------------------------------
    def tube_axis(self) -> np.ndarray:
        """Unit axis (3,) of the tube pointing down the tool (toward its lower end)."""
        axis = self.cell.data.geom_xmat[self.tube_geom].reshape(3, 3)[:, 2]
        return axis if axis @ self.cell.tcp_pose()[1][:, 2] >= 0 else -axis

    def tilt(self) -> float:
        """Signed tilt (rad) of the tube from the tool axis, in the pads' plane (about the pads' normal)."""
        rot = self.cell.tcp_pose()[1]
        axis = self.tube_axis()
        return float(np.arctan2(axis @ rot[:, 0], axis @ rot[:, 2]))

    def tube_end(self) -> np.ndarray:
        """Centre (3,) of the tube's lower end face."""
        return self.cell.data.geom_xpos[self.tube_geom] + self.tube_axis() * self.params["tube"]["half_length"]

    def rack_pose(self) -> tuple[np.ndarray, float]:
        """Rim centre (3,) m of the rack's hole and the rack's yaw (rad)."""
        d = self.cell.data
        rot = d.xmat[self.rack_body].reshape(3, 3)
        rim = d.xpos[self.rack_body] + np.array([0.0, 0.0, self.params["rack"]["height"] + 0.001])
        return rim, float(np.arctan2(rot[1, 0], rot[0, 0]))

    def fixture_pose(self) -> tuple[np.ndarray, float]:
        """The fixture's base centre (3,) m on the table and its yaw (rad)."""
        d = self.cell.data
        rot = d.xmat[self.fixture_body].reshape(3, 3)
        return d.xpos[self.fixture_body].copy(), float(np.arctan2(rot[1, 0], rot[0, 0]))

    def tcp_for_end(self, end_target: np.ndarray, yaw: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """TCP target that moves the tube's lower end to `end_target` with the tool turned `yaw`
        rad about the vertical from its home orientation, keeping the current grasp."""
        tcp, rot = self.cell.tcp_pose()
        target_rot = rot_z(yaw) @ self.home_rot
        offset = target_rot @ (rot.T @ (tcp - self.tube_end()))     # the grasp turns with the tool
        return end_target + offset, target_rot

    # --- episode -----------------------------------------------------------------------------
    def reset(self, loop: EpisodeLoop) -> None:
        loop.reset()
        self.home_rot = loop.cell.tcp_pose()[1]
        tube = self.params["tube"]
        place_in_grasp(loop, "tube", tube["radius"], tube["grasp_offset"], tube["grip_force"])
        settle_to(loop, home_start(loop, self.params["start"]), self.home_rot)
        pert = self.params.get("perturbation")
        self.pert = None
        if pert:
            angle = self.rng.uniform(0, 2 * np.pi)
            sign = 1.0 if self.rng.random() < 0.5 else -1.0
            self.pert = {"delay": pert["delay"], "duration": pert["duration"],
                         "target": np.array([pert["translation"] * np.cos(angle), pert["translation"] * np.sin(angle),
                                             sign * np.deg2rad(pert["rotation"])])}

    def tube_on_fixture(self) -> bool:
        """Whether the tube touches the fixture (privileged contact state)."""
        d, pair = self.cell.data, {self.tube_geom, self.fixture_geom}
        return any({int(d.contact[i].geom1), int(d.contact[i].geom2)} == pair for i in range(d.ncon))

    def before_frame(self, loop: EpisodeLoop) -> None:
        """The perturbation moves the fixture `delay` s after the tube first touches it, whoever
        pushes (the expert or a policy): it always disrupts the adjustment's contact."""
        if self.pert is None:
            return
        t = loop.cell.data.time
        if self.pushing_since is None:
            if self.stage_reached == 0 and self.tube_on_fixture():
                self.pushing_since = float(t)
            return
        if not self.events and t >= self.pushing_since + self.pert["delay"]:
            self.events.append(Event("pose", float(t), float(np.linalg.norm(self.pert["target"][:2])),
                                     extra={"rotation_deg": float(np.rad2deg(self.pert["target"][2]))}))
        if self.events:
            frac = min(1.0, (t - self.events[0].time) / self.pert["duration"])
            loop.cell.data.ctrl[self.fixture_act] = frac * self.pert["target"]

    def after_frame(self, loop: EpisodeLoop) -> None:
        t = loop.cell.data.time
        scoring = self.params["scoring"]
        held = np.linalg.norm(self.cell.data.geom_xpos[self.tube_geom] - self.cell.tcp_pose()[0]) < 0.04
        upright = held and abs(self.tilt()) <= np.deg2rad(scoring["upright_tolerance"])
        if self.stage_reached == 0:
            self._upright_since = (t if self._upright_since is None else self._upright_since) if upright else None
            if self._upright_since is not None and t - self._upright_since >= scoring["upright_hold"]:
                self.stage_reached = 1
                if self.events and self.events[0].recovery_time is None:     # the adjustment is redone
                    self.events[0].recovery_time = float(self._upright_since - self.events[0].time)
        elif self.stage_reached == 1 and self.inserted():
            self.stage_reached = 2

    def inserted(self) -> bool:
        """The tube's lower end is deep enough inside the rack's hole."""
        rack = self.params["rack"]
        rim, yaw = self.rack_pose()
        rel = rot_z(yaw).T @ (self.tube_end() - rim)
        return bool(max(abs(rel[0]), abs(rel[1])) < rack["hole"] and -rel[2] >= rack["insertion_depth"])

    def tool_yaw(self) -> float:
        """The tool's current turn (rad) about the vertical from its home orientation."""
        rot = self.cell.tcp_pose()[1] @ self.home_rot.T
        return float(np.arctan2(rot[1, 0], rot[0, 0]))

