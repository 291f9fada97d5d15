"""Small vector helpers for the hot paths (numpy's general routines are slow on 3-vectors)."""

from __future__ import annotations

import mujoco
import numpy as np


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product over the last axis of (..., 3) arrays."""
    ax, ay, az = a[..., 0], a[..., 1], a[..., 2]
    bx, by, bz = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx], -1)


def mat_to_quat(rot: np.ndarray) -> list[float]:
    """Rotation matrix (3, 3) → unit quaternion [w, x, y, z]."""
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, np.asarray(rot, dtype=float).ravel())
    return quat.tolist()
