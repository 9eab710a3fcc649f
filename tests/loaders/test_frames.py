"""The conversion every loader shares (``loaders/frames.py``): numbers only, at least two frames, a frame rate in range."""

from __future__ import annotations

import re

import numpy as np
import pytest

from robomimic_xfer.errors import BadInputError
from robomimic_xfer.loaders.card import load_card
from robomimic_xfer.loaders.frames import motion_from_frames
from robomimic_xfer.motion import Provenance


def _motion(matrix, fps: float = 50.0):
    return motion_from_frames(load_card("utokyo_saytap"), matrix, fps=fps, label="x", where="shard, episode 0",
                              provenance=Provenance(source_file="shard", source_episode="0"), vector_name="state")


@pytest.mark.parametrize(("matrix", "message"), [
    (np.ones((3, 30), dtype=bool), "state holds boolean values, expected numbers"),  # an RLDS tf.bool feature
    (np.full((3, 30), b"0.5", dtype=object), "state holds non-numeric values, expected numbers"),  # a tf.string one
    (np.zeros((1, 30)), "a single step (a pose, not a motion), expected at least 2"),
])
def test_a_frame_matrix_of_booleans_text_or_one_frame_is_refused(matrix, message):
    with pytest.raises(BadInputError, match=re.escape(f"shard, episode 0: {message}")):
        _motion(matrix)


@pytest.mark.parametrize("fps", [0.0, -0.0, 0.5, float("inf"), float("nan")])
def test_a_frame_rate_outside_the_range_is_refused_without_dividing_by_it(fps):
    with pytest.raises(BadInputError, match=r"frames per second, expected 1-2000"):
        _motion(np.zeros((3, 30)), fps)
