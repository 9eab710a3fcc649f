"""The SayTap CSV loader on the real excerpts, and its bad-input errors."""

from __future__ import annotations

import re

import numpy as np
import pytest
import yaml

from robomimic_xfer.loaders.card import card_path
from robomimic_xfer.errors import BadInputError, XferError
from robomimic_xfer.loaders.ingest import IngestError, ingest
from robomimic_xfer.loaders import detect_format
from tests.conftest import EXCERPT_FILES


def test_real_excerpts_ingest_with_labels_from_file_names(excerpts_dir, store):
    report = ingest(str(excerpts_dir), store)
    files = sorted(excerpts_dir.glob("*.csv"))  # the folder grows as excerpts are added: every one of them, each once
    assert len(report.added) == len(files) and not report.bad
    rows = store.catalog().set_index("label")
    assert set(rows.index) == {path.stem.replace("_", " ") for path in files}
    assert {"trot forward slowly", "trot backward slowly", "bound forward slowly"} <= set(rows.index)
    assert (rows["num_frames"] == 300).all() and (rows["robot"] == "go1").all()
    motion = store.load(rows.loc["bound forward slowly", "motion_id"])
    recorded = np.loadtxt(excerpts_dir / "bound_forward_slowly.csv", delimiter=",")
    np.testing.assert_allclose(motion.field("joint_pos"), recorded[:, 6:18] + [0.0, 0.8, -1.7] * 4)
    np.testing.assert_allclose(motion.field("joint_vel"), recorded[:, 18:30])


def test_format_is_detected_from_the_path(excerpts_dir):
    assert detect_format(str(excerpts_dir)) == "saytap-csv"
    assert detect_format(str(excerpts_dir / EXCERPT_FILES[0])) == "saytap-csv"


def _write(tmp_path, excerpts_dir, edit):
    lines = (excerpts_dir / EXCERPT_FILES[0]).read_text().splitlines()[:20]
    path = tmp_path / "edited.csv"
    path.write_text("\n".join(edit(lines)) + "\n")
    return path


def test_wrong_column_count_names_file_and_row(tmp_path, excerpts_dir, store):
    path = _write(tmp_path, excerpts_dir, lambda lines: lines[:5] + [lines[5].rsplit(",", 1)[0]] + lines[6:])
    with pytest.raises(IngestError, match=r"edited.csv: row 6 has 29 columns, expected 30"):
        ingest(str(path), store)
    assert store.catalog().empty


@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
def test_non_finite_value_names_step_and_column(tmp_path, excerpts_dir, store, value):
    def poison(lines):
        cells = lines[3].split(",")
        cells[20] = value
        return lines[:3] + [",".join(cells)] + lines[4:]

    with pytest.raises(IngestError, match=r"edited.csv: step 3, row\[20\]: .*expected a finite number"):
        ingest(str(_write(tmp_path, excerpts_dir, poison)), store)


def test_text_in_a_number_column(tmp_path, excerpts_dir, store):
    path = _write(tmp_path, excerpts_dir, lambda lines: lines[:2] + ["x" + lines[2]] + lines[3:])
    with pytest.raises(IngestError, match=r"edited.csv: row 3, column 1: 'x[-\d.e]+', expected a number"):
        ingest(str(path), store)


@pytest.mark.parametrize("value", ["0_1", "1_000.5", "\u0661", "true", "0x1", ""])  # float() reads the first three
def test_a_cell_is_a_number_only_when_written_as_a_decimal(tmp_path, excerpts_dir, store, value):
    def poison(lines):
        cells = lines[3].split(",")
        cells[20] = value
        return lines[:3] + [",".join(cells)] + lines[4:]

    with pytest.raises(IngestError, match=re.escape(f"edited.csv: row 4, column 21: {value!r}, expected a number")):
        ingest(str(_write(tmp_path, excerpts_dir, poison)), store)
    assert store.catalog().empty


def test_empty_file_and_missing_path(tmp_path, store):
    (tmp_path / "empty.csv").write_text("")
    with pytest.raises(IngestError, match="empty.csv: empty episode"):
        ingest(str(tmp_path / "empty.csv"), store)
    with pytest.raises(BadInputError, match="no such file or directory"):
        ingest(str(tmp_path / "nowhere.csv"), store)


def test_binary_file_is_not_read_as_text(tmp_path, store):
    (tmp_path / "binary.csv").write_bytes(bytes(range(256)))
    with pytest.raises(IngestError, match="binary.csv: not a text file"):
        ingest(str(tmp_path / "binary.csv"), store)


def test_skip_bad_stores_the_good_files_of_a_folder(tmp_path, excerpts_dir, store):
    folder = tmp_path / "mixed"
    folder.mkdir()
    (folder / "good.csv").write_text((excerpts_dir / EXCERPT_FILES[1]).read_text())
    (folder / "short.csv").write_text("1,2,3\n")
    report = ingest(str(folder), store, skip_bad=True)
    assert len(report.added) == 1 and "short.csv" in str(report.bad[0])
    assert list(store.catalog()["label"]) == ["good"]


@pytest.mark.parametrize(("column", "value", "message"), [
    (6, "1e308", r"step 3, joint_pos_FL_HAA: 1e\+308, expected at most 6.28319 in magnitude"),
    (18, "-5000", r"step 3, joint_vel_FL_HAA: -5000, expected at most 200 in magnitude"),
])
def test_physically_absurd_values_are_refused(tmp_path, excerpts_dir, store, column, value, message):
    def poison(lines):
        cells = lines[3].split(",")
        cells[column] = value
        return lines[:3] + [",".join(cells)] + lines[4:]

    with pytest.raises(IngestError, match=r"edited.csv: " + message):
        ingest(str(_write(tmp_path, excerpts_dir, poison)), store)
    assert store.catalog().empty


def test_absurd_frame_rates_are_refused(tmp_path, excerpts_dir, store):
    card = yaml.safe_load(card_path("utokyo_saytap").read_text()) | {"fps": 1e300}
    (tmp_path / "card.yaml").write_text(yaml.safe_dump(card))
    with pytest.raises(IngestError, match=r"1e\+300 frames per second, expected 1-2000"):
        ingest(str(excerpts_dir / EXCERPT_FILES[0]), store, dataset=str(tmp_path / "card.yaml"))


def test_an_input_without_motions_is_an_error_even_with_skip_bad(tmp_path, store, monkeypatch):
    folder = tmp_path / "all-bad"
    folder.mkdir()
    (folder / "bad.csv").write_text("1,2\n")
    with pytest.raises(IngestError, match="bad.csv"):
        ingest(str(folder), store, skip_bad=True)  # nothing good to store: not a success with 0 added
    monkeypatch.setattr("robomimic_xfer.loaders.ingest.read_motions", lambda *args: ([], []))
    with pytest.raises(XferError, match="all-bad: no motion episodes in it"):
        ingest(str(folder), store)
    assert store.catalog().empty


def test_an_episode_past_the_frame_limit_is_refused(tmp_path, excerpts_dir, store, monkeypatch):
    monkeypatch.setattr("robomimic_xfer.loaders.saytap_csv.MAX_FRAMES", 10)
    monkeypatch.setattr("robomimic_xfer.loaders.saytap_csv.BLOCK_ROWS", 4)  # read in blocks, refused as it goes
    with pytest.raises(IngestError, match="edited.csv: more than 10 rows, expected an episode of at most that many steps"):
        ingest(str(_write(tmp_path, excerpts_dir, lambda lines: lines)), store)  # 20 rows
    assert store.catalog().empty
