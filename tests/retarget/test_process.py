"""Processing: the open-loop Go1 replay moves like the recorded Go1, and is stored with its provenance."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from robomimic_xfer.canonical import LEGS
from robomimic_xfer.errors import XferError
from robomimic_xfer.retarget.ik import leg_length
from robomimic_xfer.retarget.pipeline import processed_motion, retarget_many, source_replay
from robomimic_xfer.retarget.playback import Playback
from robomimic_xfer.retarget.quality import MIN_FORWARD_CORRELATION, MIN_PITCH_RATE_CORRELATION, flags, replay_agreement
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


@pytest.mark.parametrize("label", ["trot forward slowly", "trot backward slowly", "bound forward slowly"])
def test_every_replay_pitches_with_the_recorded_gyro(processed_store, label):
    """The gyro measures pitch rate directly: the bound's replay follows it as the trots' do (docs/retarget.md)."""
    assert by_label(processed_store, label).quality["pitch_rate_correlation"] > 0.6


def test_replay_agreement_compares_the_recorded_gyro_with_the_simulated_pitch_rate():
    fps, frames = 50.0, 200
    t = np.arange(frames) / fps
    pitch_rate = np.sin(2 * np.pi * 2.0 * t)
    recorded = pd.DataFrame({"base_lin_vel_x": 0.3 + 0.1 * pitch_rate, "base_ang_vel_y": pitch_rate})
    def playback(pitch: np.ndarray) -> Playback:
        zeros = np.zeros((frames, 3))
        return Playback(base_pos=zeros, base_quat=np.tile([1.0, 0, 0, 0], (frames, 1)), base_lin_vel=zeros + [0.3, 0, 0],
                        base_ang_vel=np.stack([0 * pitch, pitch, 0 * pitch], axis=1), joint_pos=np.zeros((frames, 8)),
                        feet_pos=np.zeros((frames, 4, 3)), contacts=np.ones((frames, 4), bool), nonfoot=np.zeros(frames, bool),
                        standing_height=0.25)
    in_phase, opposed = replay_agreement(recorded, playback(pitch_rate), fps), replay_agreement(recorded, playback(-pitch_rate), fps)
    assert in_phase["pitch_rate_correlation"] > 0.95 and opposed["pitch_rate_correlation"] < -0.95
    assert in_phase["forward_correlation"] == 0.0  # a constant simulated speed correlates with nothing
    assert in_phase["simulated_forward_mps"] == pytest.approx(0.3) and in_phase["recorded_forward_mps"] == pytest.approx(0.3, abs=0.01)
    assert replay_agreement(recorded[["base_lin_vel_x"]], playback(pitch_rate), fps).keys() == {
        "recorded_forward_mps", "simulated_forward_mps", "forward_correlation"}  # no gyro recorded: no pitch figure


def test_retargeted_motions_carry_their_source_replay(work_store):
    bound = by_label(work_store, "bound forward slowly")
    (solo8,) = retarget_many(work_store, "solo8", "mask", [bound.motion_id])
    replay = source_replay(work_store, solo8.motion_id)
    assert replay["motion_id"] == bound.motion_id and replay["flags"] == ["velocity_mismatch"]
    assert replay["forward_correlation"] == bound.quality["forward_correlation"]
    assert replay["pitch_rate_correlation"] == bound.quality["pitch_rate_correlation"]
    legs = leg_length(load_morphology("solo8")) / leg_length(load_morphology("go1"))
    assert replay["scaled_forward_mps"] == pytest.approx(legs * bound.quality["recorded_forward_mps"])
    assert 0.7 < legs < 0.8  # Solo8's legs are shorter than the Go1's
    assert source_replay(work_store, bound.provenance.parent_id) is None  # a raw motion has no replay


def test_velocity_and_pitch_mismatch_are_flagged_from_the_correlations():
    assert flags({"forward_correlation": 0.49}) == ["velocity_mismatch"]
    assert flags({"forward_correlation": 0.5, "foot_slide_mps": 0.2}) == ["slides"]
    assert flags({"forward_correlation": 0.9, "pitch_rate_correlation": MIN_PITCH_RATE_CORRELATION - 0.01}) == ["pitch_mismatch"]
    assert flags({"forward_correlation": 0.9, "pitch_rate_correlation": MIN_PITCH_RATE_CORRELATION}) == []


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
    from robomimic_xfer.retarget.quality import playback_summary

    frames = 10
    fallen = Playback(
        base_pos=np.tile([0.0, 0.0, 0.05], (frames, 1)),
        base_quat=np.tile([1.0, 0.0, 0.0, 0.0], (frames, 1)),
        base_lin_vel=np.zeros((frames, 3)),
        base_ang_vel=np.zeros((frames, 3)),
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
