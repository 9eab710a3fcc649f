"""Each reward term against values computed by hand on constructed states."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robomimic_xfer.sim.pca import fit_motion_pca
from robomimic_xfer.sim.rewards import orientation_error, reward_terms, total_reward

SIGMAS = {"orientation": 0.14, "joints": 0.3, "action_difference": 0.35, "max_torque": 3.0}


def _quat_z(angle: float) -> np.ndarray:
    return np.array([math.cos(angle / 2), 0.0, 0.0, math.sin(angle / 2)])


def test_terms_match_hand_computed_values():
    terms = reward_terms(
        quat=np.array([_quat_z(0.1), _quat_z(0.0)]),
        quat_ref=np.array([_quat_z(0.0), _quat_z(0.0)]),
        joint_pos=np.array([[0.3, 0.4], [0.0, 0.0]]),
        joint_pos_ref=np.zeros((2, 2)),
        contacts=np.array([[True, False, True, False], [True, True, True, True]]),
        contacts_ref=np.array([[True, False, True, False], [True, True, True, False]]),
        action=np.array([[0.6, 0.8], [1.0, 1.0]]),
        previous_action=np.zeros((2, 2)),
        first_step=np.array([False, True]),
        max_torque=np.array([1.5, 0.0]),
        sigmas=SIGMAS,
    )
    assert terms["orientation"][0] == pytest.approx(math.exp(-0.1**2 / (2 * 0.14**2)))
    assert terms["orientation"][1] == pytest.approx(1.0)
    assert terms["joints"][0] == pytest.approx(math.exp(-0.5**2 / (2 * 0.3**2)))  # |(0.3, 0.4)| = 0.5
    np.testing.assert_array_equal(terms["foot_contact"], [1.0, 0.0])
    assert terms["action_difference"][0] == pytest.approx(math.exp(-1.0 / (2 * 0.35**2)))  # |(0.6, 0.8)| = 1
    assert terms["action_difference"][1] == 1.0  # no difference on an episode's first step
    assert terms["max_torque"][0] == pytest.approx(math.exp(-1.5**2 / (2 * 3.0**2)))
    weights = {"orientation": 0.2, "joints": 0.2, "foot_contact": 0.3, "action_difference": 0.2, "max_torque": 0.1}
    expected = sum(weights[k] * terms[k][1] for k in weights)
    assert total_reward(terms, weights)[1] == pytest.approx(expected)


def test_orientation_error_is_the_rotation_angle_whatever_the_quaternion_sign():
    assert orientation_error(_quat_z(0.7)[None], _quat_z(0.0)[None])[0] == pytest.approx(0.7)
    assert orientation_error(-_quat_z(0.7)[None], _quat_z(0.0)[None])[0] == pytest.approx(0.7)


def test_pca_reward_is_one_for_the_reference_and_falls_with_distance():
    rng = np.random.default_rng(0)
    trajectory = np.cumsum(rng.normal(size=(160, 5)), axis=0)
    pca = fit_motion_pca([trajectory], window=16, components=4)
    windows = trajectory[:160].reshape(10, 16, 5)
    np.testing.assert_allclose(pca.reward(windows, windows, sigma=1.0), 1.0)
    shifted = pca.reward(windows + 0.5, windows, sigma=1.0)
    assert (shifted < 1.0).all()
    with pytest.raises(ValueError, match="16 frames long"):
        fit_motion_pca([trajectory[:10]], window=16)


def _terms(joint_error_kind="norm", foot_contact_kind="all"):
    return reward_terms(
        quat=np.array([_quat_z(0.0)]), quat_ref=np.array([_quat_z(0.0)]),
        joint_pos=np.array([[0.3, 0.4, 0.0, 0.0]]), joint_pos_ref=np.zeros((1, 4)),
        contacts=np.array([[True, False, True, True]]), contacts_ref=np.array([[True, True, True, True]]),
        action=np.zeros((1, 4)), previous_action=np.zeros((1, 4)), first_step=np.array([True]),
        max_torque=np.array([0.0]), sigmas=SIGMAS, joint_error_kind=joint_error_kind, foot_contact_kind=foot_contact_kind,
    )


def test_rms_joint_kernel_is_the_root_mean_square_of_the_joint_errors():
    rms = math.sqrt((0.3**2 + 0.4**2) / 4)  # 0.25 rad over 4 joints
    assert _terms("rms")["joints"][0] == pytest.approx(math.exp(-rms**2 / (2 * 0.3**2)))
    assert _terms("norm")["joints"][0] == pytest.approx(math.exp(-0.5**2 / (2 * 0.3**2)))


def test_per_foot_contact_counts_the_feet_that_match():
    assert _terms(foot_contact_kind="per_foot")["foot_contact"][0] == pytest.approx(0.75)
    assert _terms(foot_contact_kind="all")["foot_contact"][0] == 0.0


def test_unknown_kernels_are_refused():
    with pytest.raises(ValueError, match="expected one of norm, rms"):
        _terms("max")
    with pytest.raises(ValueError, match="expected one of all, per_foot"):
        _terms(foot_contact_kind="most")
