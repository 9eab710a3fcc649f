"""Quality checks of processed and retargeted motions: the numbers a motion's quality record holds."""

from __future__ import annotations

import numpy as np

from .playback import Playback

SLIDE_FLAG_SPEED = 0.1  # m/s: a replay whose feet slide faster than this while in contact is flagged
MIN_FORWARD_CORRELATION = 0.5  # a replay whose forward velocity correlates less with its record is flagged
MIN_PITCH_RATE_CORRELATION = 0.5  # ... one whose pitch rate correlates less with the recorded gyro's
MIN_ROLL_RATE_CORRELATION = 0.0  # ... one whose roll rate runs against the gyro's (what left and right swapped does)
MAX_YAW_RATE_DRIFT = 0.1  # rad/s: ... and one that turns, on average, this much faster or slower than the record
VELOCITY_MISMATCH, PITCH_MISMATCH, ROLL_MISMATCH, HEADING_DRIFT = "velocity_mismatch", "pitch_mismatch", "roll_mismatch", "heading_drift"
MISMATCH_FLAGS = (VELOCITY_MISMATCH, PITCH_MISMATCH, ROLL_MISMATCH, HEADING_DRIFT)  # a replay that does not follow its record
GYRO_AXES = {"roll": 0, "pitch": 1, "yaw": 2}  # base_ang_vel_{x,y,z}


def foot_slide_speed(feet_world: np.ndarray, contacts: np.ndarray, fps: float) -> float:
    """Median horizontal speed (m/s) of the feet while they stay in contact (0 if never): the median leaves out
    the touchdown and lift-off frames."""
    speed = np.linalg.norm(np.diff(feet_world[..., :2], axis=0), axis=-1) * fps  # (frames-1, 4)
    held = contacts[1:] & contacts[:-1]
    return float(np.median(speed[held])) if held.any() else 0.0


def _settled(signal: np.ndarray, fps: float) -> np.ndarray:
    """``signal`` after its first second, mostly the robot settling."""
    return signal[min(int(fps), len(signal) // 2):]


def _smoothed(signal: np.ndarray, fps: float) -> np.ndarray:
    """``signal`` averaged over 0.1 s, as an onboard velocity estimate is."""
    window = max(1, int(round(0.1 * fps)))
    padded = np.pad(signal, (window // 2, window - 1 - window // 2), mode="edge")  # no dip at the ends
    return np.convolve(padded, np.ones(window) / window, mode="valid")


def _correlation(recorded: np.ndarray, simulated: np.ndarray, fps: float) -> float:
    """Correlation of the settled signals (0 when either is constant)."""
    a, b = _settled(recorded, fps), _settled(simulated, fps)
    return float(np.corrcoef(a, b)[0, 1]) if a.std() > 1e-9 and b.std() > 1e-9 else 0.0


def replay_agreement(frames, playback: Playback, fps: float) -> dict:
    """How a replay follows what its record measured. Where the record has the base velocity (an onboard estimate,
    so the simulated one is smoothed as it is): mean forward and lateral velocities and their correlations. Where it
    has the base gyro (a direct measurement, compared as it is): the correlation of the roll, pitch and yaw rates
    (``<axis>_rate_correlation``; a bound's stride is mostly pitch, and roll is what tells left from right) and the
    mean yaw rates (``recorded_yaw_rate``, ``simulated_yaw_rate``: a replay that turns where the robot did not)."""
    agreement = {}
    for axis, index, name in (("x", 0, "forward"), ("y", 1, "lateral")):
        if f"base_lin_vel_{axis}" in frames:
            recorded, simulated = frames[f"base_lin_vel_{axis}"].to_numpy(), playback.base_lin_vel[:, index]
            agreement |= {f"recorded_{name}_mps": float(_settled(recorded, fps).mean()),
                          f"simulated_{name}_mps": float(_settled(simulated, fps).mean()),
                          f"{name}_correlation": _correlation(recorded, _smoothed(simulated, fps), fps)}
    for name, index in GYRO_AXES.items():
        column = f"base_ang_vel_{'xyz'[index]}"
        if column in frames:
            recorded, simulated = frames[column].to_numpy(), playback.base_ang_vel[:, index]
            agreement[f"{name}_rate_correlation"] = _correlation(recorded, simulated, fps)
            if name == "yaw":
                agreement |= {"recorded_yaw_rate": float(_settled(recorded, fps).mean()),
                              "simulated_yaw_rate": float(_settled(simulated, fps).mean())}
    return agreement


def playback_summary(playback: Playback, fps: float, reference_contacts: np.ndarray | None = None) -> dict:
    """Falls, non-foot floor contact, foot sliding and (against a reference) contact match of a playback."""
    summary = {
        "fell": playback.fell,
        "nonfoot_contact_fraction": float(playback.nonfoot.mean()),
        "foot_slide_mps": foot_slide_speed(playback.feet_pos, playback.contacts, fps),
        "mean_base_height_m": float(playback.base_pos[:, 2].mean()),
    }
    if reference_contacts is not None:
        summary["contact_match"] = float((playback.contacts == reference_contacts).all(axis=1).mean())
    return summary


def flags(summary: dict) -> list[str]:
    """What makes a replay untrustworthy: ``fell``, ``slides``, ``velocity_mismatch`` (its forward velocity does not
    follow the recorded one: correlation below ``MIN_FORWARD_CORRELATION``), ``pitch_mismatch`` (its pitch rate does
    not follow the recorded gyro: correlation below ``MIN_PITCH_RATE_CORRELATION``), ``roll_mismatch`` (its roll rate
    runs against the gyro: correlation below ``MIN_ROLL_RATE_CORRELATION``), ``heading_drift`` (its mean yaw rate is
    more than ``MAX_YAW_RATE_DRIFT`` from the recorded one). Lateral velocity is reported, not flagged: the onboard
    estimate of it is too weak a signal (docs/datasets.md)."""
    found = []
    if summary.get("fell"):
        found.append("fell")
    if summary.get("foot_slide_mps", 0.0) > SLIDE_FLAG_SPEED:
        found.append("slides")
    if summary.get("forward_correlation", 1.0) < MIN_FORWARD_CORRELATION:
        found.append(VELOCITY_MISMATCH)
    if summary.get("pitch_rate_correlation", 1.0) < MIN_PITCH_RATE_CORRELATION:
        found.append(PITCH_MISMATCH)
    if summary.get("roll_rate_correlation", 1.0) < MIN_ROLL_RATE_CORRELATION:
        found.append(ROLL_MISMATCH)
    if abs(summary.get("simulated_yaw_rate", 0.0) - summary.get("recorded_yaw_rate", 0.0)) > MAX_YAW_RATE_DRIFT:
        found.append(HEADING_DRIFT)
    return found


def reference_summary(morphology, kinematics, frames, fps: float) -> dict:
    """Checks of a reference motion on its own robot, without physics: joint-limit violations, feet below the
    floor, feet sliding while in contact."""
    from ..canonical import LEGS, field_columns
    from .kinematics import feet_in_world

    joint_pos = frames[field_columns("joint_pos", morphology.canonical_joints)].to_numpy()
    lower = np.array([j.lower for j in morphology.joints])
    upper = np.array([j.upper for j in morphology.joints])
    excess = np.maximum(lower - joint_pos, 0) + np.maximum(joint_pos - upper, 0)
    feet = feet_in_world(
        frames[field_columns("base_pos")].to_numpy(),
        frames[field_columns("base_quat")].to_numpy(),
        kinematics.feet_trajectory(joint_pos),
    )
    contacts = frames[[f"contact_{leg}" for leg in LEGS]].to_numpy()
    depth = np.maximum(morphology.foot_radius - feet[..., 2], 0.0)
    return {
        "joint_limit_violations": int((excess > 0).sum()),
        "joint_limit_excess_max_rad": float(excess.max()),
        "foot_depth_max_m": float(depth.max()),
        "foot_slide_mps": foot_slide_speed(feet, contacts, fps),
    }
