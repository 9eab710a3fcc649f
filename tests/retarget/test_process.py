"""Processing: the open-loop Go1 replay moves like the recorded Go1, and is stored with its provenance."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest

from robomimic_xfer.canonical import LEGS, MIRRORED_LEGS
from robomimic_xfer.errors import XferError
from robomimic_xfer.retarget.ik import leg_length
from robomimic_xfer.retarget.pipeline import processed_motion, retarget_many, source_replay
from robomimic_xfer.retarget.playback import GyroAssist, Playback, frame_substeps, play_open_loop
from robomimic_xfer.retarget.process import ASSIST_TIME_CONSTANTS_S, process_motion
from robomimic_xfer.retarget.quality import MIN_FORWARD_CORRELATION, MIN_PITCH_RATE_CORRELATION, flags, replay_agreement
from robomimic_xfer.robots import load_morphology
from robomimic_xfer.robots.mjcf import load_sim_model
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


def test_a_replay_that_falls_is_assisted_by_the_gyro_and_then_paces_at_the_recorded_speed(processed_store):
    """The forward pace falls open loop (a pace stands on one side's feet); damping the base's rates toward the
    recorded gyro keeps it up, and its own legs then carry it at the recorded speed (open loop: +0.13 of +0.41 m/s)."""
    motion = by_label(processed_store, "move forward slowly in pacing gait")
    quality = motion.quality
    assert "fell" in quality["open_loop_flags"] and quality["assisted"] and not quality["fell"] and quality["flags"] == []
    assert quality["simulated_forward_mps"] == pytest.approx(quality["recorded_forward_mps"], abs=0.08)
    assert 0 < quality["assist_torque_ratio"] < 0.25 and quality["nonfoot_contact_fraction"] == 0.0
    assert motion.provenance.params["assist"] == {"time_constant_s": ASSIST_TIME_CONSTANTS_S[2]}  # 0.16 and 0.08 s fall


@pytest.mark.parametrize("label", ["trot forward slowly", "bound forward slowly", "move backward fast in pacing gait"])
def test_a_replay_that_stands_is_left_alone(processed_store, label):
    motion = by_label(processed_store, label)
    assert "assist" not in motion.provenance.params and "assisted" not in motion.quality


def test_the_assist_turns_a_standing_robot_with_the_gyro():
    """A Go1 standing still, its gyro reading a steady yaw rate: the assist's torque turns it, about that axis."""
    sim, frames, fps = load_sim_model("go1"), 100, 50.0
    pose = np.array([joint.standing for joint in sim.morphology.joints])
    joint_pos, joint_vel = np.tile(pose, (frames, 1)), np.zeros((frames, sim.morphology.dof))
    rates = np.tile([0.0, 0.0, 0.5], (frames, 1))
    still = play_open_loop(sim, joint_pos, joint_vel, fps, hold_s=0.5)
    turned = play_open_loop(sim, joint_pos, joint_vel, fps, hold_s=0.5, assist=GyroAssist(rates, 0.04))
    assert still.assist_torque is None and abs(still.base_ang_vel[:, 2].mean()) < 0.01
    assert turned.base_ang_vel[50:, 2].mean() > 0.05 and np.abs(turned.base_ang_vel[50:, :2]).mean() < 0.05
    assert turned.assist_torque[0, 2] > 0 and np.abs(turned.assist_torque[:, 2]).mean() > 5 * np.abs(turned.assist_torque[:, :2]).mean()
    with pytest.raises(ValueError, match="10 frames of gyro, the trajectory 100"):
        play_open_loop(sim, joint_pos, joint_vel, fps, hold_s=0.5, assist=GyroAssist(rates[:10], 0.04))


def constructed_playback(ang_vel: np.ndarray, lin_vel=(0.3, 0.0, 0.0)) -> Playback:
    frames = len(ang_vel)
    zeros = np.zeros((frames, 3))
    return Playback(base_pos=zeros, base_quat=np.tile([1.0, 0, 0, 0], (frames, 1)), base_lin_vel=zeros + lin_vel,
                    base_ang_vel=ang_vel, joint_pos=np.zeros((frames, 8)), feet_pos=np.zeros((frames, 4, 3)),
                    contacts=np.ones((frames, 4), bool), nonfoot=np.zeros(frames, bool), standing_height=0.25)


@pytest.mark.parametrize(("axis", "index"), [("roll", 0), ("pitch", 1), ("yaw", 2)])
def test_replay_agreement_compares_each_gyro_axis_with_the_simulated_rate(axis, index):
    fps, frames = 50.0, 200
    rate = np.sin(2 * np.pi * 2.0 * np.arange(frames) / fps)
    recorded = pd.DataFrame({"base_lin_vel_x": 0.3 + 0.1 * rate, "base_lin_vel_y": 0.05 + 0 * rate,
                             **{f"base_ang_vel_{c}": rate if i == index else 0.1 * np.cos(rate * 7) for i, c in enumerate("xyz")}})
    def along(signal: np.ndarray) -> np.ndarray:
        ang_vel = np.zeros((frames, 3))
        ang_vel[:, index] = signal
        return ang_vel
    in_phase = replay_agreement(recorded, constructed_playback(along(rate)), fps)
    opposed = replay_agreement(recorded, constructed_playback(along(-rate)), fps)
    assert in_phase[f"{axis}_rate_correlation"] > 0.95 and opposed[f"{axis}_rate_correlation"] < -0.95
    assert in_phase["forward_correlation"] == 0.0  # a constant simulated speed correlates with nothing
    assert in_phase["simulated_forward_mps"] == pytest.approx(0.3) and in_phase["recorded_forward_mps"] == pytest.approx(0.3, abs=0.01)
    assert in_phase["recorded_lateral_mps"] == pytest.approx(0.05) and in_phase["simulated_lateral_mps"] == 0.0
    assert replay_agreement(recorded[["base_lin_vel_x"]], constructed_playback(along(rate)), fps).keys() == {
        "recorded_forward_mps", "simulated_forward_mps", "forward_correlation"}  # no gyro recorded: no rate figures


def test_a_replay_that_turns_where_the_record_does_not_drifts_in_heading():
    fps, frames = 50.0, 200
    recorded = pd.DataFrame({f"base_ang_vel_{c}": np.zeros(frames) for c in "xyz"})
    turning = np.zeros((frames, 3))
    turning[:, 2] = 0.15  # rad/s: 30 degrees over the 3.5 s after the first second
    agreement = replay_agreement(recorded, constructed_playback(turning), fps)
    assert agreement["simulated_yaw_rate"] == pytest.approx(0.15) and agreement["recorded_yaw_rate"] == 0.0
    yaw_rates = ("recorded_yaw_rate", "simulated_yaw_rate")  # (constant rates correlate with nothing: other flags)
    assert flags({key: agreement[key] for key in yaw_rates}) == ["heading_drift"]
    assert flags({key: replay_agreement(recorded, constructed_playback(turning / 2), fps)[key] for key in yaw_rates}) == []


@pytest.mark.parametrize("label", ["move backward slowly in pacing gait", "move backward fast in pacing gait"])
def test_the_cards_leg_order_rolls_with_the_recorded_gyro_and_its_mirror_against_it(processed_store, label):
    """The card reads FL, FR, RL, RR (Unitree's SDK orders its motors FR, FL, RR, RL): replayed with the card's
    order, the real backward paces roll with the recorded gyro; with left and right swapped, against it."""
    processed = by_label(processed_store, label)
    raw = processed_store.load(processed.provenance.parent_id)
    columns = {c: c[:-6] + MIRRORED_LEGS[c[-6:-4]] + c[-4:] for c in raw.frames.columns if c.startswith("joint_")}
    swapped = dataclasses.replace(raw, frames=raw.frames.rename(columns=columns)[list(raw.frames.columns)])
    swapped_replay = process_motion(swapped, load_sim_model("go1"), assist=False).quality  # the gyro is the evidence
    assert processed.quality["roll_rate_correlation"] > 0.3 and "roll_mismatch" not in processed.quality["flags"]
    assert swapped_replay["roll_rate_correlation"] < -0.3 and "roll_mismatch" in swapped_replay["flags"]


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


def test_velocity_pitch_and_roll_mismatch_are_flagged_from_the_correlations():
    assert flags({"forward_correlation": 0.49}) == ["velocity_mismatch"]
    assert flags({"forward_correlation": 0.5, "foot_slide_mps": 0.2}) == ["slides"]
    assert flags({"forward_correlation": 0.9, "pitch_rate_correlation": MIN_PITCH_RATE_CORRELATION - 0.01}) == ["pitch_mismatch"]
    assert flags({"forward_correlation": 0.9, "pitch_rate_correlation": MIN_PITCH_RATE_CORRELATION}) == []
    assert flags({"forward_correlation": 0.9, "roll_rate_correlation": -0.01}) == ["roll_mismatch"]
    assert flags({"forward_correlation": 0.9, "roll_rate_correlation": 0.0}) == []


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


def test_a_robot_without_yaml_cannot_be_processed(store, tmp_path):
    """Motions of a robot no robot YAML describes (here the bundled sample read by a card naming another robot) are
    refused by name, and left out when every raw motion is processed."""
    import yaml

    from robomimic_xfer.loaders.card import CARDS_DIR
    from robomimic_xfer.loaders.ingest import ingest
    from robomimic_xfer.retarget.pipeline import process_many
    from tests.conftest import LEROBOT_SAMPLE

    card = yaml.safe_load((CARDS_DIR / "utokyo_saytap.yaml").read_text()) | {"name": "saytap_on_aliengo", "robot": "aliengo"}
    (tmp_path / "saytap_on_aliengo.yaml").write_text(yaml.safe_dump(card))
    motion_id = ingest(str(LEROBOT_SAMPLE), store, dataset=str(tmp_path / "saytap_on_aliengo.yaml")).added[0]
    assert store.row(motion_id)["robot"] == "aliengo"
    with pytest.raises(XferError, match="its robot has no robot YAML to replay it on \\(robot 'aliengo'\\)"):
        processed_motion(store, motion_id)
    assert process_many(store, None) == []


def test_pose_velocities_are_the_base_frame_velocities_of_a_base_path():
    """A base moving forward along its heading at 0.5 m/s while turning at 0.4 rad/s and rolling at 0.3 rad/s."""
    from robomimic_xfer.quaternion import quat_multiply
    from robomimic_xfer.retarget.process import pose_velocities

    fps, yaw_rate, roll_rate, speed = 50.0, 0.4, 0.3, 0.5
    time = np.arange(100) / fps
    yaw, roll = yaw_rate * time, roll_rate * time
    heading = np.stack([np.cos(yaw / 2), 0 * yaw, 0 * yaw, np.sin(yaw / 2)], axis=1)
    tilt = np.stack([np.cos(roll / 2), np.sin(roll / 2), 0 * roll, 0 * roll], axis=1)
    quat = quat_multiply(heading, tilt)  # turn about the world's z, then roll about the base's own x
    position = np.stack([speed * np.sin(yaw) / yaw_rate, speed * (1 - np.cos(yaw)) / yaw_rate, 0 * yaw], axis=1)
    linear, angular = pose_velocities(position, quat, fps)
    inner = slice(1, -1)  # central differences; the ends are one-sided
    np.testing.assert_allclose(angular[inner, 0], roll_rate, atol=1e-3)  # roll about the base's x
    np.testing.assert_allclose(np.hypot(angular[inner, 1], angular[inner, 2]), yaw_rate, atol=1e-3)  # yaw, tilted with the base
    np.testing.assert_allclose(linear[inner, 0], speed, atol=1e-3)  # forward, as the base sees it
    np.testing.assert_allclose(np.hypot(linear[inner, 1], linear[inner, 2]), 0.0, atol=2e-3)


def test_a_record_without_velocities_gets_them_from_its_angles_and_base_pose(processed_store):
    """The motion_imitation clips hold base pose and joint angles only: their velocities are derived, and said so."""
    import dataclasses

    from robomimic_xfer.retarget.process import FROM_ANGLES, FROM_BASE_POSE, completed_velocities

    processed = by_label(processed_store, "trot forward slowly")
    raw = processed_store.load(processed.provenance.parent_id)
    posed = raw.frames.assign(**{c: processed.frames[c].to_numpy() for c in processed.frames if c.startswith(("base_pos", "base_quat"))})
    bare = dataclasses.replace(raw, frames=posed.drop(columns=[c for c in posed if c.startswith(("joint_vel", "base_lin_vel", "base_ang_vel"))]))
    data, derived = completed_velocities(bare)
    assert derived == {"joint_vel": FROM_ANGLES, "base_lin_vel": FROM_BASE_POSE, "base_ang_vel": FROM_BASE_POSE}
    joint = np.array([data[f"joint_vel_{j}"] for j in raw.canonical_joints]).T
    assert np.corrcoef(joint.ravel(), raw.field("joint_vel").ravel())[0, 1] > 0.9  # the recorded velocities, nearly
    simulated = processed.quality["simulated_forward_mps"]  # the replay's own path, differentiated
    assert np.mean(data["base_lin_vel_x"][50:]) == pytest.approx(simulated, abs=0.05)
    assert completed_velocities(raw) == ({}, {})  # a record with every velocity keeps its own
    assert "derived" not in processed.provenance.params and processed.provenance.params["start"] == "hold"


@pytest.mark.parametrize(("fps", "steps"), [(50.0, [20] * 6), (1 / 0.01677, [17, 17, 16, 17, 17, 17]), (24.0, [42, 41, 42, 42, 41, 42]),
                                            (4000.0, [1] * 6)])
def test_each_frame_ends_at_the_physics_step_nearest_its_recorded_time(fps, steps):
    schedule = frame_substeps(6, fps, 0.001)
    assert schedule.tolist() == steps
    if fps <= 1000:
        assert np.abs(np.cumsum(schedule) * 0.001 - np.arange(1, 7) / fps).max() <= 0.0005


def test_a_60_hz_record_plays_at_its_own_pace(monkeypatch):
    """60 Hz frames are 16.7 ms: played as 17 ms each they would run 2 % slow; the replay steps the recorded time."""
    from robomimic_xfer.sim.batch import BatchSim

    stepped, step = [], BatchSim.step

    def counted(self, states, ctrl, substeps, *rest, **options):
        stepped.append(substeps)
        return step(self, states, ctrl, substeps, *rest, **options)

    monkeypatch.setattr(BatchSim, "step", counted)
    sim = load_sim_model("a1")
    pose = np.tile([joint.standing for joint in sim.morphology.joints], (60, 1))
    playback = play_open_loop(sim, pose, np.zeros_like(pose), 60.0, hold_s=0.0)
    assert len(playback.base_pos) == 60 and sum(stepped) == 1000 and set(stepped) == {16, 17}


def test_the_process_table_says_which_replay_was_assisted_and_why(processed_store):
    from rich.console import Console

    from robomimic_xfer.retarget.report import process_table

    motions = [by_label(processed_store, label) for label in ("trot forward slowly", "move forward slowly in pacing gait")]
    console = Console(width=400, record=True)
    console.print(process_table(motions))
    rows = {line.split("│")[1].strip(): line for line in console.export_text().splitlines() if "saytap-processed-" in line}
    assisted = next(row for motion_id, row in rows.items() if "pacing" in motion_id)
    trot = next(row for motion_id, row in rows.items() if "trot" in motion_id)
    assert f"{motions[1].quality['assist_torque_ratio']:.2f} (open loop: fell, " in assisted and "open loop:" not in trot
