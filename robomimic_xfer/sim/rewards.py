"""Reward terms of the paper (eqs. 4-6) with Opt-Mimic's sigmas, on batches: every argument has a leading env axis.

Each term is exp(-e^2 / (2 sigma^2)) of an error e, except foot contact: 1 when every foot's contact matches the
reference, else 0. The total is the weighted sum r = w_o r_o + w_j r_j + w_f r_f + w_a r_a + w_t r_t.
"""

from __future__ import annotations

import numpy as np


def gaussian(error: np.ndarray, sigma: float) -> np.ndarray:
    return np.exp(-np.square(error) / (2.0 * sigma**2))


def orientation_error(quat: np.ndarray, quat_ref: np.ndarray) -> np.ndarray:
    """Angle (rad) of the rotation between two (w, x, y, z) quaternions: the angle of R(q)^T R(q_ref)."""
    dot = np.abs(np.sum(quat * quat_ref, axis=-1)) / (np.linalg.norm(quat, axis=-1) * np.linalg.norm(quat_ref, axis=-1))
    return 2.0 * np.arccos(np.clip(dot, 0.0, 1.0))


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
) -> dict[str, np.ndarray]:
    """The five terms, each (envs,) in [0, 1]."""
    action_change = np.where(first_step, 0.0, np.linalg.norm(action - previous_action, axis=-1))
    return {
        "orientation": gaussian(orientation_error(quat, quat_ref), sigmas["orientation"]),
        "joints": gaussian(np.linalg.norm(joint_pos - joint_pos_ref, axis=-1), sigmas["joints"]),
        "foot_contact": np.all(contacts == contacts_ref, axis=-1).astype(np.float64),
        "action_difference": gaussian(action_change, sigmas["action_difference"]),
        "max_torque": gaussian(max_torque, sigmas["max_torque"]),
    }


def total_reward(terms: dict[str, np.ndarray], weights: dict[str, float]) -> np.ndarray:
    return sum(weights[name] * value for name, value in terms.items() if name in weights)
