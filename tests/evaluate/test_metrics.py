"""Each metric against values computed by hand on small constructed trajectories."""

from __future__ import annotations

import numpy as np
import pytest

from robomimic_xfer.evaluate import metrics
from robomimic_xfer.evaluate.dtw import dtw_distance
from robomimic_xfer.robots import fall
from robomimic_xfer.sim.pca import MotionPCA


def test_joint_rmse_is_the_rms_over_everything():
    sample = np.zeros((2, 2, 2))
    reference = np.array([[3.0, 0.0], [0.0, 4.0]])
    # errors squared: 9, 0, 0, 16 in each rollout -> mean 6.25 -> 2.5
    assert metrics.joint_rmse(sample, reference) == pytest.approx(2.5)


def test_orientation_error_of_a_yaw_rotation():
    angle = 0.3
    quat = np.array([[[np.cos(angle / 2), 0.0, 0.0, np.sin(angle / 2)], [1.0, 0.0, 0.0, 0.0]]])
    reference = np.array([[1.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]])
    assert metrics.mean_orientation_error(quat, reference) == pytest.approx(angle / 2)


def test_velocity_error_is_the_mean_norm():
    sample = np.array([[[3.0, 4.0, 0.0], [0.0, 0.0, 0.0]]])
    assert metrics.velocity_error(sample, np.zeros((2, 3))) == pytest.approx(2.5)


def test_contact_match_needs_all_four_feet():
    reference = np.array([[1, 0, 0, 1], [1, 1, 1, 1], [0, 1, 1, 0], [1, 1, 1, 1]], dtype=bool)
    sample = reference.copy()
    sample[1, 2] = False  # one foot wrong on frame 1
    assert metrics.contact_match(sample[None], reference) == pytest.approx(0.75)


def test_contact_events_count_onsets_per_rollout():
    flags = np.array([[True, True, False, True], [False, False, False, False]])
    # rollout 0: onset on frame 0 and frame 3 -> 2; rollout 1: none -> mean 1.0
    assert metrics.contact_events(flags) == pytest.approx(1.0)


def test_joint_limit_violations_count_frames_with_any_joint_out():
    joints = np.array([[[0.0, 0.0], [1.5, 0.0], [0.0, -2.0], [1.5, -2.0]]])
    assert metrics.joint_limit_violation_fraction(joints, np.array([-1.0, -1.0]), np.array([1.0, 1.0])) == pytest.approx(0.75)


def test_tilt_of_a_roll_rotation():
    roll = 0.7
    quat = np.array([np.cos(roll / 2), np.sin(roll / 2), 0.0, 0.0])
    assert fall.tilt(quat) == pytest.approx(roll)
    assert fall.tilt(np.array([np.cos(0.5), 0.0, 0.0, np.sin(0.5)])) == pytest.approx(0.0, abs=1e-7)  # yaw is no tilt


def test_a_fall_is_a_low_base_or_a_tilt_and_the_first_one_is_found():
    height = np.array([[0.3, 0.3, 0.1, 0.3], [0.3, 0.3, 0.3, 0.3], [0.3, 0.3, 0.3, 0.3]])
    quat = np.tile([1.0, 0.0, 0.0, 0.0], (3, 4, 1))
    quat[2, 1] = [np.cos(0.6), np.sin(0.6), 0.0, 0.0]  # rolled 1.2 rad
    fell = fall.fallen(height, quat, standing_height=0.3, height_fraction=0.5, tilt_rad=1.0)
    assert fall.first_fall(fell).tolist() == [2, 4, 1]
    assert fall.fallen(height, None, 0.3)[2].tolist() == [False] * 4  # height alone: the tilt is not checked
    assert fall.fallen(np.array([0.149, 0.151]), None, 0.3).tolist() == [True, False]


def test_mechanical_energy_counts_negative_work_too():
    torque = np.array([[[2.0, -1.0], [2.0, 1.0]]])  # (R=1, steps=2, dof=2)
    joint_vel = np.array([[[1.0, 3.0], [-1.0, 0.0]]])
    # |2*1| + |-1*3| + |2*-1| + |1*0| = 7 W-steps, times dt 0.001
    assert metrics.mechanical_energy(torque, joint_vel, 0.001) == pytest.approx([0.007])


def test_cost_of_transport_and_its_undefined_case():
    energy = np.array([9.81, 39.24])  # J; m g = 19.62 N
    assert metrics.cost_of_transport(energy, 2.0, np.array([0.5, 1.0])) == pytest.approx(1.5)  # mean of 1 and 2
    assert metrics.cost_of_transport(energy, 2.0, np.array([0.5, 0.01])) is None


def test_pca_distance_in_projected_space():
    # a 2-frame window of 1 feature, PCA = identity on the flattened window
    pca = MotionPCA(mean=np.zeros(2), components=np.eye(2), window=2)
    reference = np.array([[0.0], [0.0], [1.0], [1.0], [5.0]])  # 2 whole windows; the last frame is left out
    sample = np.array([[[3.0], [4.0], [1.0], [1.0], [9.0]]])
    # window 0: |(3, 4) - (0, 0)| = 5; window 1: 0 -> mean 2.5
    assert metrics.pca_distance(pca, sample, reference) == pytest.approx(2.5)
    assert metrics.pca_distance(pca, sample[:, :1], reference[:1]) is None  # shorter than one window: no distance


def test_dtw_aligns_a_delayed_copy():
    reference = np.sin(np.linspace(0, 2 * np.pi, 60))[:, None] * np.ones((1, 3))
    delayed = np.vstack([reference[:1], reference[:-1]])
    unaligned = float(np.mean(np.sqrt(np.mean(np.square(delayed - reference), axis=1))))
    assert dtw_distance(reference, reference) == 0.0
    assert dtw_distance(delayed, reference) < 0.1 * unaligned
    assert dtw_distance(np.zeros((2, 1)), np.array([[1.0], [3.0]])) == pytest.approx(2.0)  # (1 + 3) / 2
    # a path may repeat frames: [0, 0, 2] against [0, 2] costs 0
    assert dtw_distance(np.array([[0.0], [0.0], [2.0]]), np.array([[0.0], [2.0]])) == 0.0
