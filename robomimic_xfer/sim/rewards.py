"""Reward terms on batches (every argument has a leading env axis): the paper's (eqs. 4-6) with Opt-Mimic's sigmas,
and the error kernels the faithful task uses instead.

Each term is exp(-e^2 / (2 sigma^2)) of an error e, except foot contact. The joint error is the paper's norm over
all joints (``norm``) or their root mean square (``rms``, the same scale for any number of joints). Foot contact is
1 when every foot's contact matches the reference, else 0 (``all``, the paper's), or the fraction of feet that
match (``per_foot``). The total is the weighted sum r = w_o r_o + w_j r_j + w_f r_f + w_a r_a + w_t r_t.
"""

from __future__ import annotations

import numpy as np

JOINT_ERRORS = ("norm", "rms")  # how the per-joint errors become the joint term's one error
FOOT_CONTACT_KERNELS = ("all", "per_foot")  # how the four feet's matches become the foot-contact term


def gaussian(error: np.ndarray, sigma: float) -> np.ndarray:
    return np.exp(-np.square(error) / (2.0 * sigma**2))


def orientation_error(quat: np.ndarray, quat_ref: np.ndarray) -> np.ndarray:
    """Angle (rad) of the rotation between two (w, x, y, z) quaternions: the angle of R(q)^T R(q_ref)."""
    dot = np.abs(np.sum(quat * quat_ref, axis=-1)) / (np.linalg.norm(quat, axis=-1) * np.linalg.norm(quat_ref, axis=-1))
    return 2.0 * np.arccos(np.clip(dot, 0.0, 1.0))


def joint_error(joint_pos: np.ndarray, joint_pos_ref: np.ndarray, kind: str = "norm") -> np.ndarray:
    """(envs,) rad: the norm (``norm``) or the root mean square (``rms``) of the joint angle errors."""
    squared = np.square(joint_pos - joint_pos_ref)
    if kind == "norm":
        return np.sqrt(squared.sum(axis=-1))
    if kind == "rms":
        return np.sqrt(squared.mean(axis=-1))
    raise ValueError(f"joint error {kind!r}: expected one of {', '.join(JOINT_ERRORS)}")


def foot_contact_reward(contacts: np.ndarray, contacts_ref: np.ndarray, kind: str = "all") -> np.ndarray:
    """(envs,) in [0, 1]: all four feet match (``all``), or the fraction that match (``per_foot``)."""
    match = contacts == contacts_ref
    if kind == "all":
        return np.all(match, axis=-1).astype(np.float64)
    if kind == "per_foot":
        return match.mean(axis=-1)
    raise ValueError(f"foot contact {kind!r}: expected one of {', '.join(FOOT_CONTACT_KERNELS)}")


def reward_terms(
    *,
    quat: np.ndarray,
    quat_ref: np.ndarray,
    joint_pos: np.ndarray,
    joint_pos_ref: np.ndarray,
    contacts: np.ndarray,
    contacts_ref: np.ndarray,
    action: np.ndarray,
    previous_action: np.ndarray,
    first_step: np.ndarray,
    max_torque: np.ndarray,
    sigmas: dict[str, float],
    joint_error_kind: str = "norm",
    foot_contact_kind: str = "all",
) -> dict[str, np.ndarray]:
    """The five terms, each (envs,) in [0, 1]."""
    action_change = np.where(first_step, 0.0, np.linalg.norm(action - previous_action, axis=-1))
    return {
        "orientation": gaussian(orientation_error(quat, quat_ref), sigmas["orientation"]),
        "joints": gaussian(joint_error(joint_pos, joint_pos_ref, joint_error_kind), sigmas["joints"]),
        "foot_contact": foot_contact_reward(contacts, contacts_ref, foot_contact_kind),
        "action_difference": gaussian(action_change, sigmas["action_difference"]),
        "max_torque": gaussian(max_torque, sigmas["max_torque"]),
    }


def total_reward(terms: dict[str, np.ndarray], weights: dict[str, float]) -> np.ndarray:
    return sum(weights[name] * value for name, value in terms.items() if name in weights)
