"""``--method ik``: keep the feet's paths instead of the joint angles.

Source foot positions relative to the hips (the HFE joints) come from forward kinematics on the source robot, are
scaled by the ratio of leg lengths (thigh + shank), and placed under the target's hips; base height, position and
linear velocity are scaled alike. Sideways, each robot keeps its own stance width and only the feet's lateral motion
(from the source's standing stance) is carried over, scaled. Inverse kinematics (Pinocchio) finds target angles
inside the target's joint limits, starting from its standing pose, so its own knee direction is kept; joint
velocities are finite differences of the angles. A target without HAA cannot move its feet sideways: that lateral
motion is dropped and reported.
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
    source_feet = source_kin.feet_trajectory(source_q)  # (frames, 4, 3), base frame
    scale = leg_length(target) / leg_length(source_robot)
    targets = target_kin.hips + scale * (source_feet - source_kin.hips)
    standing = np.array([joint.standing for joint in target.joints])
    # Sideways, each robot keeps its own stance width and only the motion is carried over (scaled); a target
    # without HAA cannot move its feet sideways at all, so that motion is dropped.
    source_stance = source_kin.feet(np.array([joint.standing for joint in source_robot.joints]))[:, 1]
    lateral_motion = scale * (source_feet[..., 1] - source_stance)
    target_stance = target_kin.feet(standing)[:, 1]
    has_haa = all(target.has(f"{leg}_HAA") for leg in target.legs)
    targets[..., 1] = target_stance + (lateral_motion if has_haa else 0.0)
    dropped = np.zeros(len(targets)) if has_haa else np.abs(lateral_motion).mean(axis=1)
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
