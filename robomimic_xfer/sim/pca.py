"""The paper's PCA motion reward (section III-E): a PCA of k-step windows of the target's reference motions.

Features per frame: base quaternion (4), joint angles, base linear and angular velocity (6). Windows are
non-overlapping k-frame slices, flattened; the PCA (numpy SVD) keeps ``components`` directions. Every k steps the
policy's last window and the reference's are projected and r_PCA = exp(-||v_sample - v_ref||^2 / (2 sigma^2)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class MotionPCA:
    mean: np.ndarray  # (k * features,)
    components: np.ndarray  # (components, k * features)
    window: int

    def project(self, windows: np.ndarray) -> np.ndarray:
        """(n, k, features) windows -> (n, components)."""
        flat = windows.reshape(len(windows), -1)
        return (flat - self.mean) @ self.components.T

    def reward(self, sample: np.ndarray, reference: np.ndarray, sigma: float) -> np.ndarray:
        distance = np.linalg.norm(self.project(sample) - self.project(reference), axis=-1)
        return np.exp(-np.square(distance) / (2.0 * sigma**2))

    def to_dict(self) -> dict:
        return {"mean": self.mean.tolist(), "components": self.components.tolist(), "window": self.window}

    @classmethod
    def from_dict(cls, data: dict) -> "MotionPCA":
        return cls(np.asarray(data["mean"]), np.asarray(data["components"]), int(data["window"]))


def motion_features(quat: np.ndarray, joint_pos: np.ndarray, lin_vel: np.ndarray, ang_vel: np.ndarray) -> np.ndarray:
    """(..., frames, features) per-frame features of the PCA."""
    return np.concatenate([quat, joint_pos, lin_vel, ang_vel], axis=-1)


def fit_motion_pca(trajectories: list[np.ndarray], window: int = 16, components: int = 16) -> MotionPCA:
    """Fit on every non-overlapping ``window``-frame slice of each (frames, features) trajectory."""
    windows = [
        trajectory[start : start + window].reshape(-1)
        for trajectory in trajectories
        for start in range(0, len(trajectory) - window + 1, window)
    ]
    if not windows:
        raise ValueError(f"no reference motion is {window} frames long: cannot fit the PCA")
    data = np.array(windows)
    mean = data.mean(axis=0)
    _, _, vt = np.linalg.svd(data - mean, full_matrices=False)
    return MotionPCA(mean=mean, components=vt[: min(components, len(vt))], window=window)
