"""``xfer export --format lerobot``: the round trip LeRobot -> retarget -> LeRobot -> ingest keeps every column."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from robomimic_xfer import lerobot_layout as layout
from robomimic_xfer.cli import app
from robomimic_xfer.loaders.card import load_card
from robomimic_xfer.errors import XferError
from robomimic_xfer.export import export_motions
from robomimic_xfer.loaders.ingest import ingest
from robomimic_xfer.loaders.lerobot import CARD_FILE
from robomimic_xfer.store import MotionStore
from tests.conftest import SAMPLE_LABELS

QUATERNION_TOLERANCE = 1e-12  # ingest renormalises base quaternions, which moves them by a few ulps


def assert_same_columns(original, again) -> None:
    assert list(again.frames.columns) == list(original.frames.columns)
    for column in original.frames.columns:
        a, b = original.frames[column].to_numpy(), again.frames[column].to_numpy()
        if column.startswith("base_quat_"):
            np.testing.assert_allclose(b, a, rtol=0, atol=QUATERNION_TOLERANCE)
        else:
            assert np.array_equal(a, b), column


@pytest.mark.parametrize("version", layout.WRITABLE_VERSIONS)
def test_round_trip_keeps_every_canonical_column(lerobot_retargeted, tmp_path, version):
    out = tmp_path / "export"
    assert export_motions(lerobot_retargeted, "solo8", out, version=version) == len(SAMPLE_LABELS)
    info = json.loads((out / layout.INFO).read_text())
    assert info["codebase_version"] == version and info["robot_type"] == "solo8" and info["total_frames"] == 300 * len(SAMPLE_LABELS)
    assert info["features"]["action"]["names"][0] == "FL_HFE.target"
    assert load_card(str(out / CARD_FILE)).licence == "CC-BY-4.0"
    assert "SayTap: Language to Quadrupedal Locomotion" in (out / "README.md").read_text()
    again = MotionStore(tmp_path / "again")
    ingest(str(out), again)
    by_label = {row.label: row.motion_id for row in again.catalog().itertuples()}
    originals = lerobot_retargeted.catalog(stage="retargeted")
    assert sorted(by_label) == sorted(originals["label"])
    for row in originals.itertuples():
        motion = again.load(by_label[row.label])
        assert (motion.robot, motion.fps, motion.licence) == ("solo8", 50.0, "CC-BY-4.0")
        assert_same_columns(lerobot_retargeted.load(row.motion_id), motion)


def test_action_is_the_reference_joint_targets(lerobot_retargeted, tmp_path):
    out = tmp_path / "export"
    motion_id = lerobot_retargeted.catalog(stage="retargeted")["motion_id"].iloc[0]
    export_motions(lerobot_retargeted, "solo8", out, motion_ids=[motion_id])
    (episode,) = layout.iter_episodes(out, ["action", "observation.state"])
    motion = lerobot_retargeted.load(motion_id)
    assert episode.task == motion.label
    np.testing.assert_array_equal(episode.columns["action"], motion.field("joint_pos"))
    np.testing.assert_array_equal(episode.columns["observation.state"][:, 8:], motion.field("joint_vel"))


def test_bad_requests_are_named_and_write_nothing(lerobot_retargeted, tmp_path):
    with pytest.raises(XferError, match="no retargeted motions of robot 'anymal_c'"):
        export_motions(lerobot_retargeted, "anymal_c", tmp_path / "a")
    with pytest.raises(XferError, match="--motion nope: not a retargeted motion of solo8"):
        export_motions(lerobot_retargeted, "solo8", tmp_path / "b", motion_ids=["nope"])
    with pytest.raises(XferError, match="no processed motions of robot 'solo8'.*it has retargeted"):
        export_motions(lerobot_retargeted, "solo8", tmp_path / "c", stage="processed")
    assert not any(tmp_path.iterdir())


def test_cli_export_then_ingest(lerobot_retargeted, tmp_path):
    runner = CliRunner()
    out = tmp_path / "lerobot"
    result = runner.invoke(app, ["export", str(out), "--robot", "solo8", "--store", str(lerobot_retargeted.root), "--version", "v2.1"])
    assert result.exit_code == 0, result.output
    assert f"wrote {len(SAMPLE_LABELS)} episode(s)" in result.output and (out / "meta" / "episodes.jsonl").is_file()
    again = runner.invoke(app, ["export", str(out), "--robot", "solo8", "--store", str(lerobot_retargeted.root)])
    assert again.exit_code == 1 and "exists and is not an empty folder" in str(again.exception)
    ingested = runner.invoke(app, ["ingest", "--from", str(out), "--store", str(tmp_path / "store")])
    assert ingested.exit_code == 0 and f"{len(SAMPLE_LABELS)} motion(s) added" in ingested.output
