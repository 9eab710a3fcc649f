"""DeepMimic JSON clips: motion_imitation (Laikago) and AMP for hardware (A1), read from ../shared/data only; bad
input on clips written here."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from robomimic_xfer.errors import BadInputError
from robomimic_xfer.loaders.ingest import IngestError, ingest
from robomimic_xfer.retarget.pipeline import processed_motion, source_replay
from tests.conftest import shared_path


def test_laikago_clips_become_upright_unitree_convention_motions(store):
    clips = shared_path("motion_imitation", "motions")
    report = ingest(str(clips), store)
    assert len(report.added) == len(list(clips.glob("*.txt")))
    rows = store.catalog().set_index("label")
    assert (rows["robot"] == "laikago").all() and (rows["licence"] == "CC-BY-NC-4.0").all()
    motion = store.load(rows.loc["dog pace", "motion_id"])
    assert motion.fps == pytest.approx(1 / 0.01667)
    quat = motion.field("base_quat")
    # After removing the clip's base rotation the body is upright: its z axis points up (w, x, y, z).
    body_z_up = 1 - 2 * (quat[:, 1] ** 2 + quat[:, 2] ** 2)
    assert body_z_up.min() > 0.95
    # Dog pace moves forward along +x; Unitree-convention thigh angles are positive, knees negative.
    assert np.diff(motion.field("base_pos")[:, 0]).mean() > 0
    joint_pos = motion.frames
    assert (joint_pos[[f"joint_pos_{leg}_HFE" for leg in ("FL", "FR", "HL", "HR")]] > 0).all().all()
    assert (joint_pos[[f"joint_pos_{leg}_KFE" for leg in ("FL", "FR", "HL", "HR")]] < 0).all().all()
    assert motion.joint_names[3:6] == ["FR_hip_joint", "FR_thigh_joint", "FR_calf_joint"]


def test_laikago_joint_conversion_matches_the_card(store):
    clip = shared_path("motion_imitation", "motions", "dog_trot.txt")
    frames = np.array(json.loads(clip.read_text())["Frames"])
    motion = store.load(ingest(str(clip), store).added[0])
    # Data FR leg is columns 7-9: hip direction -1, thigh +0.6, calf -0.66.
    np.testing.assert_allclose(motion.frames["joint_pos_FR_HAA"], -frames[:, 7])
    np.testing.assert_allclose(motion.frames["joint_pos_FR_HFE"], frames[:, 8] + 0.6)
    np.testing.assert_allclose(motion.frames["joint_pos_FR_KFE"], frames[:, 9] - 0.66)


def test_amp_a1_clips_keep_velocities_in_the_base_frame(store):
    clip = shared_path("amp_for_hardware", "mocap_motions_a1", "trot0.txt")
    frames = np.array(json.loads(clip.read_text())["Frames"])
    motion = store.load(ingest(str(clip), store, dataset="amp_for_hardware_a1").added[0])
    assert motion.robot == "a1" and motion.num_frames == len(frames)
    wxyz = frames[:, [6, 3, 4, 5]]
    np.testing.assert_allclose(motion.field("base_quat"), wxyz / np.linalg.norm(wxyz, axis=1, keepdims=True))
    np.testing.assert_allclose(motion.field("base_lin_vel"), frames[:, 31:34])


def test_amp_a1_clips_store_their_legs_in_pybullet_order(store):
    """FR, FL, RR, RL, as AMP for hardware's loader reads them: its left legs are the data's second and fourth."""
    clip = shared_path("amp_for_hardware", "mocap_motions_a1", "trot0.txt")
    frames = np.array(json.loads(clip.read_text())["Frames"])
    motion = store.load(ingest(str(clip), store, dataset="amp_for_hardware_a1").added[0])
    for leg, column in (("FR", 7), ("FL", 10), ("HR", 13), ("HL", 16)):
        for offset, role in enumerate(("HAA", "HFE", "KFE")):
            np.testing.assert_allclose(motion.frames[f"joint_pos_{leg}_{role}"], frames[:, column + offset])
            np.testing.assert_allclose(motion.frames[f"joint_vel_{leg}_{role}"], frames[:, column + 30 + offset])


AMP_FOLDERS = [("mocap_motions_a1", "amp_for_hardware_a1"), ("mocap_motions", "amp_for_hardware")]  # folder, its card


@pytest.mark.parametrize("folder, card", AMP_FOLDERS)
def test_amp_a1_feet_splay_outwards_on_every_clip(store, folder, card):
    """Read in the folder's leg order, every clip's feet stand outside its hips on average (abduction outwards: > 0
    on the left legs, < 0 on the right); read left for right, they would cross under the body."""
    ingest(str(shared_path("amp_for_hardware", folder)), store, dataset=card)
    for motion_id in store.catalog()["motion_id"]:
        joints = store.load(motion_id).frames
        means = {leg: joints[f"joint_pos_{leg}_HAA"].mean() for leg in ("FL", "FR", "HL", "HR")}
        assert means["FL"] > means["FR"] and means["HL"] > means["HR"], (motion_id, means)


@pytest.mark.parametrize("folder, card, clip", [(*AMP_FOLDERS[0], "trot0.txt"), (*AMP_FOLDERS[1], "trot1.txt")])
def test_amp_a1_trots_replay_forwards_on_the_a1(store, folder, card, clip):
    """The replay on the source robot moves like the record: standing, forwards, its speed following the recorded
    one (read left for right, the first fell and stood still, 0.00 m/s, correlation -0.46; the second made +0.30 m/s
    at correlation 0.16)."""
    motion_id = ingest(str(shared_path("amp_for_hardware", folder, clip)), store, dataset=card).added[0]
    replay = source_replay(store, processed_motion(store, motion_id).motion_id)
    assert "fell" not in replay["flags"]
    assert replay["simulated_forward_mps"] > 0.4 and replay["forward_correlation"] > 0.3, replay


def _clip(tmp_path, edit):
    clip = json.loads(shared_path("motion_imitation", "motions", "dog_pace.txt").read_text())
    edit(clip)
    path = tmp_path / "edited.txt"
    path.write_text(json.dumps(clip))
    return path


def test_frames_of_different_lengths(tmp_path, store):
    path = _clip(tmp_path, lambda clip: clip["Frames"][4].pop())
    with pytest.raises(IngestError, match="edited.txt: frame 4 has 18 values, expected 19 like frame 0"):
        ingest(str(path), store, dataset="motion_imitation_laikago")
    assert store.catalog().empty


def test_missing_key_bad_json_and_bad_quaternion(tmp_path, store):
    with pytest.raises(IngestError, match="missing key 'FrameDuration'"):
        ingest(str(_clip(tmp_path, lambda clip: clip.pop("FrameDuration"))), store, dataset="motion_imitation_laikago")
    (tmp_path / "broken.txt").write_text('{"Frames": [[1, 2,')
    with pytest.raises(IngestError, match="broken.txt: not valid JSON"):
        ingest(str(tmp_path / "broken.txt"), store, dataset="motion_imitation_laikago")

    def zero_quaternion(clip):
        clip["Frames"][2][3:7] = [0, 0, 0, 0]

    with pytest.raises(IngestError, match="step 2, base quaternion has norm 0.0000"):
        ingest(str(_clip(tmp_path, zero_quaternion)), store, dataset="motion_imitation_laikago")


def test_a_card_is_picked_by_frame_width_or_refused(tmp_path, store):
    path = tmp_path / "odd.txt"
    path.write_text(json.dumps({"FrameDuration": 0.02, "Frames": [[0.0] * 25]}))
    with pytest.raises(Exception, match="no single dataset card fits deepmimic frames of 25 values"):
        ingest(str(path), store)


def test_picking_a_card_reports_what_is_wrong_with_the_clip(tmp_path, store):
    path = tmp_path / "zero.txt"
    path.write_text(json.dumps({"FrameDuration": 0, "Frames": [[0.0] * 19]}))
    with pytest.raises(BadInputError, match="zero.txt: FrameDuration is 0, expected a positive number of seconds"):
        ingest(str(path), store)  # not "no single dataset card fits deepmimic frames of None values"


def test_a_nesting_bomb_is_refused(tmp_path, store):
    path = tmp_path / "deep.txt"
    path.write_text("[" * 200_000 + "]" * 200_000)
    with pytest.raises(BadInputError, match="deep.txt: JSON nested too deeply"):
        ingest(str(path), store)


def test_an_oversized_clip_is_refused_before_it_is_read(tmp_path, store, monkeypatch):
    monkeypatch.setattr("robomimic_xfer.loaders.deepmimic.MAX_CLIP_BYTES", 100)
    path = tmp_path / "big.txt"
    path.write_text(json.dumps({"FrameDuration": 0.02, "Frames": [[0.0] * 19] * 10}))
    with pytest.raises(BadInputError, match=r"big.txt: [\d,]+ bytes, expected a JSON clip of at most 100"):
        ingest(str(path), store)


def _written(tmp_path, clip) -> str:
    path = tmp_path / "clip.txt"
    path.write_text(clip if isinstance(clip, str) else json.dumps(clip))
    return str(path)


STANDING = [0.0, 0.0, 0.3, 0.0, 0.0, 0.0, 1.0] + [0.0] * 12  # a Laikago frame: base position, xyzw quaternion, joints


@pytest.mark.parametrize(("clip", "message"), [
    ({"FrameDuration": True, "Frames": [STANDING] * 3}, "FrameDuration is true, expected a number"),  # not 1 fps
    ({"FrameDuration": "0.02", "Frames": [STANDING] * 3}, 'FrameDuration is "0.02", expected a number'),
    ({"FrameDuration": 1e-9, "Frames": [STANDING] * 3}, "1e+09 frames per second, expected 1-2000"),
    ({"FrameDuration": 0.02, "Frames": [STANDING, STANDING[:5] + [True] + STANDING[6:]]}, "frame 1, value 5 is true, expected a number"),
    ({"FrameDuration": 0.02, "Frames": [STANDING, STANDING[:2] + ["0.3"] + STANDING[3:]]}, 'frame 1, value 2 is "0.3", expected a number'),
    ('{"FrameDuration": 0.02, "Frames": [[%s' % ("9" * 400) + ", 0" * 18 + "]]}", "frame 0, value 0 is an integer beyond a number's range"),
    ('{"FrameDuration": 0.02, "Frames": [[%s]]}' % ("9" * 5000), "not readable JSON (Exceeds the limit"),
    ({"FrameDuration": 0.02, "Frames": {"0": STANDING}}, "Frames is an object, expected a list of frames (lists of numbers)"),
    ({"FrameDuration": 0.02, "Frames": [STANDING, 0.5]}, "frame 1 is a number, expected a list of numbers"),
    ({"FrameDuration": 0.02, "Frames": [STANDING]}, "a single step (a pose, not a motion), expected at least 2"),
    ('{"FrameDuration": 0.02, "Frames": [], "FrameDuration": 1}', "key 'FrameDuration' given twice in one object"),
], ids=["duration-true", "duration-text", "duration-tiny", "value-true", "value-text", "value-huge", "digits-bomb",
        "frames-mapping", "frame-number", "one-frame", "key-twice"])
def test_a_clip_is_read_strictly_and_its_errors_say_what_it_holds(tmp_path, store, clip, message):
    with pytest.raises((BadInputError, IngestError), match=re.escape(message)):
        ingest(_written(tmp_path, clip), store, dataset="motion_imitation_laikago")
    assert not store.root.exists() or store.catalog().empty


def test_a_clip_of_plain_numbers_ingests(tmp_path, store):
    path = _written(tmp_path, {"FrameDuration": 0.02, "Frames": [STANDING, [0] * 2 + [0.3, 0, 0, 0, 1] + [0] * 12]})
    motion = store.load(ingest(path, store, dataset="motion_imitation_laikago").added[0])
    assert (motion.fps, motion.num_frames) == (50.0, 2)
