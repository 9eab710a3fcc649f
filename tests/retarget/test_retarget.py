"""Retargeting with mask and ik: exactness on the source robot, joint sets, limits, velocities, errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from robomimic_xfer.retarget.methods import RETARGET_METHODS
from robomimic_xfer.canonical import field_columns
from robomimic_xfer.errors import XferError
from robomimic_xfer.retarget.pipeline import retarget_many, retarget_motion
from robomimic_xfer.robots.config import ROBOTS_DIR
from tests.retarget.conftest import by_label
from tests.conftest import SAMPLE_LABELS

DATA_COLUMNS = lambda motion: [c for c in motion.frames.columns if c not in ("frame", "time")]  # noqa: E731


@pytest.fixture(scope="module")
def trot(processed_store):
    return by_label(processed_store, "trot forward slowly")


def test_mask_go1_to_go1_reproduces_its_input_exactly(trot):
    result = retarget_motion(trot, "go1", "mask")
    assert DATA_COLUMNS(result) == DATA_COLUMNS(trot)
    for column in DATA_COLUMNS(trot):
        np.testing.assert_array_equal(result.frames[column].to_numpy(), trot.frames[column].to_numpy())


def test_ik_go1_to_go1_reproduces_the_joint_angles(trot):
    result = retarget_motion(trot, "go1", "ik")
    np.testing.assert_allclose(result.field("joint_pos"), trot.field("joint_pos"), atol=1e-3)
    assert result.quality["scale"] == 1.0 and result.quality["ik_residual_max_m"] < 1e-6


@pytest.mark.parametrize("method", list(RETARGET_METHODS))
def test_solo8_results_have_eight_joints_no_haa_and_respect_limits(trot, method):
    result = retarget_motion(trot, "solo8", method)
    assert result.robot == "solo8" and result.stage == "retargeted"
    assert len(result.canonical_joints) == 8 and not any(j.endswith("HAA") for j in result.canonical_joints)
    assert result.joint_names == ["FL_HFE", "FL_KFE", "FR_HFE", "FR_KFE", "HL_HFE", "HL_KFE", "HR_HFE", "HR_KFE"]
    assert result.quality["joint_limit_violations"] == 0
    assert result.provenance.parent_id == trot.motion_id and result.provenance.params["method"] == method
    np.testing.assert_array_equal(result.frames["contact_FL"], trot.frames["contact_FL"])


def test_mask_drops_haa_and_copies_the_rest(trot):
    result = retarget_motion(trot, "solo8", "mask")
    assert result.quality["dropped_joints"] == ["FL_HAA", "FR_HAA", "HL_HAA", "HR_HAA"]
    np.testing.assert_array_equal(result.frames["joint_pos_HL_KFE"], trot.frames["joint_pos_HL_KFE"])


def test_mask_with_own_knees_mirrors_solos_hind_legs(trot):
    result = retarget_motion(trot, "solo8", "mask", own_knees=True)
    assert result.quality["mirrored_legs"] == ["HL", "HR"]
    np.testing.assert_array_equal(result.frames["joint_pos_HL_KFE"], -trot.frames["joint_pos_HL_KFE"])
    np.testing.assert_array_equal(result.frames["joint_pos_FL_KFE"], trot.frames["joint_pos_FL_KFE"])


def test_ik_keeps_the_targets_own_knee_direction_and_scales_the_base(trot):
    result = retarget_motion(trot, "solo8", "ik")
    assert (result.frames["joint_pos_HL_KFE"] > 0).all() and (result.frames["joint_pos_FL_KFE"] < 0).all()
    scale = result.quality["scale"]
    assert 0.7 < scale < 0.8  # Solo8's legs against Go1's
    np.testing.assert_allclose(result.frames["base_pos_z"], scale * trot.frames["base_pos_z"])
    assert result.quality["lateral_dropped_mean_m"] > 0


def test_ik_velocities_agree_with_finite_differences_of_the_angles(trot):
    result = retarget_motion(trot, "anymal_c", "ik")
    angles = result.field("joint_pos")
    np.testing.assert_allclose(result.field("joint_vel")[1:-1], (angles[2:] - angles[:-2]) * result.fps / 2, atol=1e-9)


def test_retargeting_stores_results_and_skips_done_motions(work_store):
    first = retarget_many(work_store, "solo8", "mask", None)
    assert len(first) == len(SAMPLE_LABELS) and {m.robot for m in first} == {"solo8"}
    assert len(work_store.catalog(stage="retargeted", robot="solo8")) == len(SAMPLE_LABELS)
    assert retarget_many(work_store, "solo8", "mask", None) == []
    assert len(retarget_many(work_store, "solo8", "ik", None)) == len(SAMPLE_LABELS)  # another method is another result


def test_a_raw_motion_is_processed_on_the_way(work_store):
    raw_id = work_store.catalog(stage="raw")["motion_id"].iloc[0]
    (result,) = retarget_many(work_store, "solo12", "ik", [raw_id])
    parent = work_store.load(result.provenance.parent_id)
    assert parent.stage == "processed" and parent.provenance.parent_id == raw_id


def test_a_robot_added_only_by_yaml_retargets_like_a_shipped_one(trot, tmp_path):
    content = yaml.safe_load((ROBOTS_DIR / "solo8.yaml").read_text()) | {"name": "my_solo"}
    path = Path(tmp_path) / "my_solo.yaml"
    path.write_text(yaml.safe_dump(content))
    mine, shipped = retarget_motion(trot, str(path), "ik"), retarget_motion(trot, "solo8", "ik")
    assert mine.robot == "my_solo"
    np.testing.assert_allclose(mine.field("joint_pos"), shipped.field("joint_pos"))


def test_bad_requests_get_clear_errors(work_store):
    with pytest.raises(XferError, match="no robot 'spot'"):
        retarget_many(work_store, "spot", "mask", None)
    with pytest.raises(XferError, match="no motion 'nope'"):
        retarget_many(work_store, "solo8", "mask", ["nope"])
    (done,) = retarget_many(work_store, "solo8", "mask", [work_store.catalog(stage="processed")["motion_id"].iloc[0]])
    with pytest.raises(XferError, match="is retargeted; expected a raw or processed motion"):
        retarget_many(work_store, "anymal_c", "mask", [done.motion_id])
    with pytest.raises(XferError, match="--method 'warp'"):
        retarget_many(work_store, "solo8", "warp", None)


def test_columns_are_canonical_for_the_target(trot):
    result = retarget_motion(trot, "anymal_c", "mask")
    assert field_columns("joint_pos", result.canonical_joints)[0] == "joint_pos_FL_HAA"
    assert result.joint_names[:3] == ["LF_HAA", "LF_HFE", "LF_KFE"]
