"""``--method ik``: keep the feet's paths instead of the joint angles.

Source foot positions relative to the hips (the HFE joints) come from forward kinematics on the source robot, are
scaled by the ratio of leg lengths (thigh + shank), and placed under the target's hips; base height, position and
linear velocity are scaled alike. Inverse kinematics (Pinocchio) finds target angles inside the target's joint
limits, starting from its standing pose, so its own knee direction is kept; joint velocities are finite differences
of the angles. A target without HAA cannot move its feet sideways: that lateral offset is dropped and reported.
"""

from __future__ import annotations

import numpy as np

from ..canonical import field_columns
from ..motion import Motion
from ..robots.morphology import Morphology
from .kinematics import LegKinematics


def leg_length(morphology: Morphology) -> float:
    return float(np.mean([leg.thigh + leg.shank for leg in morphology.legs.values()]))


def ik_retarget(source: Motion, source_robot: Morphology, target: Morphology) -> tuple[dict, dict]:
    """Target columns and a report (scale, IK residual, lateral offset dropped)."""
    source_kin, target_kin = LegKinematics(source_robot), LegKinematics(target)
    source_q = source.frames[field_columns("joint_pos", source_robot.canonical_joints)].to_numpy()
    offsets = source_kin.feet_trajectory(source_q) - source_kin.hips  # (frames, 4, 3), relative to the HFE origins
    scale = leg_length(target) / leg_length(source_robot)
    targets = target_kin.hips + scale * offsets
    has_haa = all(target.has(f"{leg}_HAA") for leg in target.legs)
    standing = np.array([joint.standing for joint in target.joints])
    dropped = np.zeros(len(targets))
    if not has_haa:  # feet stay in the legs' planes: the standing lateral position
        lateral = target_kin.feet(standing)[:, 1]
        dropped = np.abs(targets[..., 1] - lateral).mean(axis=1)
        targets[..., 1] = lateral
    joint_pos = np.empty((len(targets), target.dof))
    residual = np.empty(len(targets))
    start = standing
    for frame, feet in enumerate(targets):
        joint_pos[frame], residual[frame] = target_kin.solve(feet, start)
        start = joint_pos[frame]
    joint_vel = np.gradient(joint_pos, 1.0 / source.fps, axis=0) if len(joint_pos) > 1 else np.zeros_like(joint_pos)
    data = {}
    for field in ("base_pos", "base_lin_vel"):
        if field_columns(field)[0] in source.frames:
            data |= dict(zip(field_columns(field), scale * source.frames[field_columns(field)].to_numpy().T))
    for column in source.frames.columns:
        if column.startswith(("base_quat", "base_ang_vel", "contact_")):
            data[column] = source.frames[column].to_numpy()
    data |= dict(zip(field_columns("joint_pos", target.canonical_joints), joint_pos.T))
    data |= dict(zip(field_columns("joint_vel", target.canonical_joints), joint_vel.T))
    report = {
        "scale": scale,
        "ik_residual_max_m": float(residual.max()),
        "ik_residual_mean_m": float(residual.mean()),
        "lateral_dropped_mean_m": float(dropped.mean()),
    }
    return data, report
