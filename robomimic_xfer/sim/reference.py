"""A reference motion as arrays in the target robot's canonical joint order."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..canonical import LEGS, field_columns
from ..errors import XferError
from ..motion import Motion
from ..store import MotionStore
from .pca import MotionPCA, fit_motion_pca, motion_features


@dataclass(frozen=True)
class Reference:
    motion_id: str
    fps: float
    joint_pos: np.ndarray  # (T, dof)
    joint_vel: np.ndarray  # (T, dof)
    base_pos: np.ndarray  # (T, 3)
    base_quat: np.ndarray  # (T, 4)
    base_lin_vel: np.ndarray  # (T, 3) base frame
    base_ang_vel: np.ndarray  # (T, 3) base frame
    contacts: np.ndarray  # (T, 4) bool

    @property
    def frames(self) -> int:
        return len(self.joint_pos)


def reference_from_motion(motion: Motion, canonical_joints: list[str]) -> Reference:
    """The arrays of a retargeted (or processed) motion for a robot with ``canonical_joints``."""
    missing = [j for j in canonical_joints if f"joint_pos_{j}" not in motion.frames]
    if missing or motion.stage == "raw":
        raise XferError(f"motion {motion.motion_id} ({motion.stage}, robot {motion.robot}) is not a reference for this robot: "
                        f"{'missing ' + ', '.join(missing) if missing else 'raw motions have no contacts'}")
    frames = motion.frames
    return Reference(
        motion_id=motion.motion_id,
        fps=motion.fps,
        joint_pos=frames[field_columns("joint_pos", canonical_joints)].to_numpy(),
        joint_vel=frames[field_columns("joint_vel", canonical_joints)].to_numpy(),
        base_pos=frames[field_columns("base_pos")].to_numpy(),
        base_quat=frames[field_columns("base_quat")].to_numpy(),
        base_lin_vel=frames[field_columns("base_lin_vel")].to_numpy(),
        base_ang_vel=frames[field_columns("base_ang_vel")].to_numpy(),
        contacts=frames[[f"contact_{leg}" for leg in LEGS]].to_numpy().astype(bool),
    )


def load_reference(store: MotionStore, robot: str, motion_id: str) -> Reference:
    """The reference of ``motion_id``, which must be retargeted for ``robot`` (a name or robot YAML path)."""
    from ..robots import load_morphology

    motion = store.load(motion_id)
    target = load_morphology(robot)
    if motion.stage != "retargeted" or motion.robot != target.robot:
        raise XferError(f"motion {motion_id} is {motion.stage} for {motion.robot}; expected a motion retargeted for {target.robot}")
    return reference_from_motion(motion, target.canonical_joints)


def reference_pca(store: MotionStore, robot: str, window: int, components: int, canonical_joints: list[str]) -> MotionPCA:
    """The motion PCA of every retargeted reference of ``robot`` in the store (the PCA reward's and metric's)."""
    rows = store.catalog(stage="retargeted", robot=robot)
    trajectories = []
    for motion_id in rows["motion_id"]:
        ref = reference_from_motion(store.load(motion_id), canonical_joints)
        trajectories.append(motion_features(ref.base_quat, ref.joint_pos, ref.base_lin_vel, ref.base_ang_vel))
    try:
        return fit_motion_pca(trajectories, window, components)
    except ValueError as exc:
        longest = max((len(trajectory) for trajectory in trajectories), default=0)
        raise XferError(f"pca.window {window}: {exc} (the longest retargeted motion of {robot} has {longest} frames)") from exc
