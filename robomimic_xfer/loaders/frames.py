"""Turn a source's frame vectors into a raw store Motion, the one conversion every loader shares."""

from __future__ import annotations

import numpy as np

from ..canonical import CANONICAL_JOINTS, VECTOR_FIELDS, field_columns
from .card import DatasetCard
from ..errors import BadInputError
from ..motion import Motion, Provenance, build_motion
from ..quaternion import quat_conjugate, quat_multiply, quat_normalize, xyzw_to_wxyz
from ..strict_numbers import numeric_array

MIN_FRAMES = 2  # one frame is a pose, not a motion: nothing to play, replay or evaluate


def _check_matrix(card: DatasetCard, matrix: np.ndarray, where: str, vector_name: str) -> np.ndarray:
    matrix = numeric_array(matrix, where, vector_name).astype(np.float64)
    if matrix.ndim != 2 or matrix.shape[1] != card.frame_width:
        shape = "x".join(map(str, matrix.shape))
        raise BadInputError(where, f"{vector_name} has shape {shape}, expected (steps, {card.frame_width}) for card {card.name}")
    if matrix.shape[0] < MIN_FRAMES:
        what = "empty episode: 0 steps" if matrix.shape[0] == 0 else "a single step (a pose, not a motion)"
        raise BadInputError(where, f"{what}, expected at least {MIN_FRAMES}")
    bad = ~np.isfinite(matrix)
    if bad.any():
        step, index = map(int, np.argwhere(bad)[0])
        raise BadInputError(where, f"step {step}, {vector_name}[{index}]: {float(matrix[step, index])}, expected a finite number")
    return matrix


def decode_frames(card: DatasetCard, matrix: np.ndarray, where: str, vector_name: str) -> dict[str, np.ndarray]:
    """Canonical columns (joints in canonical order, absolute angles, (w, x, y, z) quaternions, contacts above 0.5
    as feet down) from frame vectors."""
    matrix = _check_matrix(card, matrix, where, vector_name)
    order = sorted(range(len(card.joints)), key=lambda i: CANONICAL_JOINTS.index(card.joints[i].canonical))
    joints = [card.joints[i] for i in order]
    canonical = [joint.canonical for joint in joints]
    direction = np.array([joint.direction for joint in joints], dtype=np.float64)
    offset = np.array([joint.offset for joint in joints], dtype=np.float64)
    data: dict[str, np.ndarray] = {}
    for field, (start, stop) in card.frame.items():
        values = matrix[:, start:stop]
        if field == "joint_pos":
            values = direction * (values[:, order] + offset)
        elif field == "joint_vel":
            values = direction * values[:, order]
        elif field == "base_quat":
            values = _base_quaternion(card, values, where)
        elif field == "contact":
            values = values > 0.5
        names = field_columns(field, canonical) if field not in VECTOR_FIELDS else field_columns(field)
        data.update(zip(names, values.T))
    return data


FPS_RANGE = (1.0, 2000.0)  # frames per second a motion may have: one frame a second to one per half millisecond
PLAUSIBLE_LIMITS = {"joint_pos": 2 * np.pi, "joint_vel": 200.0}  # rad, rad/s: beyond these no joint ever moves


def check_fps(fps: float, where: str) -> float:
    """``fps`` when it is a frame rate a motion may have (``FPS_RANGE``), else an error naming ``where``."""
    if not FPS_RANGE[0] <= fps <= FPS_RANGE[1]:
        raise BadInputError(where, f"{fps:g} frames per second, expected {FPS_RANGE[0]:g}-{FPS_RANGE[1]:g}")
    return fps


def _check_plausible(data: dict[str, np.ndarray], where: str) -> None:
    """Refuse joint angles or speeds no robot reaches (a corrupt or mis-scaled file), naming the step and column."""
    for column, values in data.items():
        field = next((name for name in PLAUSIBLE_LIMITS if column.startswith(name + "_")), None)
        if field is None:
            continue
        outside = np.abs(values) > PLAUSIBLE_LIMITS[field]
        if outside.any():
            step = int(np.argmax(outside))
            raise BadInputError(where, f"step {step}, {column}: {float(values[step]):g}, expected at most {PLAUSIBLE_LIMITS[field]:g} in magnitude")


def _base_quaternion(card: DatasetCard, values: np.ndarray, where: str) -> np.ndarray:
    norms = np.linalg.norm(values, axis=1)
    if (np.abs(norms - 1.0) > 1e-2).any():
        step = int(np.argmax(np.abs(norms - 1.0) > 1e-2))
        raise BadInputError(where, f"step {step}, base quaternion has norm {norms[step]:.4f}, expected a unit quaternion")
    quat = xyzw_to_wxyz(values) if card.quaternion_order == "xyzw" else values
    if card.base_quat_offset is not None:
        quat = quat_multiply(quat, quat_conjugate(np.array(card.base_quat_offset)))
    return quat_normalize(quat)


def motion_from_frames(
    card: DatasetCard,
    matrix: np.ndarray,
    *,
    fps: float,
    label: str,
    provenance: Provenance,
    where: str,
    vector_name: str,
) -> Motion:
    """A raw motion of ``card.robot`` from one episode's (steps, frame_width) matrix."""
    check_fps(fps, where)
    data = decode_frames(card, matrix, where, vector_name)
    _check_plausible(data, where)
    canonical = sorted(card.canonical_joints, key=CANONICAL_JOINTS.index)
    by_canonical = {joint.canonical: joint.name for joint in card.joints}
    return build_motion(
        data=data,
        robot=card.robot,
        stage="raw",
        fps=fps,
        joint_names=[by_canonical[name] for name in canonical],
        canonical_joints=canonical,
        source=card.name,
        licence=card.licence,
        label=label,
        provenance=provenance,
        id_prefix=card.id_prefix,
        where=where,
    )
