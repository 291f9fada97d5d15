"""Small vector and rotation helpers: cross products for the hot paths (numpy's general routines
are slow on 3-vectors), rotation matrices ⇄ rotation vectors (vectorised), quaternions."""

from __future__ import annotations

import mujoco
import numpy as np

SMALL_ANGLE = 1e-6      # rad, below which the exponential and log maps use their series


_NEXT = np.array([1, 2, 0])
_PREV = np.array([2, 0, 1])


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product over the last axis of (..., 3) arrays: (ay bz − az by, az bx − ax bz, ax by − ay bx)."""
    return a[..., _NEXT] * b[..., _PREV] - a[..., _PREV] * b[..., _NEXT]


def mat_to_quat(rot: np.ndarray) -> list[float]:
    """Rotation matrix (3, 3) → unit quaternion [w, x, y, z]."""
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, np.asarray(rot, dtype=float).ravel())
    return quat.tolist()


def _skew(v: np.ndarray) -> np.ndarray:
    """(..., 3) → (..., 3, 3) cross-product matrices."""
    out = np.zeros(v.shape[:-1] + (3, 3), dtype=v.dtype)
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    np.negative(z, out=out[..., 0, 1])
    out[..., 0, 2] = y
    out[..., 1, 0] = z
    np.negative(x, out=out[..., 1, 2])
    np.negative(y, out=out[..., 2, 0])
    out[..., 2, 1] = x
    return out


def rotation_matrix(vec: np.ndarray) -> np.ndarray:
    """(..., 3) rotation vectors (rad) → (..., 3, 3) rotations (Rodrigues' formula)."""
    vec = np.asarray(vec, float)
    angle = np.linalg.norm(vec, axis=-1)[..., None, None]
    small = angle < SMALL_ANGLE
    safe = np.where(small, 1.0, angle)
    sin_term = np.where(small, 1.0 - angle ** 2 / 6, np.sin(safe) / safe)
    cos_term = np.where(small, 0.5 - angle ** 2 / 24, (1.0 - np.cos(safe)) / safe ** 2)
    skew = _skew(vec)
    return np.eye(3) + sin_term * skew + cos_term * (skew @ skew)


def rotation_vector(rot: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotations → (..., 3) rotation vectors (rad), for angles below π."""
    rot = np.asarray(rot, float)
    axis_sin = 0.5 * np.stack([rot[..., 2, 1] - rot[..., 1, 2], rot[..., 0, 2] - rot[..., 2, 0],
                               rot[..., 1, 0] - rot[..., 0, 1]], -1)          # sin θ · axis
    sin = np.linalg.norm(axis_sin, axis=-1, keepdims=True)
    cos = 0.5 * (np.trace(rot, axis1=-2, axis2=-1)[..., None] - 1.0)
    angle = np.arctan2(sin, cos)
    return axis_sin * np.where(sin < SMALL_ANGLE, 1.0, angle / np.maximum(sin, SMALL_ANGLE))
