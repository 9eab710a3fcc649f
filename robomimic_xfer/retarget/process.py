"""Processing: replay a raw motion open loop on its own robot to recover base pose and foot contacts.

The result is the paper's 38 columns (base linear and angular velocity as recorded, 12 joint angles and velocities,
base orientation, 4 foot contacts) plus base position: a ``processed`` motion whose quality record compares the
simulated forward velocity with the recorded one and flags falls and sliding feet.
"""

from __future__ import annotations

import numpy as np

from ..canonical import LEGS, field_columns
from ..motion import Motion, derive_motion
from ..robots.mjcf import SimModel
from .playback import play_open_loop
from .quality import flags, playback_summary, velocity_agreement

HOLD_S = 2.0
# Measured on the SayTap sample (docs/retarget.md): with the recorded joint velocities as PD velocity targets the
# Go1 falls in the bound and overshoots the trot; with angles only the replay matches the recorded velocity.
VELOCITY_TARGETS = False


def process_motion(raw: Motion, sim: SimModel, hold_s: float = HOLD_S, velocity_targets: bool = VELOCITY_TARGETS) -> Motion:
    """The processed motion of ``raw``, replayed on ``sim`` (the raw motion's robot)."""
    if raw.stage != "raw":
        raise ValueError(f"motion {raw.motion_id} is {raw.stage}, expected a raw motion")
    joints = sim.morphology.canonical_joints
    joint_pos = raw.frames[field_columns("joint_pos", joints)].to_numpy()
    joint_vel = raw.frames[field_columns("joint_vel", joints)].to_numpy()
    targets = joint_vel if velocity_targets else np.zeros_like(joint_vel)
    playback = play_open_loop(sim, joint_pos, targets, raw.fps, hold_s)
    quality = playback_summary(playback, raw.fps)
    if "base_lin_vel_x" in raw.frames:
        quality |= velocity_agreement(raw.frames["base_lin_vel_x"].to_numpy(), playback.base_lin_vel[:, 0], raw.fps)
    quality["flags"] = flags(quality)
    data = {column: raw.frames[column].to_numpy() for column in raw.frames.columns if column not in ("frame", "time")}
    data |= dict(zip(field_columns("base_pos"), playback.base_pos.T))
    data |= dict(zip(field_columns("base_quat"), playback.base_quat.T))
    data |= dict(zip([f"contact_{leg}" for leg in LEGS], playback.contacts.T))
    params = {"hold_s": hold_s, "velocity_targets": velocity_targets, "kp": sim.kp, "kd": sim.kd, "timestep_s": sim.model.opt.timestep}
    return derive_motion(
        raw,
        data=data,
        stage="processed",
        robot=raw.robot,
        joint_names=raw.joint_names,
        canonical_joints=raw.canonical_joints,
        params=params,
        tag="processed",
        quality=quality,
    )
