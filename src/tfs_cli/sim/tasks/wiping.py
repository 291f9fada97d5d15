"""Vase Wiping (`wiping`) and its height perturbation (`wiping_p`).

The vase is a horizontal cylinder (axis along world x, pointing away from the robot) of radius
R on a platform that a stiff vertical servo holds (and, in `wiping_p`, moves). The marked path
is the arc of its top from −θ to +θ about the vertical, across the robot's reach (the tool tilts
about world x, which the arm's base joint serves well; tilting about y near the far end of
the arc drove the arm into its elbow singularity); its coordinate is the arc length
s = R (φ + θ), with φ the angle of the sponge's contact point from the top (positive toward −y). A bin of the path is wiped when the sponge
crosses it on the marked strip (the contact point within `path.width` / 2 of the path along the
vase's axis) with a sponge–vase normal force inside `scoring.force_band`. The strip sits
`path.offset` m along the axis from the vase's middle, drawn per episode, so where to wipe has
to be seen: the same stroke on a different vase misses the strip. The strip is painted one mark
per bin, and a bin's mark vanishes (takes the vase's colour) once it is wiped, so what is left to
wipe is seen too, as on a real dirty surface: after a perturbation the demonstrator sweeps back
over the bins it missed, and without the marks that choice would rest on state no observation
carries. Because the arc drops
R(1 − cos θ) (≈ 1.7 cm) from its top to its ends, a wipe at fixed height loses contact or
presses far out of the band: contact has to be regulated.
"""

from __future__ import annotations

import mujoco
import numpy as np

from tfs_cli.sim.loop import EpisodeLoop
from tfs_cli.sim.spatial import mat_to_quat
from tfs_cli.sim.tasks.base import Event, Task, home_start, place_in_grasp, settle_to
from tfs_cli.sim.tasks.coverage import PathCoverage

BOX, CYLINDER = mujoco.mjtGeom.mjGEOM_BOX, mujoco.mjtGeom.mjGEOM_CYLINDER
AXIS_X = [0.70710678, 0.0, 0.70710678, 0.0]            # turns a cylinder's z axis onto world x
VASE_RGBA = [0.72, 0.8, 0.9, 1.0]
DIRT_RGBA = [0.95, 0.75, 0.1, 1.0]                      # a bin's mark until it is wiped; then VASE_RGBA


def rot_x(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def arc_normal(phi: float) -> np.ndarray:
    """Outward normal of the vase at angle `phi` from its top; rot_x(phi) turns the tool's axis onto −normal."""
    return np.array([0.0, -np.sin(phi), np.cos(phi)])


class Wiping(Task):
    """Wipe the marked arc over the vase with a force-regulated sponge."""

    def add_objects(self, spec: mujoco.MjSpec) -> None:
        vase, tool = self.params["vase"], self.params["tool"]
        radius = vase["radius"]
        platform = spec.worldbody.add_body(name="vase", pos=[vase["x"], vase["y"], radius + 0.002], gravcomp=1.0)
        platform.add_joint(name="platform", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1], range=[-0.05, 0.05],
                           damping=50.0)
        platform.add_geom(name="vase", type=CYLINDER, size=[radius, vase["length"] / 2, 0], quat=AXIS_X,
                          mass=vase["mass"], rgba=VASE_RGBA, friction=[vase["friction"], 0.005, 0.0001])
        path = self.params["path"]
        half, along, bins = np.deg2rad(path["half_angle"]), np.array([path["offset"], 0.0, 0.0]), path["bins"]
        for i in range(bins):                   # one mark per path bin, centred on it
            phi = -half + (i + 0.5) * 2 * half / bins
            platform.add_geom(name=f"mark{i}", type=BOX, contype=0, conaffinity=0, group=0,
                              size=[path["width"] / 2, radius * half / bins, 0.0005], rgba=DIRT_RGBA,
                              pos=along + radius * arc_normal(phi), quat=mat_to_quat(rot_x(phi)), mass=0.0)
        actuator = spec.add_actuator(name="platform", target="platform", trntype=mujoco.mjtTrn.mjTRN_JOINT)
        actuator.set_to_position(kp=50000.0, kv=3000.0)
        body = spec.worldbody.add_body(name="tool", pos=[0, 0, 0.6])
        body.add_freejoint(name="tool")
        h, p = tool["handle"], tool["sponge"]
        body.add_geom(name="handle", type=BOX, size=h, mass=tool["mass"] * 0.7, rgba=[0.2, 0.5, 0.3, 1],
                      friction=[1.0, 0.01, 0.0001])
        body.add_geom(name="sponge", type=BOX, size=p, pos=[0, 0, h[2] + p[2]], mass=tool["mass"] * 0.3,
                      rgba=[0.95, 0.85, 0.3, 1], solref=tool["sponge_solref"], solimp=[0.95, 0.99, 0.002, 0.5, 2.0],
                      friction=[0.8, 0.005, 0.0001], priority=1)

    def bind(self, cell) -> None:
        super().bind(cell)
        m = cell.model
        self.vase_body, self.vase_geom, self.sponge = m.body("vase").id, m.geom("vase").id, m.geom("sponge").id
        self.platform_act = m.actuator("platform").id
        self._object_ids = np.array([m.body("vase").id, m.body("tool").id])
        radius, half = self.params["vase"]["radius"], np.deg2rad(self.params["path"]["half_angle"])
        self.radius, self.half_angle = radius, half
        self.strip_offset = np.array([self.params["path"]["offset"], 0.0, 0.0])
        self.coverage = PathCoverage(2 * radius * half, self.params["path"]["bins"])
        self.marks = np.array([m.geom(f"mark{i}").id for i in range(self.coverage.bins)])
        m.geom_rgba[self.marks] = DIRT_RGBA
        tool = self.params["tool"]
        self.tool_length = tool["grasp_offset"] + tool["handle"][2] + 2 * tool["sponge"][2]   # TCP → sponge face
        self.contact_force = 0.0
        self._band_since: float | None = None

    @classmethod
    def privileged_from(cls, poses: np.ndarray, params: dict) -> np.ndarray:
        """The vase's and the tool's poses, then the marked strip's middle on the vase's axis: the vase's pose
        moved `path.offset` along world x, which says where to wipe (the vase's pose alone does not)."""
        strip = poses[:, :1].copy()
        strip[..., 0] += params["path"]["offset"]
        return np.concatenate([poses, strip], axis=1)

    # --- geometry of the path ----------------------------------------------------------------
    def vase_centre(self) -> np.ndarray:
        return self.cell.data.xpos[self.vase_body].copy()

    def surface(self, phi: float, centre: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Point (3,) m on the marked strip's middle line and outward normal (3,) of the arc at
        angle `phi` (rad) from the top, for a vase centred at `centre` (default: where it is)."""
        centre = self.vase_centre() if centre is None else centre
        normal = arc_normal(phi)
        return centre + self.strip_offset + self.radius * normal, normal

    def tool_pose(self, phi: float, depth: float, centre: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """TCP target with the sponge normal to the arc at `phi`, pressed `depth` m into it."""
        point, normal = self.surface(phi, centre)
        return point + normal * (self.tool_length - depth), rot_x(phi) @ self.home_rot

    # --- episode -----------------------------------------------------------------------------
    def reset(self, loop: EpisodeLoop) -> None:
        loop.reset()
        self.home_rot = loop.cell.tcp_pose()[1]
        tool = self.params["tool"]
        place_in_grasp(loop, "tool", tool["handle"][1], tool["grasp_offset"], tool["grip_force"])
        settle_to(loop, home_start(loop, self.params["start"]), self.home_rot)
        self._schedule()

    def _schedule(self) -> None:
        self.perturb_progress: float | None = None
        pert = self.params.get("perturbation")
        if pert:
            self.perturb_progress = pert["at_progress"]
            sign = 1.0 if self.rng.random() < 0.5 else -1.0
            self.perturb_by = sign * pert["magnitude"]

    def before_frame(self, loop: EpisodeLoop) -> None:
        """The perturbation starts once the wipe has covered `at_progress` of the arc, so it
        always hits an established sponge–vase contact."""
        if self.perturb_progress is None:
            return
        t, pert = loop.cell.data.time, self.params["perturbation"]
        if not self.events and self.coverage.score >= self.perturb_progress and self.contact_force > 0:
            self.events.append(Event("height", float(t), float(self.perturb_by)))
        if self.events:
            frac = min(1.0, (t - self.events[0].time) / pert["duration"])
            loop.cell.data.ctrl[self.platform_act] = frac * self.perturb_by

    def after_frame(self, loop: EpisodeLoop) -> None:
        force, phi, along = self._sponge_contact()
        self.contact_force = force
        lo, hi = self.params["scoring"]["force_band"]
        on_path = abs(along) <= self.params["path"]["width"] / 2
        in_band = phi is not None and on_path and lo <= force <= hi
        s = None if phi is None else self.radius * (phi + self.half_angle)
        self.coverage.update(s, in_band)
        self.cell.model.geom_rgba[self.marks[self.coverage.covered]] = VASE_RGBA
        self._track_recovery(loop.cell.data.time, in_band)

    def _track_recovery(self, t: float, in_band: bool) -> None:
        if not self.events or self.events[0].recovery_time is not None:
            return
        event, pert = self.events[0], self.params["perturbation"]
        if not in_band or t < event.time + pert["duration"]:
            self._band_since = None
            return
        self._band_since = t if self._band_since is None else self._band_since
        if t - self._band_since >= pert["stable_contact"]:
            event.recovery_time = float(self._band_since - event.time)

    def _sponge_contact(self) -> tuple[float, float | None, float]:
        """Total sponge–vase normal force (N), the force-weighted contact angle φ (rad) and the
        contact point's distance (m) along the vase's axis from the marked strip's middle line."""
        m, d = self.cell.model, self.cell.data
        total, weighted, f6 = 0.0, np.zeros(3), np.zeros(6)
        for i in range(d.ncon):
            con = d.contact[i]
            if {int(con.geom1), int(con.geom2)} != {self.sponge, self.vase_geom}:
                continue
            mujoco.mj_contactForce(m, d, i, f6)
            total += f6[0]
            weighted += f6[0] * con.pos
        if total <= 1e-6:
            return 0.0, None, 0.0
        rel = weighted / total - self.vase_centre()
        return float(total), float(np.arctan2(-rel[1], rel[2])), float(rel[0] - self.strip_offset[0])

    @property
    def score(self) -> float:
        return self.coverage.score
