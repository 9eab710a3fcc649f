"""The motion store: round trip, plain-Parquet readers, idempotency, crash safety and concurrent writers."""

from __future__ import annotations

import errno
import json
import multiprocessing
import os
from pathlib import Path

import duckdb
import pandas as pd
import pyarrow.dataset as pads
import pyarrow.parquet as pq
import pytest

from robomimic_xfer.errors import XferError
from robomimic_xfer.loaders.ingest import ingest
from robomimic_xfer.motion import SCHEMA_VERSION
from robomimic_xfer import atomic
from robomimic_xfer.store import MotionStore, motion_store
from tests.conftest import SAMPLE_LABELS, csv_windows


def _snapshot(root: Path) -> dict[str, tuple[int, bytes]]:
    return {str(p.relative_to(root)): (p.stat().st_mtime_ns, p.read_bytes()) for p in root.rglob("*") if p.is_file()}


def test_round_trip_keeps_frames_and_metadata(store):
    motion_id = ingest(None, store).added[0]
    motion = store.load(motion_id)
    again = store.load(motion_id)
    pd.testing.assert_frame_equal(motion.frames, again.frames)
    row = store.row(motion_id)
    assert row["joint_names"].tolist() == motion.joint_names and len(motion.joint_names) == 12
    assert row["content_hash"].startswith(motion_id.rsplit("-", 1)[1])
    assert row["path"] == f"motions/stage=raw/robot=go1/{motion_id}.parquet"
    assert row["toolkit_version"] and row["schema_version"] == SCHEMA_VERSION


def test_files_carry_the_schema_version(store):
    motion_id = ingest(None, store).added[0]
    for path in (store.catalog_path, store.root / store.row(motion_id)["path"]):
        assert pq.read_schema(path).metadata[b"xfer.schema_version"] == str(SCHEMA_VERSION).encode()
    assert json.loads((store.root / "info.json").read_text())["schema_version"] == SCHEMA_VERSION


def test_pyarrow_dataset_and_duckdb_read_the_store_directly(store):
    ingest(None, store)
    table = pads.dataset(store.root / "motions", format="parquet", partitioning="hive").to_table()
    assert table.num_rows == 300 * len(SAMPLE_LABELS) and set(table.column("robot").to_pylist()) == {"go1"}
    con = duckdb.connect()
    count, mean_speed = con.execute(
        f"SELECT count(*), avg(base_lin_vel_x) FROM read_parquet('{store.root}/motions/**/*.parquet', hive_partitioning=true) "
        "WHERE stage = 'raw' AND robot = 'go1'"
    ).fetchone()
    assert count == 300 * len(SAMPLE_LABELS) and mean_speed == pytest.approx(table.column("base_lin_vel_x").to_pandas().mean())
    labels = con.execute(f"SELECT label FROM '{store.catalog_path}' ORDER BY label").fetchall()
    assert [label for (label,) in labels] == sorted(SAMPLE_LABELS)


def test_ingesting_twice_adds_nothing_and_changes_no_file(store):
    ingest(None, store)
    before = _snapshot(store.root)
    report = ingest(None, store)
    assert report.added == [] and len(report.existing) == len(SAMPLE_LABELS)
    assert _snapshot(store.root) == before


def test_crash_between_motion_file_and_catalog_keeps_earlier_motions(store, monkeypatch):
    calls = {"n": 0}
    real_write = motion_store.write_catalog

    def crash_on_second(*args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt("killed")
        return real_write(*args, **kwargs)

    monkeypatch.setattr(motion_store, "write_catalog", crash_on_second)
    with pytest.raises(KeyboardInterrupt):
        ingest(None, store)
    monkeypatch.undo()
    survivors = store.catalog()
    assert len(survivors) == 1
    store.load(survivors["motion_id"][0])  # still readable
    assert not list(store.root.rglob("*.tmp"))
    # The next ingest finishes the job: the unlisted motion file is replaced and listed.
    report = ingest(None, store)
    assert len(report.added) == len(SAMPLE_LABELS) - 1 and len(store.catalog()) == len(SAMPLE_LABELS)


def test_crash_while_writing_a_file_leaves_the_old_files(store, monkeypatch):
    real_write = atomic.pq.write_table
    calls = {"n": 0}

    def half_written_third(table, handle, **kwargs):
        calls["n"] += 1  # writes: motion 1, catalog, motion 2, ...
        if calls["n"] == 3:
            handle.write(b"PAR1 partial")
            raise KeyboardInterrupt("killed mid-write")
        return real_write(table, handle, **kwargs)

    monkeypatch.setattr(atomic.pq, "write_table", half_written_third)
    with pytest.raises(KeyboardInterrupt):
        ingest(None, store)
    monkeypatch.undo()
    assert len(store.catalog()) == 1
    assert not list(store.root.rglob("*.tmp")) and len(list(store.root.rglob("*.parquet"))) == 2


def test_leftover_temporary_files_are_invisible_to_readers(store):
    motion_id = ingest(None, store).added[0]
    partition = (store.root / store.row(motion_id)["path"]).parent
    (partition / f".{motion_id}.parquet.123.abcd.tmp").write_bytes(b"half a file")
    table = pads.dataset(store.root / "motions", format="parquet", partitioning="hive").to_table()
    assert table.num_rows == 300 * len(SAMPLE_LABELS)
    assert duckdb.connect().execute(f"SELECT count(*) FROM '{store.root}/motions/**/*.parquet'").fetchone()[0] == 300 * len(SAMPLE_LABELS)


def _ingest_worker(args: tuple[str, str]) -> int:
    location, root = args
    return len(ingest(location, MotionStore(root)).added)


def test_concurrent_ingests_do_not_corrupt_the_catalog(excerpts_dir, tmp_path):
    shared = csv_windows(excerpts_dir, tmp_path / "shared", 6)
    own = [csv_windows(excerpts_dir, tmp_path / f"own{i}", 4 + i) for i in range(3)]
    for i, folder in enumerate(own):  # make each worker's own windows distinct from the others'
        for path in folder.iterdir():
            path.write_text("\n".join(path.read_text().splitlines()[: 30 + i]) + "\n")
    root = str(tmp_path / "store")
    jobs = [(str(shared), root)] * 3 + [(str(folder), root) for folder in own]
    with multiprocessing.get_context("spawn").Pool(4) as pool:
        added = pool.map(_ingest_worker, jobs)
    catalog = MotionStore(root).catalog()
    assert sum(added) == len(catalog) == 6 + 4 + 5 + 6
    assert catalog["motion_id"].is_unique
    for motion_id in catalog["motion_id"]:
        MotionStore(root).load(motion_id)


def test_newer_store_schema_is_refused(tmp_path):
    root = tmp_path / "store"
    root.mkdir()
    (root / "info.json").write_text(json.dumps({"schema_version": SCHEMA_VERSION + 1}))
    with pytest.raises(XferError, match="newer than this toolkit"):
        MotionStore(root)


def test_unknown_motion_id_names_the_store(store):
    with pytest.raises(XferError, match="no motion 'nope' in store .*run `xfer ingest`"):
        store.load("nope")


def test_store_path_comes_from_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("XFER_STORE", str(tmp_path / "env-store"))
    assert MotionStore().root == tmp_path / "env-store"
    assert MotionStore(tmp_path / "explicit").root == tmp_path / "explicit"


def test_a_unique_id_prefix_names_a_motion(store):
    ingest(None, store)
    assert store.row("saytap-trot-forward")["label"] == "trot forward slowly"
    with pytest.raises(XferError, match="ambiguous"):
        store.row("saytap-trot-")


@pytest.mark.parametrize(("stage", "robot", "motion_id", "what"), [
    ("raw", "x/../../elsewhere", "m-1", "robot"),
    ("raw", "go1", "../../m-1", "motion id"),
    ("../raw", "go1", "m-1", "stage"),
])
def test_names_that_would_leave_the_store_are_refused(store, stage, robot, motion_id, what):
    with pytest.raises(XferError, match=f"{what} '.*': not a valid name"):
        store.motion_path(stage, robot, motion_id)



@pytest.mark.parametrize(("failing_write", "written"), [(1, "motion"), (2, "catalog")])
def test_a_full_disk_names_the_parquet_file_being_written(store, monkeypatch, failing_write, written):
    real_write = atomic.pq.write_table
    calls = {"n": 0}

    def disk_fills(table, handle, **kwargs):
        calls["n"] += 1  # writes: motion 1, catalog, ...
        if calls["n"] == failing_write:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))  # what a write through a handle raises: no file named
        return real_write(table, handle, **kwargs)

    monkeypatch.setattr(atomic.pq, "write_table", disk_fills)
    with pytest.raises(OSError) as raised:
        ingest(None, store)
    path = Path(raised.value.filename)
    folder = store.root if written == "catalog" else store.root / "motions" / "stage=raw" / "robot=go1"
    assert raised.value.errno == errno.ENOSPC and path.parent == folder and path.suffix == ".parquet"
    assert not list(store.root.rglob("*.tmp"))
