"""The Gymnasium spaces of a task setting: what `act()` receives in the bench, and the dataset's action."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from tfs_cli.sim.loop import STATE_NAMES
from tfs_cli.sim.sensors.tactile import COLS, ROWS

# bounds random exploration draws from, wider than any expert demo's (≤ 3 cm, ≤ 0.11 rad per frame);
# like the bench, the env executes any finite action unclipped
ACTION_LOW = np.array([-0.05] * 3 + [-0.25] * 3 + [0.0], np.float32)     # m, rad, m
ACTION_HIGH = np.array([0.05] * 3 + [0.25] * 3 + [0.085], np.float32)


def observation_space(sim_cfg: dict, rgb: bool) -> spaces.Dict:
    """`tactile` (2, 35, 20, 3) mm, `wrench` (n, 6) N and N·m (the frame's n = wrench_hz / frame_hz
    most recent samples, causal), `state` (17,) and, with `rgb`, the wrist image (H, W, 3) uint8."""
    rates, camera = sim_cfg["rates"], sim_cfg["camera"]
    fields = {"tactile": _reals(2, ROWS, COLS, 3), "wrench": _reals(rates["wrench_hz"] // rates["frame_hz"], 6),
              "state": _reals(len(STATE_NAMES))}
    if rgb:
        fields["rgb"] = spaces.Box(0, 255, (camera["height"], camera["width"], 3), np.uint8)
    return spaces.Dict(fields)


def action_space() -> spaces.Box:
    """The dataset's 7-D `action`: TCP target − measured TCP position (m, world), rotation vector from
    the measured to the target rotation (rad, world), gripper width target (m)."""
    return spaces.Box(ACTION_LOW, ACTION_HIGH, dtype=np.float32)


def _reals(*shape: int) -> spaces.Box:
    return spaces.Box(-np.inf, np.inf, shape, np.float32)
