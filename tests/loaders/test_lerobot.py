"""The LeRobot loader: the bundled sample in LeRobot layout (real SayTap steps), v3.0 and v2.1, and bad input."""

from __future__ import annotations

import errno
import json
import re
import shutil
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq
import pytest

from robomimic_xfer import lerobot_layout as layout
from robomimic_xfer.errors import BadInputError
from robomimic_xfer.loaders.ingest import IngestError, ingest
from robomimic_xfer.loaders import detect_format
from robomimic_xfer.store import MotionStore
from tests.conftest import LEROBOT_SAMPLE

DATA_FILE = "data/chunk-000/file-000.parquet"


def sample_episodes() -> list[layout.Episode]:
    episodes = list(layout.iter_episodes(LEROBOT_SAMPLE, ["observation.state", "action"]))
    assert not [e for e in episodes if isinstance(e, BadInputError)]
    return episodes


@pytest.fixture
def lerobot_copy(tmp_path: Path) -> Path:
    target = tmp_path / "lerobot"
    shutil.copytree(LEROBOT_SAMPLE, target)
    return target


def hashes(store: MotionStore) -> dict[str, str]:
    return dict(zip(store.catalog()["motion_id"], store.catalog()["content_hash"]))


def test_the_lerobot_sample_gives_the_motions_of_the_rlds_sample(tmp_path):
    rlds_store, lerobot_store = MotionStore(tmp_path / "a"), MotionStore(tmp_path / "b")
    ingest(None, rlds_store)
    assert detect_format(str(LEROBOT_SAMPLE)) == "lerobot"
    report = ingest(str(LEROBOT_SAMPLE), lerobot_store)
    assert len(report.added) == 3 and hashes(lerobot_store) == hashes(rlds_store)
    motion = lerobot_store.load(report.added[0])
    assert (motion.label, motion.fps, motion.num_frames, motion.licence) == ("trot forward slowly", 50.0, 300, "CC-BY-4.0")


def test_version_2_1_layout_reads_the_same_episodes(tmp_path):
    v2 = tmp_path / "v2"
    features = {"observation.state": layout.Feature("float32", 30), "action": layout.Feature("float32", 12)}
    layout.write_dataset(v2, fps=50, robot_type="unitree_go1", features=features, episodes=sample_episodes(), version="v2.1")
    info = json.loads((v2 / layout.INFO).read_text())
    assert info["codebase_version"] == "v2.1" and (v2 / "data/chunk-000/episode_000002.parquet").is_file()
    assert (v2 / "meta/episodes.jsonl").is_file() and (v2 / "meta/tasks.jsonl").is_file()
    a, b = MotionStore(tmp_path / "a"), MotionStore(tmp_path / "b")
    ingest(str(LEROBOT_SAMPLE), a)
    ingest(str(v2), b, fmt="lerobot")
    assert hashes(a) == hashes(b)


def test_episodes_spread_over_several_data_files_are_found(tmp_path, monkeypatch):
    monkeypatch.setattr(layout, "FILE_ROWS", 400)  # 300 frames an episode: each episode gets a file of its own
    out = tmp_path / "split"
    features = {"observation.state": layout.Feature("float32", 30)}
    episodes = [layout.Episode(e.task, {"observation.state": e.columns["observation.state"]}) for e in sample_episodes()]
    layout.write_dataset(out, fps=50, robot_type="unitree_go1", features=features, episodes=episodes)
    assert len(list((out / "data").glob("*/*.parquet"))) == 3
    store = MotionStore(tmp_path / "s")
    ingest(str(out), store)
    reference = MotionStore(tmp_path / "r")
    ingest(str(LEROBOT_SAMPLE), reference)
    assert hashes(store) == hashes(reference)


def _rewrite_data(root: Path, change) -> None:
    path = root / DATA_FILE
    pq.write_table(change(pq.read_table(path)), path)


def _state_rows(table: pa.Table) -> list[list[float]]:
    return table.column("observation.state").to_pylist()


@pytest.mark.parametrize(
    ("damage", "message"),
    [
        (lambda root: (root / layout.INFO).unlink(), "not a LeRobot dataset: no meta/info.json"),
        (lambda root: (root / layout.INFO).write_text("{"), "info.json: not valid JSON"),
        (lambda root: (root / layout.INFO).write_text(json.dumps({**json.loads((root / layout.INFO).read_text()), "codebase_version": "v1.6"})),
         "codebase_version 'v1.6', expected one of v2.0, v2.1, v3.0"),
        (lambda root: _rewrite_data(root, lambda t: t.slice(0, 899)), "episode 2: 299 frames with frame_index 0..298, expected 300 frames"),
        (lambda root: _rewrite_data(root, lambda t: t.set_column(
            0, "observation.state", pa.array([row[:29] if i == 305 else row for i, row in enumerate(_state_rows(t))], pa.list_(pa.float32())))),
         "episode 1: frame 5: observation.state has 29 values, expected 30 (ragged episode)"),
        (lambda root: _rewrite_data(root, lambda t: t.set_column(
            0, "observation.state", pa.array([[float("nan")] + row[1:] if i == 610 else row for i, row in enumerate(_state_rows(t))], pa.list_(pa.float32())))),
         "episode 2: step 10, observation.state[0]: nan, expected a finite number"),
        (lambda root: (root / DATA_FILE).unlink(), "episode 0: data file missing"),
        (lambda root: _rewrite_data(root, lambda t: t.drop_columns(["frame_index"])), "episode 0: data file lacks column(s) frame_index"),
        (lambda root: (root / layout.INFO).write_text(json.dumps({**json.loads((root / layout.INFO).read_text()), "data_path": "../../{chunk_index}.parquet"})),
         "data_path '../../{chunk_index}.parquet' leads outside the dataset folder"),
        (lambda root: (root / layout.INFO).write_text(json.dumps({**json.loads((root / layout.INFO).read_text()), "data_path": "data/{shard}.parquet"})),
         "data_path 'data/{shard}.parquet' cannot be filled in (KeyError('shard'))"),
    ],
    ids=["no-info", "bad-json", "old-version", "short-episode", "ragged", "nan", "no-data", "no-frame-index", "path-outside", "bad-path"],
)
def test_bad_input_is_named_and_nothing_is_stored(lerobot_copy, store, damage, message):
    damage(lerobot_copy)
    with pytest.raises((BadInputError, IngestError), match=re.escape(message)):
        ingest(str(lerobot_copy), store, fmt="lerobot")
    assert not store.root.exists() or store.catalog().empty


def test_a_feature_the_card_names_but_the_data_lacks_is_an_error(lerobot_copy, store, tmp_path):
    info = json.loads((lerobot_copy / layout.INFO).read_text())
    info["features"]["observation.joint_state"] = info["features"].pop("observation.state")
    (lerobot_copy / layout.INFO).write_text(json.dumps(info))
    with pytest.raises(BadInputError, match=r"meta/info\.json: feature\(s\) observation\.state not in the dataset \(it has action, "):
        ingest(str(lerobot_copy), store, fmt="lerobot", dataset="utokyo_saytap")
    assert not store.root.exists() or store.catalog().empty


def test_a_ragged_episode_is_skipped_with_skip_bad(lerobot_copy, store):
    _rewrite_data(lerobot_copy, lambda t: t.filter(pa.compute.not_equal(t.column("index"), 450)))  # a hole in episode 1
    report = ingest(str(lerobot_copy), store, fmt="lerobot", skip_bad=True)
    assert len(report.added) == 2 and len(report.bad) == 1 and "episode 1" in str(report.bad[0])
    assert sorted(store.catalog()["label"]) == ["bound forward slowly", "trot forward slowly"]


def test_write_refuses_a_folder_with_content_and_leaves_nothing_on_failure(tmp_path, monkeypatch):
    features = {"observation.state": layout.Feature("float32", 30), "action": layout.Feature("float32", 12)}
    occupied = tmp_path / "occupied"
    occupied.mkdir()
    (occupied / "keep.txt").write_text("mine")
    with pytest.raises(Exception, match="exists and is not an empty folder"):
        layout.write_dataset(occupied, fps=50, robot_type="go1", features=features, episodes=sample_episodes())
    assert [p.name for p in occupied.iterdir()] == ["keep.txt"]

    def broken(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(layout, "_stats", broken)
    with pytest.raises(OSError, match="disk full"):
        layout.write_dataset(tmp_path / "new", fps=50, robot_type="go1", features=features, episodes=sample_episodes())
    assert sorted(p.name for p in tmp_path.iterdir()) == ["occupied"]  # no half-written dataset, no temporary folder


def test_stats_and_episode_metadata_describe_the_frames():
    info = json.loads((LEROBOT_SAMPLE / layout.INFO).read_text())
    assert (info["total_episodes"], info["total_frames"], info["fps"]) == (3, 900, 50)
    stats = json.loads((LEROBOT_SAMPLE / "meta/stats.json").read_text())
    states = np.vstack([e.columns["observation.state"] for e in sample_episodes()]).astype(np.float64)
    np.testing.assert_allclose(stats["observation.state"]["mean"], states.mean(0), rtol=1e-6, atol=1e-9)
    assert stats["observation.state"]["count"] == [900]
    episodes = pq.read_table(LEROBOT_SAMPLE / "meta/episodes/chunk-000/file-000.parquet").to_pylist()
    assert [(e["dataset_from_index"], e["dataset_to_index"], e["tasks"]) for e in episodes] == [
        (0, 300, ["trot forward slowly"]), (300, 600, ["trot backward slowly"]), (600, 900, ["bound forward slowly"])]
