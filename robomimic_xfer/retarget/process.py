"""Processing: replay a raw motion open loop on its own robot to recover base pose and foot contacts.

The result is the paper's 38 columns (base linear and angular velocity as recorded, 12 joint angles and velocities,
base orientation, 4 foot contacts) plus base position: a ``processed`` motion whose quality record compares the
simulated base velocity and rates with the recorded ones (retarget/quality.py) and flags falls and sliding feet.

A record without velocities (the motion_imitation clips: base pose and joint angles only) gets them from what it
has (``completed_velocities``): joint velocities as central differences of its angles, base velocities from its
own base pose, or, with no base pose either, the replay's; the provenance's ``derived`` says which. A record with a
base pose whose first pose cannot be held (cut mid-stride: the robot falls during the hold) is replayed from its
first state instead (retarget/playback.py, ``MovingStart``); the provenance's ``start`` says which start it had.

A replay that falls (the forward pace of the SayTap library: a pace stands on one side's two feet) gives no base
pose or contacts to trust. A record with a gyro is then replayed again, assisted: a base torque damps the simulated
rates toward the recorded ones (retarget/playback.py, ``GyroAssist``), the weakest of ``ASSIST_TIME_CONSTANTS_S``
that keeps the robot up (the strongest when none does; none shorter than half a frame). The provenance's ``assist``
gives its time constant; the quality record the assisted replay's figures, with ``assisted``, the open-loop
replay's flags (``open_loop_flags``) and the torque it took (``assist_torque_rms_nm``, and over the robot's weight
times its standing height, ``assist_torque_ratio``). The gyro correlations of an assisted replay are partly its
own doing: judge it by its forward velocity, its feet and the torque.
"""

from __future__ import annotations

import numpy as np

from ..canonical import LEGS, field_columns
from ..motion import Motion, derive_motion
from ..quaternion import quat_conjugate, quat_multiply, quat_rotate_inverse
from ..robots.mjcf import SimModel
from .playback import GyroAssist, MovingStart, Playback, play_open_loop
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
# The assisted replay's time constants, weakest first; those shorter than half a frame are skipped (the torque,
# held for a frame, would overshoot and grow). Measured on the SayTap forward pace (docs/datasets.md): the Go1 falls
# at 0.08 s and above and stands at 0.04 s (the base torque's RMS a sixth of its weight x standing height); at 0.02 s the 24 Hz
# hopturn and the runningman clips of motion_imitation go unstable.
ASSIST_TIME_CONSTANTS_S = (0.16, 0.08, 0.04)
FROM_ANGLES, FROM_BASE_POSE, FROM_REPLAY = "central differences of the recorded angles", "the recorded base pose", "the replay"


def pose_velocities(base_pos: np.ndarray, base_quat: np.ndarray, fps: float) -> tuple[np.ndarray, np.ndarray]:
    """Base-frame linear and angular velocities of a base pose trajectory (positions (n, 3), unit quaternions (n, 4)
    w, x, y, z, base to world), by central differences (one-sided at the ends): the rotation between the neighbouring
    frames, as a rotation vector in the base frame, over their time apart."""
    if len(base_pos) < 2:
        return np.zeros((len(base_pos), 3)), np.zeros((len(base_pos), 3))
    world_velocity = np.gradient(base_pos, 1.0 / fps, axis=0)
    before = np.r_[[0], np.arange(len(base_quat) - 1)]
    after = np.r_[np.arange(1, len(base_quat)), [len(base_quat) - 1]]
    turn = quat_multiply(quat_conjugate(base_quat[before]), base_quat[after])  # base frame at ``before`` to ``after``
    turn *= np.where(turn[:, :1] < 0, -1.0, 1.0)  # the short way round
    sine = np.linalg.norm(turn[:, 1:], axis=1, keepdims=True)
    angle = 2 * np.arctan2(sine, turn[:, :1])
    rotation = np.where(sine > 1e-12, angle / np.maximum(sine, 1e-12), 2.0) * turn[:, 1:]
    elapsed = ((after - before) / fps)[:, None]
    return quat_rotate_inverse(base_quat, world_velocity), rotation / elapsed


def completed_velocities(raw: Motion) -> tuple[dict[str, np.ndarray], dict[str, str]]:
    """The velocity columns ``raw`` lacks that its record can give, and where each field came from: joint velocities
    from its angles, base velocities from its base pose (a record without a base pose leaves them to the replay)."""
    frames, data, derived = raw.frames, {}, {}
    joints = raw.canonical_joints
    if not set(field_columns("joint_vel", joints)) <= set(frames.columns):
        velocity = np.gradient(frames[field_columns("joint_pos", joints)].to_numpy(), 1.0 / raw.fps, axis=0)
        data |= dict(zip(field_columns("joint_vel", joints), velocity.T))
        derived["joint_vel"] = FROM_ANGLES
    pose = field_columns("base_pos") + field_columns("base_quat")
    missing = [field for field in ("base_lin_vel", "base_ang_vel") if not set(field_columns(field)) <= set(frames.columns)]
    if missing and len(frames) > 1 and set(pose) <= set(frames.columns):
        velocities = dict(zip(("base_lin_vel", "base_ang_vel"), pose_velocities(
            frames[field_columns("base_pos")].to_numpy(), frames[field_columns("base_quat")].to_numpy(), raw.fps)))
        for field in missing:
            data |= dict(zip(field_columns(field), velocities[field].T))
            derived[field] = FROM_BASE_POSE
    return data, derived


def moving_start(recorded, joint_vel: np.ndarray) -> MovingStart | None:
    """The first state of a record with a base orientation and base velocities (recorded or from its base pose),
    for a replay whose first pose cannot be held; None for a record without."""
    fields = ("base_quat", "base_lin_vel", "base_ang_vel")
    if not all(set(field_columns(field)) <= set(recorded.columns) for field in fields):
        return None
    first = {field: recorded[field_columns(field)].to_numpy()[0] for field in fields}
    return MovingStart(first["base_quat"], first["base_lin_vel"], first["base_ang_vel"], joint_vel[0])


def gyro_of(recorded) -> np.ndarray | None:
    """(frames, 3) the base angular velocity a record has (recorded or from its base pose), else None."""
    columns = field_columns("base_ang_vel")
    return recorded[columns].to_numpy() if set(columns) <= set(recorded.columns) else None


def assist_summary(sim: SimModel, playback: Playback) -> dict:
    """The torque an assisted replay took: its RMS (N m) and that over the robot's weight times its standing height."""
    rms = float(np.sqrt((playback.assist_torque ** 2).sum(axis=1).mean()))
    weight_moment = float(sim.model.body_mass.sum()) * 9.81 * sim.morphology.standing_base_height  # N m
    return {"assisted": True, "assist_torque_rms_nm": rms, "assist_torque_ratio": rms / weight_moment}


def process_motion(raw: Motion, sim: SimModel, hold_s: float = HOLD_S, velocity_target_scale: float = VELOCITY_TARGET_SCALE,
                   gain_scale: float = GAIN_SCALE, assist: bool = True) -> Motion:
    """The processed motion of ``raw``, replayed on ``sim`` (the raw motion's robot) with its PD gains x ``gain_scale``;
    replayed again with the gyro assist when the open-loop replay falls and the record has a gyro (and ``assist``:
    evidence drawn from the gyro, as the leg order's, needs the replay left alone)."""
    if raw.stage != "raw":
        raise ValueError(f"motion {raw.motion_id} is {raw.stage}, expected a raw motion")
    sim = sim.with_gain_scale(gain_scale)
    joints = sim.morphology.canonical_joints
    completed, derived = completed_velocities(raw)
    recorded = raw.frames.assign(**completed)
    joint_pos = recorded[field_columns("joint_pos", joints)].to_numpy()
    joint_vel = recorded[field_columns("joint_vel", joints)].to_numpy()
    start, gyro = moving_start(recorded, joint_vel), gyro_of(recorded)

    def replayed(with_assist: GyroAssist | None = None) -> tuple[Playback, dict]:
        playback = play_open_loop(sim, joint_pos, velocity_target_scale * joint_vel, raw.fps, hold_s, start, with_assist)
        quality = playback_summary(playback, raw.fps) | replay_agreement(recorded, playback, raw.fps)
        if with_assist is not None:
            quality |= assist_summary(sim, playback)
        return playback, quality | {"flags": flags(quality)}

    playback, quality = replayed()
    assisted, open_loop_flags = None, quality["flags"]
    if assist and playback.fell and gyro is not None:
        for time_constant in [t for t in ASSIST_TIME_CONSTANTS_S if 2 * t * raw.fps >= 1]:
            assisted = GyroAssist(gyro, time_constant)
            playback, quality = replayed(assisted)
            quality["open_loop_flags"] = open_loop_flags
            if not playback.fell:
                break
    data = {column: recorded[column].to_numpy() for column in recorded.columns if column not in ("frame", "time")}
    for field, simulated in (("base_lin_vel", playback.base_lin_vel), ("base_ang_vel", playback.base_ang_vel)):
        if field_columns(field)[0] not in data:  # neither recorded nor derivable: the replay's own
            data |= dict(zip(field_columns(field), simulated.T))
            derived[field] = FROM_REPLAY
    data |= dict(zip(field_columns("base_pos"), playback.base_pos.T))
    data |= dict(zip(field_columns("base_quat"), playback.base_quat.T))
    data |= dict(zip([f"contact_{leg}" for leg in LEGS], playback.contacts.T))
    params = {"hold_s": hold_s, "velocity_target_scale": velocity_target_scale, "gain_scale": gain_scale, "kp": sim.kp, "kd": sim.kd,
              "timestep_s": sim.model.opt.timestep, "start": playback.start}
    if derived:
        params["derived"] = derived  # field -> where its values came from, for the fields the record lacks
    if assisted is not None:  # only then: a replay that stands keeps its id
        params["assist"] = {"time_constant_s": assisted.time_constant_s}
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
