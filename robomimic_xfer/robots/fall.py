"""A fall, defined once for every check (standing, replay, evaluation): the base below a fraction of the robot's
standing height, or its up axis tilted more than an angle from vertical."""

from __future__ import annotations

import numpy as np

FALL_HEIGHT_FRACTION = 0.5  # of the morphology's standing base height
FALL_TILT_RAD = 1.0  # 57 degrees


def tilt(quat: np.ndarray) -> np.ndarray:
    """Angle (rad) between the base's up axis and the world's, of (..., 4) w x y z quaternions."""
    w, x, y, z = np.moveaxis(quat, -1, 0)
    up_z = (w * w - x * x - y * y + z * z) / np.sum(quat * quat, axis=-1)  # R[2, 2]: z of the base's z axis
    return np.arccos(np.clip(up_z, -1.0, 1.0))


def fallen(base_height: np.ndarray, base_quat: np.ndarray | None, standing_height: float,
           height_fraction: float = FALL_HEIGHT_FRACTION, tilt_rad: float = FALL_TILT_RAD) -> np.ndarray:
    """(...) bool per frame: fallen. ``base_quat`` None checks the height alone (a robot held upright)."""
    low = np.asarray(base_height) < height_fraction * standing_height
    return low if base_quat is None else low | (tilt(base_quat) > tilt_rad)


def first_fall(fell: np.ndarray) -> np.ndarray:
    """(R,) index of each rollout's first fallen frame in (R, T) flags, or T where it never fell."""
    return np.where(fell.any(axis=1), fell.argmax(axis=1), fell.shape[1])
