"""`xfer store check` and `xfer store repair`: every problem found, the catalog rebuilt from the motion files,
nothing deleted but temporary files."""

from __future__ import annotations

import re
import shutil

import pandas as pd
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq
import pytest
from typer.testing import CliRunner

from robomimic_xfer.cli import app
from robomimic_xfer.errors import XferError
from robomimic_xfer.loaders.ingest import ingest
from robomimic_xfer.store import MotionStore
from robomimic_xfer.store.catalog import write_catalog
from robomimic_xfer.store.integrity import check_store, repair_store
from robomimic_xfer.store.motion_store import file_metadata
from tests.conftest import SAMPLE_LABELS

runner = CliRunner()


def test_a_sound_store_checks_clean(store):
    ingest(None, store)
    report = check_store(store)
    assert report.problems == [] and report.motions == len(SAMPLE_LABELS)
    result = runner.invoke(app, ["store", "check", "--store", str(store.root)])
    assert result.exit_code == 0 and f"{len(SAMPLE_LABELS)} motion(s), catalog and motion files agree" in result.output


def test_a_corrupt_catalog_is_rebuilt_from_the_motion_files(store):
    ids = ingest(None, store).added
    before = store.catalog().sort_values("motion_id").reset_index(drop=True)
    store.catalog_path.write_bytes(b"PAR1 torn")
    (store.root / "motions" / ".half.parquet.123.abcd.tmp").write_bytes(b"partial")
    checked = runner.invoke(app, ["store", "check", "--store", str(store.root)])
    assert checked.exit_code == 1 and "catalog: " in checked.output and "xfer store repair" in checked.output
    repaired = runner.invoke(app, ["store", "repair", "--store", str(store.root)])
    assert repaired.exit_code == 0, repaired.output
    assert f"catalog rebuilt: {len(SAMPLE_LABELS)} motion(s)" in repaired.output and "removed temporary file" in repaired.output
    after = MotionStore(store.root).catalog().sort_values("motion_id").reset_index(drop=True)
    pd.testing.assert_frame_equal(before, after)
    assert [p.read_bytes() for p in store.root.glob("catalog.parquet.old-*")] == [b"PAR1 torn"]  # kept aside
    assert check_store(store).problems == [] and store.load(ids[0]).num_frames > 0


def test_missing_and_unlisted_files_are_found_and_repaired(store):
    ids = ingest(None, store).added
    gone = store.root / store.row(ids[0])["path"]
    gone.unlink()
    unlisted = store.root / store.row(ids[1])["path"]
    rows = store.catalog()
    write_catalog(rows[rows["motion_id"] != ids[1]], store.catalog_path, file_metadata())  # as if killed before its row
    (store.root / "motions" / "stage=raw" / "robot=go1" / "junk.parquet").write_bytes(b"not parquet")
    report = check_store(store)
    assert report.missing_files == [ids[0]] and report.unlisted == [unlisted.relative_to(store.root).as_posix()]
    assert list(report.unreadable) == ["motions/stage=raw/robot=go1/junk.parquet"]
    repaired = repair_store(store)
    assert repaired.dropped == [ids[0]] and repaired.added == report.unlisted and repaired.unreadable == list(report.unreadable)
    assert sorted(store.catalog()["motion_id"]) == sorted(ids[1:])
    assert (store.root / "motions" / "stage=raw" / "robot=go1" / "junk.parquet").exists()  # never deleted


def test_check_needs_a_store_folder(tmp_path):
    result = runner.invoke(app, ["store", "check", "--store", str(tmp_path)])
    assert result.exit_code == 1 and "no motion store there" in str(result.exception)


def _rewrite(path, change) -> None:
    """Rewrite a Parquet file through ``change`` (table -> table), keeping its metadata."""
    table = pq.read_table(path)
    pq.write_table(change(table).replace_schema_metadata(table.schema.metadata), path)


@pytest.mark.parametrize("outside", ["../outside/x.parquet", "ABSOLUTE"])
def test_a_row_whose_path_leaves_the_store_is_refused_and_reported_as_escaping(store, tmp_path, outside):
    motion_id = ingest(None, store).added[0]
    own = store.root / store.row(motion_id)["path"]
    target = tmp_path / "outside" / "x.parquet"
    target.parent.mkdir()
    shutil.copy(own, target)  # a readable motion file, outside the store
    outside = str(target) if outside == "ABSOLUTE" else outside
    rows = store.catalog()
    rows.loc[rows["motion_id"] == motion_id, "path"] = outside
    write_catalog(rows, store.catalog_path, file_metadata())
    with pytest.raises(XferError, match=re.escape(f"catalog.parquet, motion {motion_id}: path {outside!r} leads outside the store")):
        store.load(motion_id)
    report = check_store(store)
    assert report.escaping == {motion_id: outside} and motion_id not in report.missing_files
    assert f"listed with a path outside the store: {motion_id} ({outside})" in report.problems
    checked = runner.invoke(app, ["store", "check", "--store", str(store.root)])
    assert checked.exit_code == 1 and "path outside the store" in checked.output
    repaired = repair_store(store)
    assert repaired.escaping == [motion_id] and repaired.added == [own.relative_to(store.root).as_posix()]
    assert store.load(motion_id).num_frames > 0 and check_store(store).problems == []


def _string_joint_column(table: pa.Table) -> pa.Table:
    index = table.schema.get_field_index("joint_pos_FL_HAA")
    return table.set_column(index, "joint_pos_FL_HAA", pc.cast(table.column(index), pa.string()))


@pytest.mark.parametrize(("damage", "why"), [
    (lambda path: path.write_bytes(b"not parquet at all"), "ArrowInvalid: "),
    (lambda path: _rewrite(path, _string_joint_column), "column joint_pos_FL_HAA is string, expected double"),
    (lambda path: _rewrite(path, lambda t: t.append_column("colour", pa.array(["red"] * len(t)))), "unknown column colour"),
    (lambda path: _rewrite(path, lambda t: t.drop_columns(["frame"])), "no column frame"),
], ids=["not-parquet", "string-joint", "unknown-column", "no-frame"])
def test_a_motion_file_that_is_not_one_is_found_and_reading_it_is_an_error_naming_it(store, damage, why):
    motion_id = ingest(None, store).added[0]
    path = store.root / store.row(motion_id)["path"]
    damage(path)
    relative = path.relative_to(store.root).as_posix()
    report = check_store(store)
    assert why in report.unreadable[relative] and any(line.startswith(f"unreadable motion file: {relative} (") for line in report.problems)
    with pytest.raises(XferError, match=f"{re.escape(str(path))}: not a readable frame file of motion {motion_id} \\(.*{re.escape(why)}"):
        store.load(motion_id)
    assert relative in repair_store(store).unreadable and motion_id not in set(store.catalog()["motion_id"])


@pytest.mark.parametrize(("change", "why"), [
    (lambda t: t.set_column(t.schema.get_field_index("fps"), "fps", pc.cast(t.column("fps"), pa.string())), "column fps is string, expected double"),
    (lambda t: t.set_column(t.schema.get_field_index("num_frames"), "num_frames", pc.cast(t.column("num_frames"), pa.float64())),
     "column num_frames is double, expected int64"),
    (lambda t: t.drop_columns(["content_hash"]), "no column content_hash"),
    (lambda t: t.set_column(t.schema.get_field_index("label"), "label", pa.array([None] * len(t), pa.string())), "column label has empty values"),
    (lambda t: t.set_column(t.schema.get_field_index("robot"), "robot", pa.array(["../../robots/x"] * len(t))),
     "robot '../../robots/x': not a valid name"),
], ids=["fps-string", "frames-double", "no-hash", "null-label", "robot-path"])
def test_a_catalog_column_of_the_wrong_type_is_found_and_reading_it_is_an_error(store, change, why):
    ingest(None, store)
    _rewrite(store.catalog_path, change)
    with pytest.raises(XferError, match=f"catalog.parquet: not a readable motion catalog \\(.*{re.escape(why)}.*\\); .*xfer store repair"):
        store.catalog()
    assert why in check_store(store).catalog_error
    repair_store(store)
    assert check_store(store).problems == []
