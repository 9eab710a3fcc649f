"""Processing: replay a raw motion open loop on its own robot to recover base pose and foot contacts.

The result is the paper's 38 columns (base linear and angular velocity as recorded, 12 joint angles and velocities,
base orientation, 4 foot contacts) plus base position: a ``processed`` motion whose quality record compares the
simulated base velocity and rates with the recorded ones (retarget/quality.py) and flags falls and sliding feet.
"""

from __future__ import annotations

from ..canonical import LEGS, field_columns
from ..motion import Motion, derive_motion
from ..robots.mjcf import SimModel
from .playback import play_open_loop
from .quality import flags, playback_summary, replay_agreement

HOLD_S = 2.0
# PD velocity targets = this x the recorded joint velocities, and the PD gains = this x the robot's. Measured on the
# SayTap sample (docs/retarget.md, `benchmarks/replay_fidelity.py`): with the whole recorded velocities the Go1 falls
# in the bound; half of them with gains x 1.5 follows what the record measured best (the base gyro's pitch rate:
# correlation 0.65 / 0.69 / 0.90 for the two trots and the bound, against 0.61 / 0.71 / 0.63 at the robot's own
# gains, with the simulated rate smoothed as it was then; the recorded angles within 0.056-0.090 rad against
# 0.064-0.112; no non-foot floor contact).
VELOCITY_TARGET_SCALE = 0.5
GAIN_SCALE = 1.5


def process_motion(raw: Motion, sim: SimModel, hold_s: float = HOLD_S, velocity_target_scale: float = VELOCITY_TARGET_SCALE,
                   gain_scale: float = GAIN_SCALE) -> Motion:
    """The processed motion of ``raw``, replayed on ``sim`` (the raw motion's robot) with its PD gains x ``gain_scale``."""
    if raw.stage != "raw":
        raise ValueError(f"motion {raw.motion_id} is {raw.stage}, expected a raw motion")
    sim = sim.with_gain_scale(gain_scale)
    joints = sim.morphology.canonical_joints
    joint_pos = raw.frames[field_columns("joint_pos", joints)].to_numpy()
    joint_vel = raw.frames[field_columns("joint_vel", joints)].to_numpy()
    playback = play_open_loop(sim, joint_pos, velocity_target_scale * joint_vel, raw.fps, hold_s)
    quality = playback_summary(playback, raw.fps) | replay_agreement(raw.frames, playback, raw.fps)
    quality["flags"] = flags(quality)
    data = {column: raw.frames[column].to_numpy() for column in raw.frames.columns if column not in ("frame", "time")}
    data |= dict(zip(field_columns("base_pos"), playback.base_pos.T))
    data |= dict(zip(field_columns("base_quat"), playback.base_quat.T))
    data |= dict(zip([f"contact_{leg}" for leg in LEGS], playback.contacts.T))
    params = {"hold_s": hold_s, "velocity_target_scale": velocity_target_scale, "gain_scale": gain_scale, "kp": sim.kp, "kd": sim.kd, "timestep_s": sim.model.opt.timestep}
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
