"""The RLDS loader on the bundled sample (real SayTap steps), through tfds like the real bucket."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from robomimic_xfer.loaders.card import load_card
from robomimic_xfer.errors import BadInputError
from robomimic_xfer.loaders.ingest import SAMPLE_LOCATION, IngestError, ingest
from robomimic_xfer.loaders import rlds
from tests.conftest import EXCERPT_FILES, SAMPLE_EPISODES, SAMPLE_LABELS, sample_builder, shared_path

DEFAULT_POSE = np.array([0.0, 0.8, -1.7] * 4)
SHARDS = sorted(path.name for path in SAMPLE_LOCATION.glob("*.tfrecord-*"))  # the sample's, episodes split evenly
SHARD = SHARDS[0]
PER_SHARD = len(SAMPLE_LABELS) // len(SHARDS)


@pytest.fixture(scope="module")
def sample_motions():
    card = load_card("utokyo_saytap")
    return list(rlds.iter_episodes(str(SAMPLE_LOCATION), card))


def test_sample_has_every_excerpt_as_a_labelled_go1_episode(sample_motions):
    assert len(SHARDS) == 2 and all((SAMPLE_LOCATION / name).stat().st_size < 5_000_000 for name in SHARDS)  # the repository's file limit
    assert [m.label for m in sample_motions] == list(SAMPLE_LABELS)
    assert SAMPLE_LABELS[:3] == ("trot forward slowly", "trot backward slowly", "bound forward slowly")  # the first sample's
    for motion in sample_motions:
        assert (motion.robot, motion.stage, motion.fps, motion.num_frames) == ("go1", "raw", 50.0, 300)
        assert motion.provenance.source_episode.startswith("train/")
        assert motion.provenance.params["rlds_file_path"].startswith("saytap_go1_excerpts/")


def test_joint_angles_are_absolute_and_match_the_recorded_excerpt(sample_motions):
    # Go1 joint names in canonical order FL, FR, HL, HR; SayTap's data order FL, FR, RL, RR is the same legs.
    assert sample_motions[0].joint_names[:3] == ["FL_hip_joint", "FL_thigh_joint", "FL_calf_joint"]
    assert sample_motions[0].joint_names[6] == "RL_hip_joint"
    recorded = np.loadtxt(shared_path("saytap_go1_excerpts", EXCERPT_FILES[0]), delimiter=",", dtype=np.float32)
    motion = sample_motions[0]
    np.testing.assert_allclose(motion.field("joint_pos"), recorded[:, 6:18] + DEFAULT_POSE, atol=1e-6)
    np.testing.assert_allclose(motion.field("joint_vel"), recorded[:, 18:30], atol=1e-6)
    np.testing.assert_allclose(motion.field("base_lin_vel"), recorded[:, 0:3], atol=1e-6)
    np.testing.assert_allclose(motion.field("base_ang_vel"), recorded[:, 3:6], atol=1e-6)


def test_the_sample_holds_every_real_excerpt_as_recorded(sample_motions):
    """Every CSV of ../shared/data/saytap_go1_excerpts is an episode of the sample, with its recorded values."""
    excerpts = shared_path("saytap_go1_excerpts")
    assert sorted(path.name for path in excerpts.glob("*.csv")) == sorted(SAMPLE_EPISODES)
    for motion in sample_motions:
        name = motion.provenance.params["rlds_file_path"].removeprefix("saytap_go1_excerpts/")
        recorded = np.loadtxt(excerpts / name, delimiter=",", dtype=np.float32)
        assert motion.label == SAMPLE_EPISODES[name]
        np.testing.assert_allclose(motion.field("joint_pos"), recorded[:, 6:18] + DEFAULT_POSE, atol=1e-6)
        np.testing.assert_allclose(motion.field("base_ang_vel"), recorded[:, 3:6], atol=1e-6)


def test_trotting_forward_and_backward_have_the_recorded_mean_speed(sample_motions):
    forward, backward = (m.field("base_lin_vel")[50:, 0].mean() for m in sample_motions[:2])
    assert 0.2 < forward < 0.4 and -0.45 < backward < -0.3


def test_card_field_missing_from_dataset_is_named(tmp_path):
    card = load_card("utokyo_saytap").model_copy(
        update={"rlds": load_card("utokyo_saytap").rlds.model_copy(update={"frame_vector": "steps/observation/joints"})}
    )
    with pytest.raises(BadInputError, match="steps/observation/joints"):
        list(rlds.iter_episodes(str(SAMPLE_LOCATION), card))


def test_wrong_frame_width_is_reported_per_episode():
    card = load_card("utokyo_saytap").model_copy(update={"frame_width": 31})
    results = list(rlds.iter_episodes(str(SAMPLE_LOCATION), card))
    assert all(isinstance(r, BadInputError) for r in results)
    assert "episode 0" in str(results[0]) and "expected (steps, 31)" in str(results[0])


def test_truncated_shard_is_named_and_nothing_is_stored(sample_copy, store):
    shard = sample_copy / SHARD
    data = shard.read_bytes()
    shard.write_bytes(data[: int(len(data) * 1.6 / PER_SHARD)])  # the episodes are about the same size: 1.6 of them
    with pytest.raises(IngestError, match="corrupt or truncated tfrecord shard") as info:
        ingest(str(sample_copy), store)
    assert SHARD in str(info.value)
    assert store.catalog().empty


def test_skip_bad_keeps_the_episodes_before_a_truncation(sample_copy, store):
    shard = sample_copy / SHARD
    data = shard.read_bytes()
    shard.write_bytes(data[: int(len(data) * 1.6 / PER_SHARD)])  # the episodes are about the same size: 1.6 of them
    report = ingest(str(sample_copy), store, skip_bad=True)
    assert len(report.bad) == 1 and SHARD in str(report.bad[0])  # the first shard's first episode, then the other shard's
    assert sorted(store.catalog()["label"]) == sorted([SAMPLE_LABELS[0], *SAMPLE_LABELS[PER_SHARD:]])


def test_corrupt_record_bytes_fail_the_crc_check(sample_copy, store):
    shard = sample_copy / SHARD
    data = bytearray(shard.read_bytes())
    data[len(data) // 2] ^= 0xFF
    shard.write_bytes(bytes(data))
    with pytest.raises(IngestError, match=SHARD):
        ingest(str(sample_copy), store)
    assert store.catalog().empty


def test_not_an_rlds_directory(tmp_path, store):
    (tmp_path / "dataset_info.json").write_text(json.dumps({"name": "x"}))
    with pytest.raises(BadInputError, match="not a readable RLDS dataset directory"):
        ingest(str(tmp_path), store, fmt="rlds", dataset="utokyo_saytap")
    with pytest.raises(BadInputError, match="no such RLDS directory"):
        ingest(str(tmp_path / "missing"), store, fmt="rlds", dataset="utokyo_saytap")


@pytest.fixture(scope="module")
def bad_rlds(tmp_path_factory) -> Path:
    """An RLDS directory built like the sample: a good episode, one with a NaN, one with no steps."""
    builder = sample_builder()
    excerpts = tmp_path_factory.mktemp("excerpts")
    rows = shared_path("saytap_go1_excerpts", EXCERPT_FILES[0]).read_text().splitlines()
    (excerpts / "good.csv").write_text("\n".join(rows[:40]))
    cells = rows[17].split(",")
    cells[8] = "nan"
    (excerpts / "nan.csv").write_text("\n".join(rows[:17] + [",".join(cells)] + rows[18:40]))
    (excerpts / "empty.csv").write_text("")
    features = shared_path("saytap_oxe_metadata", "1.0.0", "features.json")
    episodes = {"good.csv": "trot forward slowly", "nan.csv": "has a nan", "empty.csv": "has no steps"}
    return builder.build(excerpts, features, tmp_path_factory.mktemp("bad_rlds"), episodes)


def test_nan_and_empty_episodes_are_named_and_nothing_is_stored(bad_rlds, store):
    with pytest.raises(IngestError) as info:
        ingest(str(bad_rlds), store)
    message = str(info.value)
    assert "episode 1 of split train: step 17, steps/observation/state[8]: nan, expected a finite number" in message
    assert "episode 2 of split train: empty episode" in message
    assert store.catalog().empty


def test_skip_bad_stores_only_the_good_episode(bad_rlds, store):
    report = ingest(str(bad_rlds), store, skip_bad=True)
    assert len(report.added) == 1 and len(report.bad) == 2
    assert list(store.catalog()["num_frames"]) == [40]
