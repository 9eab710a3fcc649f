"""Processing: the open-loop Go1 replay moves like the recorded Go1, and is stored with its provenance."""

from __future__ import annotations

import numpy as np
import pytest

from robomimic_xfer.canonical import LEGS
from robomimic_xfer.errors import XferError
from robomimic_xfer.retarget.ik import leg_length
from robomimic_xfer.retarget.pipeline import processed_motion, retarget_many, source_replay
from robomimic_xfer.retarget.quality import MIN_FORWARD_CORRELATION, flags
from robomimic_xfer.robots import load_morphology
from tests.retarget.conftest import by_label


@pytest.mark.parametrize(("label", "sign"), [("trot forward slowly", 1), ("trot backward slowly", -1)])
def test_replayed_go1_trots_like_the_recorded_one(processed_store, label, sign):
    quality = by_label(processed_store, label).quality
    assert sign * quality["simulated_forward_mps"] > 0.2
    assert quality["simulated_forward_mps"] == pytest.approx(quality["recorded_forward_mps"], abs=0.08)
    assert quality["forward_correlation"] > 0.6
    assert not quality["fell"] and quality["flags"] == []
    assert quality["nonfoot_contact_fraction"] < 0.05


def test_a_bound_is_judged_by_its_mean_speed_and_flagged_out_of_phase(processed_store):
    quality = by_label(processed_store, "bound forward slowly").quality
    assert quality["simulated_forward_mps"] == pytest.approx(quality["recorded_forward_mps"], abs=0.1)
    assert quality["forward_correlation"] < MIN_FORWARD_CORRELATION and quality["flags"] == ["velocity_mismatch"]


def test_retargeted_motions_carry_their_source_replay(work_store):
    bound = by_label(work_store, "bound forward slowly")
    (solo8,) = retarget_many(work_store, "solo8", "mask", [bound.motion_id])
    replay = source_replay(work_store, solo8.motion_id)
    assert replay["motion_id"] == bound.motion_id and replay["flags"] == ["velocity_mismatch"]
    assert replay["forward_correlation"] == bound.quality["forward_correlation"]
    legs = leg_length(load_morphology("solo8")) / leg_length(load_morphology("go1"))
    assert replay["scaled_forward_mps"] == pytest.approx(legs * bound.quality["recorded_forward_mps"])
    assert 0.7 < legs < 0.8  # Solo8's legs are shorter than the Go1's
    assert source_replay(work_store, bound.provenance.parent_id) is None  # a raw motion has no replay


def test_velocity_mismatch_is_flagged_from_the_correlation():
    assert flags({"forward_correlation": 0.49}) == ["velocity_mismatch"]
    assert flags({"forward_correlation": 0.5, "foot_slide_mps": 0.2}) == ["slides"]


def test_processed_motion_has_the_papers_38_columns_plus_base_position(processed_store):
    motion = by_label(processed_store, "trot forward slowly")
    data_columns = [c for c in motion.frames.columns if c not in ("frame", "time")]
    assert len(data_columns) == 38 + 3
    quat = motion.field("base_quat")
    np.testing.assert_allclose(np.linalg.norm(quat, axis=1), 1.0, atol=1e-9)
    contacts = motion.frames[[f"contact_{leg}" for leg in LEGS]].to_numpy()
    assert 0.5 < contacts.mean() < 0.95  # a trot: feet alternate, mostly two down
    raw = processed_store.load(motion.provenance.parent_id)
    assert raw.stage == "raw"
    np.testing.assert_array_equal(motion.field("joint_pos"), raw.field("joint_pos"))
    assert motion.provenance.params["hold_s"] == 2.0


def test_processing_again_reuses_the_stored_motion(processed_store):
    raw_id = by_label(processed_store, "trot forward slowly").provenance.parent_id
    before = len(processed_store.catalog())
    assert processed_motion(processed_store, raw_id).stage == "processed"
    assert len(processed_store.catalog()) == before


def test_a_fall_is_flagged():
    from robomimic_xfer.retarget.playback import Playback
    from robomimic_xfer.retarget.quality import flags, playback_summary

    frames = 10
    fallen = Playback(
        base_pos=np.tile([0.0, 0.0, 0.05], (frames, 1)),
        base_quat=np.tile([1.0, 0.0, 0.0, 0.0], (frames, 1)),
        base_lin_vel=np.zeros((frames, 3)),
        joint_pos=np.zeros((frames, 12)),
        feet_pos=np.zeros((frames, 4, 3)),
        contacts=np.ones((frames, 4), dtype=bool),
        nonfoot=np.zeros(frames, dtype=bool),
        standing_height=0.3,
    )
    assert flags(playback_summary(fallen, 50.0)) == ["fell"]


def test_a_robot_without_yaml_cannot_be_processed(work_store):
    from tests.conftest import shared_path

    ingest_location = shared_path("motion_imitation", "motions", "dog_pace.txt")
    from robomimic_xfer.loaders.ingest import ingest

    motion_id = ingest(str(ingest_location), work_store).added[0]
    with pytest.raises(XferError, match="its robot has no robot YAML"):
        processed_motion(work_store, motion_id)
