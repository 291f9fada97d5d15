"""Lead-in chamfers: the 45° bevel that manufactured sockets, holes and slots have on their rim.

A wall whose top inner edge is chamfered by c is three boxes in the edge's frame (x along the
edge, y from the opening into the wall, z up, the top at z = 0): the wall up to z = −c, a top
strip set back by c, and a box turned 45° about the edge whose upper face runs from (y = 0,
z = −c) to (y = c, z = 0) — the bevel. Boxes of one body do not collide with each other, so
their overlap is harmless. A part that lands within c of the opening slides into it.
"""

from __future__ import annotations

import mujoco
import numpy as np

from tfs_cli.sim.spatial import mat_to_quat

BOX = mujoco.mjtGeom.mjGEOM_BOX
ROOT_HALF = np.sqrt(0.5)


def _rot(yaw: float, roll: float = 0.0) -> np.ndarray:
    cz, sz, cx, sx = np.cos(yaw), np.sin(yaw), np.cos(roll), np.sin(roll)
    return np.array([[cz, -sz, 0.0], [sz, cz, 0.0], [0.0, 0.0, 1.0]]) @ np.array(
        [[1.0, 0.0, 0.0], [0.0, cx, -sx], [0.0, sx, cx]])


def chamfered_wall(body: mujoco.MjsBody, name: str, edge: np.ndarray, yaw: float, length: float, thickness: float,
                   height: float, chamfer: float, **geom) -> None:
    """Add a wall to `body` whose top inner edge has its centre at `edge` (3,) m, runs along the
    direction `yaw` (rad about z), with the wall on the edge's left (+y of the edge frame):
    `length` along the edge, `thickness` into the wall, `height` down from the top (m), the edge
    bevelled by `chamfer` m (0: a sharp edge). `geom` passes friction, rgba, solref, ... on."""
    edge, rot = np.asarray(edge, float), _rot(yaw)
    c = min(chamfer, 0.5 * thickness, 0.5 * height)

    def add(suffix: str, centre, size, turn: np.ndarray) -> None:
        body.add_geom(name=f"{name}{suffix}", type=BOX, size=size, pos=edge + rot @ np.asarray(centre, float),
                      quat=mat_to_quat(turn), **geom)

    add("", [0.0, thickness / 2, -(height + c) / 2], [length / 2, thickness / 2, (height - c) / 2], rot)
    if c > 0:
        add("_top", [0.0, (thickness + c) / 2, -c / 2], [length / 2, (thickness - c) / 2, c / 2], rot)
        add("_bevel", [0.0, c, -c], [length / 2, c * ROOT_HALF, c * ROOT_HALF], _rot(yaw, np.pi / 4))


def square_hole(body: mujoco.MjsBody, name: str, half_size: float, hole: float, top: float, depth: float,
                chamfer: float, **geom) -> None:
    """The four walls of a square hole of half width `hole` (m) through a block of half width
    `half_size`, from `top` (m, the rim's height in the body frame) down `depth`, rim chamfered."""
    side = half_size - hole
    for suffix, edge, yaw, length in (("_left", [0, hole, top], 0.0, 2 * half_size),
                                      ("_right", [0, -hole, top], np.pi, 2 * half_size),
                                      ("_front", [hole, 0, top], -np.pi / 2, 2 * (hole + chamfer)),
                                      ("_back", [-hole, 0, top], np.pi / 2, 2 * (hole + chamfer))):
        chamfered_wall(body, f"{name}{suffix}", np.array(edge, float), yaw, length, side, depth, chamfer, **geom)
