"""Motion samplers and the motion library, on constructed errors and references."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from robomimic_xfer.errors import XferError
from robomimic_xfer.sim.library import MotionLibrary
from robomimic_xfer.sim.motion_sampling import INITIAL_ERROR_RAD, MOTION_SAMPLERS, MotionSampler
from robomimic_xfer.sim.reference import Reference


def sampler(kind: str, motions: int = 3, seed: int = 0) -> MotionSampler:
    return MotionSampler(motions, kind, uniform_share=0.2, smoothing=0.5, rng=np.random.default_rng(seed))


@pytest.mark.parametrize("kind", MOTION_SAMPLERS)
def test_every_sampler_starts_uniform_and_draws_by_its_probabilities(kind):
    chosen = sampler(kind)
    np.testing.assert_allclose(chosen.probabilities, 1 / 3)
    chosen.errors[:] = [0.1, 0.3, 0.6]
    draws = np.bincount(chosen.sample(30000), minlength=3) / 30000
    np.testing.assert_allclose(draws, chosen.probabilities, atol=0.01)


def test_tracking_error_weights_the_worst_tracked_motion_most():
    chosen, uniform = sampler("tracking_error"), sampler("uniform")
    for each in (chosen, uniform):  # two steps on motion 2 tracked badly (0.5 rad), one copy each on motions 0 and 1
        for _ in range(2):
            each.observe(np.array([0, 1, 2, 2]), np.array([0.1, 0.1, 0.4, 0.6]))
    # the running mean moves half way (smoothing 0.5) towards each step's mean over the motion's copies
    np.testing.assert_allclose(chosen.errors, [0.1, 0.1, INITIAL_ERROR_RAD + 0.75 * (0.5 - INITIAL_ERROR_RAD)])
    expected = 0.2 / 3 + 0.8 * chosen.errors / chosen.errors.sum()
    np.testing.assert_allclose(chosen.probabilities, expected)
    assert chosen.probabilities[2] > 0.5 > chosen.probabilities[0]
    np.testing.assert_allclose(uniform.probabilities, 1 / 3)  # uniform ignores the errors it sees


def test_one_motion_draws_it_without_using_the_generator():
    one = sampler("tracking_error", motions=1)
    state = one.rng.bit_generator.state
    assert one.sample(5).tolist() == [0] * 5 and one.rng.bit_generator.state == state
    with pytest.raises(ValueError, match="expected one of uniform, tracking_error"):
        sampler("hardest")


def reference(motion_id: str, frames: int, offset: float = 0.0, fps: float = 50.0, dof: int = 8) -> Reference:
    joints = offset + np.arange(frames)[:, None] * np.ones(dof)
    quat = np.tile([1.0, 0, 0, 0], (frames, 1))
    return Reference(motion_id, fps, joints, np.zeros((frames, dof)), np.zeros((frames, 3)), quat,
                     np.zeros((frames, 3)), np.zeros((frames, 3)), np.arange(frames)[:, None] % 2 == np.zeros((frames, 4)))


def test_library_pads_shorter_motions_with_their_last_frame():
    library = MotionLibrary.of([reference("a", 4), reference("b", 6, offset=100)])
    assert library.motion_ids == ("a", "b") and library.lengths.tolist() == [4, 6] and library.joint_pos.shape == (2, 6, 8)
    assert library.joint_pos[0, :, 0].tolist() == [0, 1, 2, 3, 3, 3] and library.joint_pos[1, 5, 0] == 105
    assert library.contacts.dtype == bool and MotionLibrary.of(reference("c", 3)).motions == 1
    with pytest.raises(XferError, match="differ in frame rate"):
        MotionLibrary.of([reference("a", 4), reference("b", 4, fps=30)])
    with pytest.raises(XferError, match="at least one reference"):
        MotionLibrary.of([])


def test_reference_fields_are_all_padded():
    fields = {field.name for field in dataclasses.fields(Reference)} - {"motion_id", "fps"}
    library = MotionLibrary.of([reference("a", 2), reference("b", 5)])
    assert all(getattr(library, name).shape[:2] == (2, 5) for name in fields)
