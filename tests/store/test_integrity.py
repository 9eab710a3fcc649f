"""`xfer store check` and `xfer store repair`: every problem found, the catalog rebuilt from the motion files,
nothing deleted but temporary files."""

from __future__ import annotations

import pandas as pd
from typer.testing import CliRunner

from robomimic_xfer.cli import app
from robomimic_xfer.loaders.ingest import ingest
from robomimic_xfer.store import MotionStore
from robomimic_xfer.store.catalog import write_catalog
from robomimic_xfer.store.integrity import check_store, repair_store
from robomimic_xfer.store.motion_store import file_metadata

runner = CliRunner()


def test_a_sound_store_checks_clean(store):
    ingest(None, store)
    report = check_store(store)
    assert report.problems == [] and report.motions == 3
    result = runner.invoke(app, ["store", "check", "--store", str(store.root)])
    assert result.exit_code == 0 and "3 motion(s), catalog and motion files agree" in result.output


def test_a_corrupt_catalog_is_rebuilt_from_the_motion_files(store):
    ids = ingest(None, store).added
    before = store.catalog().sort_values("motion_id").reset_index(drop=True)
    store.catalog_path.write_bytes(b"PAR1 torn")
    (store.root / "motions" / ".half.parquet.123.abcd.tmp").write_bytes(b"partial")
    checked = runner.invoke(app, ["store", "check", "--store", str(store.root)])
    assert checked.exit_code == 1 and "catalog: " in checked.output and "xfer store repair" in checked.output
    repaired = runner.invoke(app, ["store", "repair", "--store", str(store.root)])
    assert repaired.exit_code == 0, repaired.output
    assert "catalog rebuilt: 3 motion(s)" in repaired.output and "removed temporary file" in repaired.output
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
    assert report.unreadable == ["motions/stage=raw/robot=go1/junk.parquet"]
    repaired = repair_store(store)
    assert repaired.dropped == [ids[0]] and repaired.added == report.unlisted and repaired.unreadable == report.unreadable
    assert sorted(store.catalog()["motion_id"]) == sorted(ids[1:])
    assert (store.root / "motions" / "stage=raw" / "robot=go1" / "junk.parquet").exists()  # never deleted


def test_check_needs_a_store_folder(tmp_path):
    result = runner.invoke(app, ["store", "check", "--store", str(tmp_path)])
    assert result.exit_code == 1 and "no motion store there" in str(result.exception)
