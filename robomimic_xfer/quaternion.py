"""Quaternion helpers on (..., 4) arrays in (w, x, y, z) order."""

from __future__ import annotations

import numpy as np


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product ``a * b``."""
    aw, ax, ay, az = np.moveaxis(np.asarray(a, float), -1, 0)
    bw, bx, by, bz = np.moveaxis(np.asarray(b, float), -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def quat_conjugate(q: np.ndarray) -> np.ndarray:
    return np.asarray(q, float) * np.array([1.0, -1.0, -1.0, -1.0])


def quat_normalize(q: np.ndarray) -> np.ndarray:
    q = np.asarray(q, float)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def xyzw_to_wxyz(q: np.ndarray) -> np.ndarray:
    return np.asarray(q, float)[..., [3, 0, 1, 2]]


def quat_rotate_inverse(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``v`` (..., 3) in world axes expressed in the frame of unit quaternions ``q`` (..., 4): R(q)^T v, with R as
    ``mju_quat2Mat`` builds it."""
    w, x, y, z = np.moveaxis(np.asarray(q, float), -1, 0)
    vx, vy, vz = np.moveaxis(np.asarray(v, float), -1, 0)
    r00, r11, r22 = w * w + x * x - y * y - z * z, w * w - x * x + y * y - z * z, w * w - x * x - y * y + z * z
    r01, r02, r10 = 2 * (x * y - w * z), 2 * (x * z + w * y), 2 * (x * y + w * z)
    r12, r20, r21 = 2 * (y * z - w * x), 2 * (x * z - w * y), 2 * (y * z + w * x)
    return np.stack([r00 * vx + r10 * vy + r20 * vz, r01 * vx + r11 * vy + r21 * vz, r02 * vx + r12 * vy + r22 * vz], axis=-1)
