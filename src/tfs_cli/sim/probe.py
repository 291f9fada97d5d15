"""Sensor and controller probe: controlled experiments that check the cell's physics.

The rig adds three objects to the cell:
  post   a 16 x 20 mm box column on a motorised x-stage, centred between the open fingers at
         the home pose: squeezed at five force levels, slid ±x under the pads, twisted;
  anvil  a fixed block the closed fingertips press on with a commanded force;
  puck   a free block that is grasped and set down on the table (force leads touch).
Every experiment returns plain numbers (for the JSON and the tests) and the frames it
recorded (for the figure).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from tfs_cli.sim.cell import Cell
from tfs_cli.sim.controller import interpolate_rotation, rotation_error
from tfs_cli.sim.loop import EpisodeLoop, Frame
from tfs_cli.sim.sensors.camera import Camera

POST_POS = (0.40, 0.0, 0.24)          # m; spans z 0.13-0.35 around the home TCP (0.40, 0, 0.33)
POST_HALF = (0.008, 0.010, 0.11)
ANVIL_POS = (0.30, -0.22, 0.05)
ANVIL_HALF = (0.04, 0.04, 0.05)
PUCK_POS = (0.52, 0.20, 0.02)
PUCK_HALF = (0.015, 0.010, 0.02)
FINGERTIP_BELOW_TCP = 0.02             # m, finger tips below the TCP along the tool axis
SAFE_Z = 0.45                          # m, TCP height that clears every probe object


def add_probe_objects(spec: mujoco.MjSpec) -> None:
    """Add the post (on an x-stage), the anvil and the free puck to a cell spec."""
    box = mujoco.mjtGeom.mjGEOM_BOX
    post = spec.worldbody.add_body(name="post", pos=list(POST_POS))
    post.add_geom(name="post", type=box, size=list(POST_HALF), rgba=[0.85, 0.35, 0.3, 1], mass=0.2)
    post.add_joint(name="stage", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[1, 0, 0], damping=200, range=[-0.02, 0.02])
    stage = spec.add_actuator(name="stage", target="stage", trntype=mujoco.mjtTrn.mjTRN_JOINT)
    stage.set_to_position(kp=5000, kv=400)
    spec.worldbody.add_geom(name="anvil", type=box, pos=list(ANVIL_POS), size=list(ANVIL_HALF),
                            rgba=[0.4, 0.45, 0.55, 1])
    puck = spec.worldbody.add_body(name="puck", pos=list(PUCK_POS))
    puck.add_freejoint(name="puck")
    puck.add_geom(name="puck", type=box, size=list(PUCK_HALF), rgba=[0.3, 0.7, 0.4, 1], mass=0.05,
                  friction=[1.0, 0.01, 0.0001])


@dataclass
class Rig:
    """A probe cell, its loop, and everything recorded so far (frames with phase labels)."""

    loop: EpisodeLoop
    frames: list[Frame] = field(default_factory=list)
    phases: list[str] = field(default_factory=list)

    @classmethod
    def build(cls, sim_cfg: dict, seed: int = 0, wrist_camera: bool = False) -> Rig:
        """The probe cell; with `wrist_camera` every frame also renders the wrist RGB image."""
        cell = Cell.build(sim_cfg, add_probe_objects)
        camera = Camera(cell, sim_cfg["camera"]["width"], sim_cfg["camera"]["height"]) if wrist_camera else None
        loop = EpisodeLoop(cell, sim_cfg, seed=seed, camera=camera)
        loop.reset()
        return cls(loop)

    @property
    def cell(self) -> Cell:
        return self.loop.cell

    def __post_init__(self) -> None:
        self.home_pos, self.home_rot = self.cell.tcp_pose()

    @property
    def home_pose(self) -> tuple[np.ndarray, np.ndarray]:
        return self.home_pos.copy(), self.home_rot.copy()

    def hold(self, frames: int, pos: np.ndarray, rot: np.ndarray, width: float | None, phase: str) -> list[Frame]:
        out = []
        for _ in range(frames):
            self.loop.observe()
            out.append(self.loop.advance(pos, rot, width))
        self.frames += out
        self.phases += [phase] * frames
        return out

    def move(self, pos: np.ndarray, rot: np.ndarray, width: float | None, phase: str,
             speed: float = 0.15, settle: int = 10) -> None:
        """Straight-line TCP motion at `speed` m/s (geodesic rotation), then `settle` frames."""
        start_pos, start_rot = self.loop.controller.target_pos, self.loop.controller.target_rot
        dist = float(np.linalg.norm(pos - start_pos))
        angle = float(np.linalg.norm(rotation_error(start_rot, rot)))
        frames = max(1, int(np.ceil(max(dist / speed, angle / 1.0) * 30)))
        fractions = np.arange(1, frames + 1) / frames
        rots = interpolate_rotation(start_rot, rot, fractions)
        for f, r in zip(fractions, rots, strict=False):
            self.hold(1, start_pos + f * (pos - start_pos), r, width, phase)
        self.hold(settle, pos, rot, width, phase)

    def travel(self, xy: tuple[float, float], z: float, width: float | None, phase: str) -> None:
        """Lift to SAFE_Z, move over `xy`, descend to `z`, keeping the home orientation."""
        pos, rot = self.loop.controller.target_pos, self.home_rot
        self.move(np.array([pos[0], pos[1], SAFE_Z]), rot, None, phase, settle=3)
        self.move(np.array([xy[0], xy[1], SAFE_Z]), rot, width, phase, settle=3)
        self.move(np.array([xy[0], xy[1], z]), rot, width, phase, speed=0.1)

    def set_grip_force(self, newtons: float) -> None:
        self.cell.model.actuator_forcerange[self.cell.gripper_act] = [-newtons, newtons]

    def ramp_stage(self, x: float, frames: int, phase: str) -> list[Frame]:
        """Drive the post's x-stage linearly to `x` m over `frames` frames, holding the TCP target."""
        ctrl = self.cell.data.ctrl
        stage = self.cell.model.actuator("stage").id
        start = float(ctrl[stage])
        pos, rot = self.loop.controller.target_pos.copy(), self.loop.controller.target_rot.copy()
        out = []
        for f in np.arange(1, frames + 1) / frames:
            ctrl[stage] = start + f * (x - start)
            out += self.hold(1, pos, rot, None, phase)
        return out


def _contact_normal_force(cell: Cell, body_a: set[int], geom_b: int) -> np.ndarray:
    """Total world-frame force (3,) N that geom_b applies to the bodies in body_a."""
    m, d = cell.model, cell.data
    total, f6 = np.zeros(3), np.zeros(6)
    for i in range(d.ncon):
        con = d.contact[i]
        g1, g2 = int(con.geom1), int(con.geom2)
        if geom_b not in (g1, g2) or int(m.geom_bodyid[g1 if g2 == geom_b else g2]) not in body_a:
            continue
        mujoco.mj_contactForce(m, d, i, f6)
        force = con.frame.reshape(3, 3).T @ f6[:3]           # on geom2
        total += force if g1 == geom_b else -force
    return total


def free_space(rig: Rig, frames: int = 30) -> dict:
    """Hold still with the gripper open: wrench and tactile must read only noise."""
    pos, rot = rig.home_pose
    recorded = rig.hold(frames, pos, rot, 0.085, "free")
    wrench = np.concatenate([f.wrench for f in recorded[5:]])
    tactile = np.stack([f.tactile for f in recorded[5:]])
    return {
        "force_norm_max_n": float(np.linalg.norm(wrench[:, :3], axis=1).max()),
        "torque_norm_max_nm": float(np.linalg.norm(wrench[:, 3:], axis=1).max()),
        "tactile_abs_max_mm": float(np.abs(tactile).max()),
        "tactile_noise_std_mm": float(tactile.std()),
        "tactile_noise_free_max_mm": float(np.abs(rig.loop.tactile.instantaneous()).max()),
    }


def squeeze_levels(rig: Rig, forces: tuple[float, ...] = (2.0, 5.0, 10.0, 15.0, 20.0)) -> dict:
    """Close on the centred post at increasing grip forces; normal fields must rise and mirror."""
    pos, rot = rig.home_pose
    sums, fields = [], []
    for force in forces:
        rig.set_grip_force(force)
        recorded = rig.hold(20, pos, rot, 0.0, f"squeeze {force:g} N")
        field = np.mean([f.tactile for f in recorded[-5:]], axis=0)
        fields.append(field)
        sums.append([float(field[0, ..., 2].sum()), float(field[1, ..., 2].sum())])
    last = fields[-1]
    # the same sensor on the opposite finger sees the mirror image across its columns
    mirror_corr = float(np.corrcoef(last[0, ..., 2].ravel(), last[1, :, ::-1, 2].ravel())[0, 1])
    left, right = last[0, ..., 2].sum(), last[1, ..., 2].sum()
    return {
        "forces_n": list(forces),
        "dz_sum_mm": sums,
        "monotonic": bool(all(np.all(np.diff(np.array(sums)[:, f]) > 0) for f in range(2))),
        "mirror_corr": mirror_corr,
        "mirror_rel_diff": float(abs(left - right) / max(left, right)),
        "fields": fields,
    }


def _contact_mask(field: np.ndarray, threshold: float = 0.05) -> np.ndarray:
    return field[..., 2] > threshold


def slide(rig: Rig, offset: float = 0.004) -> dict:
    """With a 10 N grip, move the post ±x under the pads; mean shear must follow the direction."""
    pos, rot = rig.home_pose
    rig.set_grip_force(10.0)
    gripped = rig.hold(15, pos, rot, 0.0, "grip 10 N")[-1].tactile
    out: dict = {"offset_m": offset}
    for sign, label in ((1.0, "+x"), (-1.0, "-x")):
        rig.ramp_stage(sign * offset, 10, f"slide {label}")
        field = rig.hold(15, pos, rot, 0.0, f"slide {label}")[-1].tactile
        along = []
        for finger in range(2):
            x_world_in_pad = rig.loop.tactile.pad_rotation(finger).T @ np.array([1.0, 0.0, 0.0])
            mask = _contact_mask(field[finger])
            along.append(float((field[finger][mask][:, :2] @ x_world_in_pad[:2]).mean()))
        out[label] = {"mean_shear_along_world_x_mm": along, "field": field, "delta": field - gripped}
    rig.ramp_stage(0.0, 10, "recentre")
    rig.hold(15, pos, rot, 0.0, "recentre")
    return out


def twist(rig: Rig, degrees: float = 4.0) -> dict:
    """Rotate the grasp about the pad normal; the change of the shear field must circulate."""
    pos, rot = rig.home_pose
    before = rig.hold(5, pos, rot, 0.0, "grip 10 N")[-1].tactile
    angle = np.deg2rad(degrees)
    about_y = np.array([[np.cos(angle), 0, np.sin(angle)], [0, 1, 0], [-np.sin(angle), 0, np.cos(angle)]])
    rig.move(pos, about_y @ rot, 0.0, "twist", settle=15)
    after = rig.frames[-1].tactile
    circulation = []
    for finger in range(2):
        mask = _contact_mask(after[finger]).ravel()
        xy = rig.loop.tactile.taxel_xy[finger][mask]
        r = xy - xy.mean(0)
        du = (after[finger] - before[finger]).reshape(-1, 3)[mask, :2]
        cross_z = r[:, 0] * du[:, 1] - r[:, 1] * du[:, 0]
        circulation.append(float(cross_z.sum() / (np.linalg.norm(r, axis=1) * np.linalg.norm(du, axis=1)).sum()))
    rig.move(pos, rot, 0.0, "untwist")
    return {"degrees": degrees, "circulation": circulation, "field": after, "delta": after - before}


def fingertip_press(rig: Rig, command_n: float = 10.0) -> dict:
    """Press the closed fingertips on the fixed anvil with a commanded force (impedance offset)."""
    rot = rig.home_rot
    surface = ANVIL_POS[2] + ANVIL_HALF[2] + FINGERTIP_BELOW_TCP
    rig.travel(ANVIL_POS[:2], surface + 0.005, 0.0, "to anvil")
    stiffness = rig.loop.cfg["controller"]["stiffness_pos"]
    target = np.array([ANVIL_POS[0], ANVIL_POS[1], surface - command_n / stiffness])
    rig.move(target, rot, 0.0, "press", speed=0.02, settle=30)
    cell = rig.cell
    contact = _contact_normal_force(cell, set(rig.loop.ft.subtree.tolist()), cell.model.geom("anvil").id)
    tool_axis = cell.data.site_xmat[cell.ft_site].reshape(3, 3)[:, 2]
    wrench = rig.frames[-1].wrench
    measured = -float(wrench[-1, 2])        # F/T z points down the tool; the anvil pushes up
    reported = float(contact @ -tool_axis)
    return {"commanded_n": command_n, "ft_normal_n": measured, "mujoco_contact_n": reported,
            "rel_error": abs(measured - reported) / max(reported, 1e-9)}


def touch_down(rig: Rig) -> dict:
    """Grasp the puck, lift it, set it down on the table: the wrench must lead the tactile change."""
    rot = rig.home_rot
    rig.set_grip_force(15.0)
    grasp_z = PUCK_POS[2] + PUCK_HALF[2] - 0.01
    rig.travel(PUCK_POS[:2], grasp_z, 0.085, "to puck")
    grasp = np.array([PUCK_POS[0], PUCK_POS[1], grasp_z])
    rig.hold(20, grasp, rot, 0.0, "grasp")
    rig.move(grasp + [0.0, 0.0, 0.03], rot, 0.0, "lift", speed=0.05, settle=20)
    start = len(rig.frames)
    rig.move(grasp - [0.0, 0.0, 0.008], rot, 0.0, "set down", speed=0.1, settle=30)
    frames = rig.frames[start:]
    wrench_t = np.concatenate([f.wrench_time for f in frames])
    force = np.linalg.norm(np.concatenate([f.wrench for f in frames])[:, :3], axis=1)
    baseline = frames[0].tactile
    change = np.array([np.linalg.norm(f.tactile - baseline) for f in frames])
    frame_t = np.array([f.time for f in frames])
    first_force = float(wrench_t[np.argmax(force > 1.0)]) if (force > 1.0).any() else float("nan")
    half = float(frame_t[np.argmax(change >= 0.5 * change[-1])])
    rig.hold(10, grasp - [0.0, 0.0, 0.008], rot, 0.085, "release")
    frame_hz = rig.loop.cfg["rates"]["frame_hz"]
    return {"first_wrench_above_1n_s": first_force, "tactile_half_change_s": half,
            "lead_s": half - first_force, "lead_frames": round((half - first_force) * frame_hz, 6)}


def controller_step(rig: Rig, step_m: float = 0.10, step_deg: float = 10.0) -> dict:
    """Above the objects, a 10 cm step in x with a 10° step about z: errors after 1.0 s."""
    start = np.array([0.35, 0.0, SAFE_Z])
    rig.travel(start[:2], SAFE_Z, 0.085, "to step start")
    angle = np.deg2rad(step_deg)
    about_z = np.array([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]])
    target_pos, target_rot = start + np.array([step_m, 0.0, 0.0]), about_z @ rig.home_rot
    rig.hold(30, target_pos, target_rot, 0.085, "step")
    tcp_pos, tcp_rot = rig.cell.tcp_pose()
    result = {"step_m": step_m, "step_deg": step_deg,
              "pos_error_mm_at_1s": float(1000 * np.linalg.norm(tcp_pos - target_pos)),
              "rot_error_deg_at_1s": float(np.rad2deg(np.linalg.norm(rotation_error(tcp_rot, target_rot))))}
    rig.move(start, rig.home_rot, 0.085, "step back")
    return result


def run_probe(sim_cfg: dict, seed: int = 0, wrist_camera: bool = False) -> tuple[dict, Rig]:
    """Every experiment in a safe order; returns the measured figures and the rig (for the figure)."""
    rig = Rig.build(sim_cfg, seed, wrist_camera)
    return run_probe_on(rig), rig


def run_probe_on(rig: Rig) -> dict:
    """Every experiment, in a safe order, on an existing rig."""
    results = {"free_space": free_space(rig), "squeeze": squeeze_levels(rig), "slide": slide(rig),
               "twist": twist(rig)}
    rig.hold(10, *rig.home_pose, 0.085, "release")
    results["controller_step"] = controller_step(rig)
    results["fingertip_press"] = fingertip_press(rig)
    results["touch_down"] = touch_down(rig)
    return results


@dataclass
class Check:
    """One acceptance criterion of the probe."""

    name: str
    value: str
    criterion: str
    passed: bool


def checks(results: dict) -> list[Check]:
    """The probe's acceptance criteria, evaluated on `run_probe` results."""
    free, squeeze, slide_r = results["free_space"], results["squeeze"], results["slide"]
    press, touch, step = results["fingertip_press"], results["touch_down"], results["controller_step"]
    plus, minus = slide_r["+x"]["mean_shear_along_world_x_mm"], slide_r["-x"]["mean_shear_along_world_x_mm"]
    circ = results["twist"]["circulation"]
    return [
        Check("F/T free-space force", f"{free['force_norm_max_n']:.3f} N", "< 0.3 N", free["force_norm_max_n"] < 0.3),
        Check("F/T free-space torque", f"{free['torque_norm_max_nm']:.4f} N·m", "< 0.03 N·m",
              free["torque_norm_max_nm"] < 0.03),
        Check("F/T vs MuJoCo contact (10 N press)",
              f"{press['ft_normal_n']:.2f} vs {press['mujoco_contact_n']:.2f} N", "within ±10%",
              press["rel_error"] < 0.10),
        Check("tactile without contact", f"{free['tactile_noise_free_max_mm']:.4f} mm noise-free",
              "exactly 0 before noise", free["tactile_noise_free_max_mm"] == 0.0),
        Check("normal field vs press force", " < ".join(f"{s[0]:.0f}" for s in squeeze["dz_sum_mm"]),
              "Σdz rises monotonically 2→20 N", squeeze["monotonic"]),
        Check("slide +x shear sign", ", ".join(f"{v:+.3f}" for v in plus) + " mm", "> 0 on both fingers",
              all(v > 0 for v in plus)),
        Check("slide −x shear sign", ", ".join(f"{v:+.3f}" for v in minus) + " mm", "< 0 on both fingers",
              all(v < 0 for v in minus)),
        Check("twist curl", ", ".join(f"{c:+.2f}" for c in circ), "|circulation| > 0.5, opposite signs",
              min(abs(c) for c in circ) > 0.5 and circ[0] * circ[1] < 0),
        Check("fingers mirror", f"corr {squeeze['mirror_corr']:.4f}, Δ {100 * squeeze['mirror_rel_diff']:.2f}%",
              "corr > 0.95, Σdz within 5%", squeeze["mirror_corr"] > 0.95 and squeeze["mirror_rel_diff"] < 0.05),
        Check("force leads touch", f"{touch['lead_frames']:.2f} frames", "≥ 1 tactile frame",
              touch["lead_frames"] >= 1.0),
        Check("controller 10 cm step", f"{step['pos_error_mm_at_1s']:.2f} mm", "< 2 mm after 1.0 s",
              step["pos_error_mm_at_1s"] < 2.0),
        Check("controller 10° step", f"{step['rot_error_deg_at_1s']:.2f}°", "< 1° after 1.0 s",
              step["rot_error_deg_at_1s"] < 1.0),
    ]
