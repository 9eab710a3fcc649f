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
from tests.conftest import LEROBOT_SAMPLE, SAMPLE_LABELS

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
    assert len(report.added) == len(SAMPLE_LABELS) and hashes(lerobot_store) == hashes(rlds_store)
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
    assert len(list((out / "data").glob("*/*.parquet"))) == len(SAMPLE_LABELS)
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
        (lambda root: (root / layout.INFO).write_text((root / layout.INFO).read_text().replace('"fps": 50', '"fps": 50, "fps": 25')),
         "info.json: not readable JSON (key 'fps' given twice in one object"),
        (lambda root: (root / "data/chunk-000/file-000.parquet").write_bytes(b"PAR1 not a table"),
         "file-000.parquet, episode 0: not a readable Parquet file"),
        (lambda root: (root / "meta/episodes/chunk-000/file-000.parquet").write_bytes(b"torn"),
         "meta/episodes/chunk-000/file-000.parquet: not a readable Parquet file"),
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
    ids=["no-info", "bad-json", "key-twice", "data-not-parquet", "meta-not-parquet", "old-version", "short-episode", "ragged", "nan", "no-data", "no-frame-index", "path-outside", "bad-path"],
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
    assert len(report.added) == len(SAMPLE_LABELS) - 1 and len(report.bad) == 1 and "episode 1" in str(report.bad[0])
    assert sorted(store.catalog()["label"]) == sorted(set(SAMPLE_LABELS) - {"trot backward slowly"})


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


@pytest.mark.parametrize("version", layout.WRITABLE_VERSIONS)
def test_a_full_disk_names_the_lerobot_file_being_written(tmp_path, monkeypatch, version):
    def full_disk(table, where, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")  # as a write through a handle raises it: no file name

    monkeypatch.setattr(layout.pq, "write_table", full_disk)
    features = {"observation.state": layout.Feature("float32", 30)}
    episodes = [layout.Episode(e.task, {"observation.state": e.columns["observation.state"]}) for e in sample_episodes()[:2]]
    with pytest.raises(OSError) as info:
        layout.write_dataset(tmp_path / "new", fps=50, robot_type="go1", features=features, episodes=episodes, version=version)
    assert info.value.errno == errno.ENOSPC and info.value.filename.endswith(".parquet") and "/data/chunk-000/" in info.value.filename
    assert list(tmp_path.iterdir()) == []  # nothing half-written left


def test_stats_and_episode_metadata_describe_the_frames():
    info = json.loads((LEROBOT_SAMPLE / layout.INFO).read_text())
    n = len(SAMPLE_LABELS)
    assert (info["total_episodes"], info["total_frames"], info["fps"]) == (n, 300 * n, 50)
    stats = json.loads((LEROBOT_SAMPLE / "meta/stats.json").read_text())
    states = np.vstack([e.columns["observation.state"] for e in sample_episodes()]).astype(np.float64)
    np.testing.assert_allclose(stats["observation.state"]["mean"], states.mean(0), rtol=1e-6, atol=1e-9)
    assert stats["observation.state"]["count"] == [300 * n]
    episodes = pq.read_table(LEROBOT_SAMPLE / "meta/episodes/chunk-000/file-000.parquet").to_pylist()
    assert [(e["dataset_from_index"], e["dataset_to_index"], e["tasks"]) for e in episodes] == [
        (300 * i, 300 * (i + 1), [label]) for i, label in enumerate(SAMPLE_LABELS)]


def _edit_info(root: Path, text: str | None = None, **changes) -> None:
    """Replace keys of meta/info.json (or, with ``text``, the raw text of ``"fps": 50``)."""
    path = root / layout.INFO
    info = json.loads(path.read_text()) | changes
    path.write_text(json.dumps(info) if text is None else json.dumps(info).replace('"fps": 50', text))


def _rewrite_column(root: Path, name: str, values: pa.Array) -> None:
    _rewrite_data(root, lambda t: t.set_column(t.column_names.index(name), name, values))


@pytest.mark.parametrize(
    ("damage", "message"),
    [
        (lambda root: _edit_info(root, fps=True), "meta/info.json: fps is true, expected a number"),  # not 1 fps
        (lambda root: _edit_info(root, fps="50"), 'meta/info.json: fps is "50", expected a number'),
        (lambda root: _edit_info(root, fps=0), "meta/info.json: 0 frames per second, expected 1-2000"),  # was ZeroDivisionError
        (lambda root: _edit_info(root, fps=-0.0), "meta/info.json: -0 frames per second, expected 1-2000"),
        (lambda root: _edit_info(root, text='"fps": ' + "9" * 400), "meta/info.json: fps is an integer beyond a number's range"),
        (lambda root: _edit_info(root, text='"fps": 1e400'), "meta/info.json: inf frames per second, expected 1-2000"),
        (lambda root: _edit_info(root, fps=25),  # the frames are 0.02 s apart: stored at 25 fps they would play at half speed
         "episode 0: timestamps advance 0.02 s a frame, but fps 25 means 0.04 s; expected them to agree within 1%"),
        (lambda root: _edit_info(root, features=json.loads((root / layout.INFO).read_text())["features"]
                                 | {"observation.state": {"dtype": "float32", "shape": [True]}}),
         "meta/info.json: features.observation.state.shape is true, expected a whole number"),
        (lambda root: _rewrite_column(root, "observation.state", pa.array([[str(v) for v in row] for row in _state_rows(
            pq.read_table(root / DATA_FILE))], pa.list_(pa.string()))), "episode 0: observation.state holds non-numeric values, expected numbers"),
        (lambda root: _rewrite_column(root, "observation.state", pa.array([[v > 0 for v in row] for row in _state_rows(
            pq.read_table(root / DATA_FILE))], pa.list_(pa.bool_()))), "episode 0: observation.state holds boolean values, expected numbers"),
    ],
    ids=["fps-true", "fps-text", "fps-0", "fps-minus-0", "fps-400-digits", "fps-inf", "fps-vs-timestamps", "shape-true",
         "text-column", "bool-column"],
)
def test_numbers_are_read_strictly_and_fps_must_match_the_timestamps(lerobot_copy, store, damage, message):
    damage(lerobot_copy)
    with pytest.raises((BadInputError, IngestError), match=re.escape(message)):
        ingest(str(lerobot_copy), store, fmt="lerobot")
    assert not store.root.exists() or store.catalog().empty


def test_episode_metadata_must_hold_whole_numbers(lerobot_copy, store):
    path = lerobot_copy / "meta/episodes/chunk-000/file-000.parquet"
    table = pq.read_table(path)
    pq.write_table(table.set_column(table.column_names.index("length"), "length", pc.cast(table.column("length"), pa.string())), path)
    with pytest.raises(BadInputError, match=re.escape("meta: episode metadata length holds non-numeric values, expected whole numbers")):
        ingest(str(lerobot_copy), store, fmt="lerobot")


def test_a_dataset_at_another_frame_rate_keeps_it(tmp_path, store):
    out = tmp_path / "at25"
    features = {"observation.state": layout.Feature("float32", 30)}
    episodes = [layout.Episode(e.task, {"observation.state": e.columns["observation.state"]}) for e in sample_episodes()[:1]]
    layout.write_dataset(out, fps=25, robot_type="unitree_go1", features=features, episodes=episodes)
    motion = store.load(ingest(str(out), store).added[0])
    assert (motion.fps, motion.num_frames) == (25.0, 300)
