"""The evaluation metrics: each a function of recorded arrays, hand-checkable, and ``METRICS``, their catalogue
(key, unit, which way is better) that the leaderboard tables and docs/metrics.md follow.

Arrays have a leading rollout axis R and a frame axis T; every mean is over rollouts and frames unless said.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..retarget.quality import foot_slide_speed
from ..robots.fall import fallen, first_fall
from ..sim.pca import MotionPCA, motion_features
from ..sim.reference import Reference
from ..sim.rewards import orientation_error
from .dtw import dtw_distance
from .recording import Rollouts

GRAVITY = 9.81
MIN_TRANSPORT_DISTANCE_M = 0.05  # below this the cost of transport is undefined (None)


@dataclass(frozen=True)
class Metric:
    key: str
    label: str  # column header in leaderboard tables
    unit: str
    better: str | None  # "lower", "higher", or None (context, never bold)
    digits: int  # decimals in tables
    percent: bool = False  # a fraction shown as a percentage


METRICS = (
    Metric("joint_rmse_rad", "joint RMSE", "rad", "lower", 3),
    Metric("orientation_error_rad", "orient. err", "rad", "lower", 3),
    Metric("base_lin_vel_error_mps", "lin. vel err", "m/s", "lower", 3),
    Metric("base_ang_vel_error_radps", "ang. vel err", "rad/s", "lower", 2),
    Metric("contact_match", "contact match", "%", "higher", 1, percent=True),
    Metric("nonfoot_contact_fraction", "non-foot", "%", "lower", 1, percent=True),
    Metric("nonfoot_contact_events", "non-foot events", "per rollout", "lower", 1),
    Metric("foot_slide_mps", "foot slide", "m/s", "lower", 3),
    Metric("joint_limit_violation_fraction", "limit viol.", "%", "lower", 1, percent=True),
    Metric("falls", "falls", "rollouts", "lower", 0),
    Metric("completed_fraction", "completed", "%", "higher", 1, percent=True),
    Metric("torque_rms_nm", "torque RMS", "N m", "lower", 3),
    Metric("torque_peak_nm", "torque peak", "N m", "lower", 2),
    Metric("torque_saturation_fraction", "saturated", "%", "lower", 1, percent=True),
    Metric("energy_j", "energy", "J", "lower", 1),
    Metric("cost_of_transport", "CoT", "", "lower", 2),
    Metric("forward_mps", "fwd", "m/s", None, 3),
    Metric("reference_forward_mps", "ref fwd", "m/s", None, 3),
    Metric("pca_distance", "PCA dist", "", "lower", 2),
    Metric("dtw_joint_rad", "DTW", "rad", "lower", 3),
    Metric("reward", "reward", "per step", "higher", 3),
)
METRIC_BY_KEY = {metric.key: metric for metric in METRICS}
TRACKING = ("joint_rmse_rad", "contact_match", "dtw_joint_rad")  # how well a rollout follows its reference


def worse_than(metrics: dict, baseline: dict, keys: tuple[str, ...] = TRACKING) -> list[str]:
    """The ``keys`` on which ``metrics`` is worse than ``baseline``, by each metric's own direction."""
    worse = []
    for key in keys:
        value, reference = metrics.get(key), baseline.get(key)
        if value is None or reference is None:
            continue
        if (value > reference) if METRIC_BY_KEY[key].better == "lower" else (value < reference):
            worse.append(key)
    return worse


def joint_rmse(joint_pos: np.ndarray, joint_pos_ref: np.ndarray) -> float:
    """RMS over rollouts, frames and joints of the joint-angle error (rad)."""
    return float(np.sqrt(np.mean(np.square(joint_pos - joint_pos_ref))))


def mean_orientation_error(quat: np.ndarray, quat_ref: np.ndarray) -> float:
    """Mean angle (rad) of the rotation between the base orientation and the reference's."""
    return float(orientation_error(quat, np.broadcast_to(quat_ref, quat.shape)).mean())


def velocity_error(velocity: np.ndarray, velocity_ref: np.ndarray) -> float:
    """Mean norm of the difference of two (..., 3) velocities."""
    return float(np.linalg.norm(velocity - velocity_ref, axis=-1).mean())


def contact_match(contacts: np.ndarray, contacts_ref: np.ndarray) -> float:
    """Fraction of frames on which all four feet's contacts equal the reference's."""
    return float(np.all(contacts == contacts_ref, axis=-1).mean())


def contact_events(flags: np.ndarray) -> float:
    """Mean number per rollout of onsets (False to True, or True on the first frame) of an (R, T) flag."""
    onsets = flags[:, :1].sum() + (flags[:, 1:] & ~flags[:, :-1]).sum()
    return float(onsets / len(flags))


def joint_limit_violation_fraction(joint_pos: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> float:
    """Fraction of frames with at least one joint outside its limits."""
    return float(((joint_pos < lower) | (joint_pos > upper)).any(axis=-1).mean())


def mechanical_energy(torque: np.ndarray, joint_vel: np.ndarray, dt: float) -> np.ndarray:
    """(R,) J: the integral of sum_j |tau_j qdot_j| over time, positive and negative work both counted."""
    return np.abs(torque * joint_vel).sum(axis=(1, 2)) * dt


def cost_of_transport(energy: np.ndarray, mass: float, distance: np.ndarray) -> float | None:
    """Mean over rollouts of E / (m g d); None when a rollout travels less than ``MIN_TRANSPORT_DISTANCE_M``."""
    if np.any(distance < MIN_TRANSPORT_DISTANCE_M):
        return None
    return float(np.mean(energy / (mass * GRAVITY * distance)))


def pca_distance(pca: MotionPCA | None, features: np.ndarray, features_ref: np.ndarray) -> float | None:
    """Mean distance in PCA space between the (R, T, F) features' non-overlapping k-frame windows and the
    reference's (T, F) windows over the same frames; None without a PCA or for a motion shorter than one window."""
    if pca is None or features.shape[1] < pca.window:
        return None
    k = pca.window
    windows = features.shape[1] // k
    sample = features[:, : windows * k].reshape(len(features) * windows, k, -1)
    reference = np.tile(features_ref[: windows * k].reshape(windows, k, -1), (len(features), 1, 1))
    return float(np.linalg.norm(pca.project(sample) - pca.project(reference), axis=-1).mean())


def fall_frames(rollouts: Rollouts, morphology, protocol) -> np.ndarray:
    """(R,) each rollout's first fallen frame under the protocol's fall thresholds, or T where it never fell."""
    return first_fall(fallen(rollouts.base_pos[..., 2], rollouts.base_quat, morphology.standing_base_height,
                             protocol.fall_height_fraction, protocol.fall_tilt_rad))


def compute_metrics(rollouts: Rollouts, reference: Reference, morphology, pca: MotionPCA | None, protocol) -> dict:
    """Every metric of ``METRICS`` (and each reward term's mean, ``reward_<term>``) from recorded rollouts."""
    frames = rollouts.frames
    ref_joint, ref_quat = reference.joint_pos[:frames], reference.base_quat[:frames]
    lower = np.array([joint.lower for joint in morphology.joints])
    upper = np.array([joint.upper for joint in morphology.joints])
    torque_limit = np.array([joint.torque_limit for joint in morphology.joints])
    falls = fall_frames(rollouts, morphology, protocol)
    energy = mechanical_energy(rollouts.torque, rollouts.torque_joint_vel, rollouts.physics_dt)
    distance = np.linalg.norm(rollouts.base_pos[:, -1, :2] - rollouts.base_pos[:, 0, :2], axis=-1)
    features = motion_features(rollouts.base_quat, rollouts.joint_pos, rollouts.base_vel[..., :3], rollouts.base_vel[..., 3:])
    features_ref = motion_features(ref_quat, ref_joint, reference.base_lin_vel[:frames], reference.base_ang_vel[:frames])
    metrics = {
        "joint_rmse_rad": joint_rmse(rollouts.joint_pos, ref_joint),
        "orientation_error_rad": mean_orientation_error(rollouts.base_quat, ref_quat),
        "base_lin_vel_error_mps": velocity_error(rollouts.base_vel[..., :3], reference.base_lin_vel[:frames]),
        "base_ang_vel_error_radps": velocity_error(rollouts.base_vel[..., 3:], reference.base_ang_vel[:frames]),
        "contact_match": contact_match(rollouts.contacts, reference.contacts[:frames]),
        "nonfoot_contact_fraction": float(rollouts.nonfoot.mean()),
        "nonfoot_contact_events": contact_events(rollouts.nonfoot),
        "foot_slide_mps": float(np.mean([foot_slide_speed(feet, contacts, rollouts.fps)
                                         for feet, contacts in zip(rollouts.feet_pos, rollouts.contacts)])),
        "joint_limit_violation_fraction": joint_limit_violation_fraction(rollouts.joint_pos, lower, upper),
        "falls": int((falls < frames).sum()),
        "completed_fraction": float(np.mean(falls / frames)),
        "torque_rms_nm": float(np.sqrt(np.mean(np.square(rollouts.torque)))),
        "torque_peak_nm": float(np.abs(rollouts.torque).max()),
        "torque_saturation_fraction": float((np.abs(rollouts.torque) >= torque_limit - 1e-9).mean()),
        "energy_j": float(energy.mean()),
        "cost_of_transport": cost_of_transport(energy, morphology.total_mass, distance),
        "forward_mps": float(rollouts.base_vel[..., 0].mean()),
        "reference_forward_mps": float(reference.base_lin_vel[:frames, 0].mean()),
        "pca_distance": pca_distance(pca, features, features_ref),
        "dtw_joint_rad": float(np.mean([dtw_distance(joints, ref_joint) for joints in rollouts.joint_pos])),
        "reward": float(rollouts.rewards["reward"].mean()),
    }
    metrics |= {f"reward_{name}": float(value.mean()) for name, value in rollouts.rewards.items() if name != "reward"}
    return metrics
