"""The run directory's rules without training: new runs never overwrite, metrics survive a torn line, resume points."""

from __future__ import annotations

import errno
import json
import os

import pytest

from robomimic_xfer.errors import XferError
from robomimic_xfer.run_dir import RunDir, prepare_new_run, resume_point


def write_lines(run: RunDir, iterations, torn: str = "") -> None:
    run.path.mkdir(parents=True, exist_ok=True)
    run.metrics_path.write_text("".join(json.dumps({"iteration": i}) + "\n" for i in iterations) + torn)


def test_a_torn_last_metrics_line_is_skipped_and_a_bad_earlier_one_named(tmp_path):
    run = RunDir(tmp_path / "run")
    write_lines(run, [0, 1], torn='{"iteration": 2, "coll')
    assert [line["iteration"] for line in run.metrics()] == [0, 1]
    run.metrics_path.write_text('{"iteration": 0}\nnot json\n{"iteration": 2}\n')
    with pytest.raises(XferError, match=r"metrics.jsonl, line 2: not a JSON metrics line"):
        run.metrics()


def test_metrics_are_cut_back_to_a_checkpoint_and_appended_whole(tmp_path):
    run = RunDir(tmp_path / "run")
    write_lines(run, [0, 1, 2, 3], torn='{"iter')
    run.keep_metrics_until(1)
    assert run.metrics_path.read_text() == '{"iteration": 0}\n{"iteration": 1}\n'  # the torn line is gone too
    run.append_metrics({"iteration": 2})
    assert [line["iteration"] for line in run.metrics()] == [0, 1, 2]
    branch = RunDir(tmp_path / "branch")
    branch.path.mkdir()
    branch.keep_metrics_until(0, run.metrics())
    assert [line["iteration"] for line in branch.metrics()] == [0]


def test_a_new_run_refuses_a_folder_with_content_and_force_moves_it_aside(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "config.json").write_text("my own config")
    (mine / "policy.pt").write_text("my own policy")
    with pytest.raises(XferError, match=r"is a run already: `--resume .*mine` continues it, pick another folder, or --force"):
        prepare_new_run(mine)
    (mine / "config.json").unlink()
    with pytest.raises(XferError, match="is not empty and not a run: pick another folder, or --force"):
        prepare_new_run(mine)
    assert (mine / "policy.pt").read_text() == "my own policy"  # refused: untouched
    aside = prepare_new_run(mine, force=True)
    assert aside is not None and (aside / "policy.pt").read_text() == "my own policy"
    assert mine.is_dir() and not any(mine.iterdir())
    assert prepare_new_run(mine) is None and prepare_new_run(tmp_path / "new" / "run") is None  # empty or missing: fine
    (tmp_path / "file").write_text("")
    with pytest.raises(XferError, match="a file, not a folder"):
        prepare_new_run(tmp_path / "file")


def test_resume_points_a_run_or_a_checkpoint_and_odd_names_are_errors(tmp_path):
    run = RunDir(tmp_path / "run")
    run.path.mkdir()
    run.config_path.write_text("{}")
    with pytest.raises(XferError, match="no checkpoints/model_<iteration>.pt in it"):
        resume_point(run.path)
    for iteration in (2, 10, 9):
        run.checkpoint_path(iteration).parent.mkdir(exist_ok=True)
        run.checkpoint_path(iteration).write_bytes(b"")
    (run.path / "checkpoints" / "model_final.pt").write_bytes(b"")  # not ours: ignored
    (run.path / "checkpoints" / ".model_11.pt.123.tmp").write_bytes(b"")  # a save cut short: ignored
    point = resume_point(run.path)
    assert point.iteration == 10 and point.run == run
    assert [i for i, _ in run.checkpoints()] == [2, 9, 10]
    assert resume_point(run.checkpoint_path(2)).iteration == 2 and resume_point(run.checkpoint_path(2)).run == run
    with pytest.raises(XferError, match="a checkpoint is named model_<iteration>.pt"):
        resume_point(run.path / "checkpoints" / "model_final.pt")
    with pytest.raises(XferError, match="no such run directory or checkpoint"):
        resume_point(tmp_path / "missing.pt")


def test_run_config_errors_name_the_file(tmp_path):
    run = RunDir(tmp_path)
    with pytest.raises(XferError, match="not a run directory"):
        run.read_config()
    run.config_path.write_text("[1, 2]")
    with pytest.raises(XferError, match="config.json: expected a JSON object"):
        run.read_config()
    run.config_path.write_text('{"robot": "solo8"}')
    with pytest.raises(XferError, match="config.json: missing robot_yaml, motion_ids, task"):
        run.read_config()


def _full_disk(*args, **kwargs):
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))  # as a write or fsync on a full disk: no file named


@pytest.mark.parametrize(("write", "written"), [
    (lambda run: run.write_config({"robot": "solo8"}), "config.json"),
    (lambda run: run.write_pca({"mean": [0.0]}), "pca.json"),
    (lambda run: run.append_metrics({"iteration": 0}), "metrics.jsonl"),
    (lambda run: run.keep_metrics_until(0, [{"iteration": 0}]), "metrics.jsonl"),
    (lambda run: run.save_checkpoint(3, lambda path: open(path, "wb").close()), "checkpoints/model_3.pt"),
])
def test_a_full_disk_names_the_file_being_written(tmp_path, monkeypatch, write, written):
    run = RunDir(tmp_path / "run")
    run.path.mkdir()
    monkeypatch.setattr(os, "fsync", _full_disk)
    with pytest.raises(OSError) as raised:
        write(run)
    assert raised.value.errno == errno.ENOSPC and raised.value.filename == str(run.path / written)
    assert not list(run.path.rglob("*.tmp"))
