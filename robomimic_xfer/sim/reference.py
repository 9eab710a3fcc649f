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


def load_reference(store: MotionStore, robot: str, motion_id: str, fps: float | None = None) -> Reference:
    """The reference of ``motion_id``, which must be retargeted for ``robot`` (a name or robot YAML path), at ``fps``
    (``resampled``; None: the motion's own rate)."""
    from ..robots import load_morphology

    motion = store.load(motion_id)
    target = load_morphology(robot)
    if motion.stage != "retargeted" or motion.robot != target.robot:
        raise XferError(f"motion {motion_id} is {motion.stage} for {motion.robot}; expected a motion retargeted for {target.robot}")
    reference = reference_from_motion(motion, target.canonical_joints)
    return reference if fps is None else resampled(reference, fps)


def resampled(reference: Reference, fps: float) -> Reference:
    """``reference`` at ``fps`` frames a second over the same time span (itself when it has that rate): angles,
    positions and velocities interpolated linearly, the base quaternion by slerp, foot contacts from the nearest
    frame. The environment plays every reference at its task's policy rate (``control.policy_hz``)."""
    if np.isclose(fps, reference.fps, rtol=0, atol=1e-9):
        return reference
    span = (reference.frames - 1) / reference.fps  # s
    times = np.arange(int(np.floor(span * fps + 1e-9)) + 1) / fps
    position = np.clip(times * reference.fps, 0, reference.frames - 1)  # in source frames
    low = np.floor(position).astype(int)
    high = np.minimum(low + 1, reference.frames - 1)
    blend = (position - low)[:, None]

    def linear(array: np.ndarray) -> np.ndarray:
        return (1 - blend) * array[low] + blend * array[high]

    return Reference(
        motion_id=reference.motion_id, fps=float(fps), joint_pos=linear(reference.joint_pos),
        joint_vel=linear(reference.joint_vel), base_pos=linear(reference.base_pos),
        base_quat=_slerp(reference.base_quat[low], reference.base_quat[high], blend),
        base_lin_vel=linear(reference.base_lin_vel), base_ang_vel=linear(reference.base_ang_vel),
        contacts=reference.contacts[np.rint(position).astype(int)],
    )


def _slerp(a: np.ndarray, b: np.ndarray, blend: np.ndarray) -> np.ndarray:
    """Row-wise spherical interpolation of unit (w, x, y, z) quaternions, the shorter way round."""
    dot = np.sum(a * b, axis=1, keepdims=True)
    b = np.where(dot < 0, -b, b)
    angle = np.arccos(np.clip(np.abs(dot), 0.0, 1.0))
    small = angle < 1e-6
    sin = np.where(small, 1.0, np.sin(angle))
    wa = np.where(small, 1 - blend, np.sin((1 - blend) * angle) / sin)
    wb = np.where(small, blend, np.sin(blend * angle) / sin)
    out = wa * a + wb * b
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def reference_pca(store: MotionStore, robot: str, window: int, components: int, canonical_joints: list[str],
                  fps: float | None = None) -> MotionPCA:
    """The motion PCA of every retargeted reference of ``robot`` in the store, each at ``fps`` (None: its own
    rate; the PCA reward's and metric's)."""
    rows = store.catalog(stage="retargeted", robot=robot)
    trajectories = []
    for motion_id in rows["motion_id"]:
        ref = reference_from_motion(store.load(motion_id), canonical_joints)
        ref = ref if fps is None else resampled(ref, fps)
        trajectories.append(motion_features(ref.base_quat, ref.joint_pos, ref.base_lin_vel, ref.base_ang_vel))
    try:
        return fit_motion_pca(trajectories, window, components)
    except ValueError as exc:
        longest = max((len(trajectory) for trajectory in trajectories), default=0)
        raise XferError(f"pca.window {window}: {exc} (the longest retargeted motion of {robot} has {longest} frames)") from exc
