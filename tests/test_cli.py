"""The ``xfer`` command line: help, ingest, motions, and errors with a non-zero exit and no traceback."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from robomimic_xfer.bench.executors import EXECUTORS
from robomimic_xfer.cli import app
from robomimic_xfer.loaders import LOADERS
from robomimic_xfer.retarget.methods import RETARGET_METHODS
from robomimic_xfer.store import MotionStore
from tests.conftest import SAMPLE_LABELS

runner = CliRunner()
VERBS = ("ingest", "motions")


def _xfer(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "robomimic_xfer", *args], capture_output=True, text=True, env=env)


@pytest.mark.parametrize("verb", VERBS)
def test_every_verb_has_help(verb):
    result = runner.invoke(app, [verb, "--help"])
    assert result.exit_code == 0 and "--store" in result.output


def test_top_level_help_lists_the_verbs():
    result = runner.invoke(app, ["--help"])
    assert result.exit_code == 0 and all(verb in result.output for verb in VERBS)


def test_ingest_the_bundled_sample_then_list_and_filter(tmp_path):
    store = str(tmp_path / "store")
    result = runner.invoke(app, ["ingest", "--store", store])
    assert result.exit_code == 0, result.output
    assert f"{len(SAMPLE_LABELS)} motion(s) added" in result.output
    listed = runner.invoke(app, ["motions", "--store", store, "--json"])
    rows = [json.loads(line) for line in listed.output.splitlines()]
    assert {row["label"] for row in rows} == set(SAMPLE_LABELS)
    assert "0 motion(s)" in runner.invoke(app, ["motions", "--store", store, "--robot", "solo8"]).output
    filtered = runner.invoke(app, ["motions", "--store", store, "--stage", "raw", "--source", "utokyo_saytap"]).output
    assert f"{len(SAMPLE_LABELS)} motion(s)" in filtered


def test_store_from_environment_and_errors_exit_non_zero(tmp_path):
    env = {"XFER_STORE": str(tmp_path / "env-store"), "PATH": ""}
    missing = _xfer("ingest", "--from", str(tmp_path / "nowhere"), env=env)
    assert missing.returncode == 1
    assert "error:" in missing.stderr and "nowhere: no such file or directory" in missing.stderr
    assert "Traceback" not in missing.stderr
    bad_stage = _xfer("motions", "--stage", "cooked", env=env)
    assert bad_stage.returncode == 1 and "expected one of raw, processed, retargeted" in bad_stage.stderr
    assert not (tmp_path / "env-store" / "catalog.parquet").exists()


def test_skip_bad_reports_and_exits_zero(tmp_path, excerpts_dir):
    folder = tmp_path / "mixed"
    folder.mkdir()
    (folder / "good.csv").write_text((excerpts_dir / "trot_forward_slowly.csv").read_text())
    (folder / "bad.csv").write_text("1,2\n")
    store = str(tmp_path / "store")
    failed = runner.invoke(app, ["ingest", "--from", str(folder), "--store", store])
    assert failed.exit_code != 0
    result = runner.invoke(app, ["ingest", "--from", str(folder), "--store", store, "--skip-bad"])
    assert result.exit_code == 0 and "1 motion(s) added" in result.output and "1 bad episode(s) skipped" in result.output


def test_commands_that_do_not_read_rlds_do_not_import_tensorflow(tmp_path):
    (tmp_path / "info.json").write_text(json.dumps({"schema_version": 1}))  # an empty store
    code = (
        "import sys\n"
        "from typer.testing import CliRunner\n"
        "from robomimic_xfer.cli import app\n"
        f"result = CliRunner().invoke(app, ['motions', '--store', {str(tmp_path)!r}])\n"
        "assert result.exit_code == 0, result.output\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('tensorflow', 'tensorflow_datasets')))\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "[]"


def test_process_and_retarget_verbs_on_the_sample(tmp_path):
    store = str(tmp_path / "store")
    runner.invoke(app, ["ingest", "--store", store])
    result = runner.invoke(app, ["retarget", "--robot", "solo8", "--store", store, "--motion", _first_raw(store)])
    assert result.exit_code == 0, result.output
    assert "saytap-solo8-mask-" in result.output and "OL non-foot" in result.output
    second_raw = MotionStore(store).catalog(stage="raw")["motion_id"].iloc[1]  # one more: each replay takes a second or two
    processed = runner.invoke(app, ["process", "--store", store, "--motion", second_raw])
    assert processed.exit_code == 0 and "saytap-processed-" in processed.output
    missing = _xfer("retarget", "--robot", "solo8", "--store", store, "--motion", "nope")
    assert missing.returncode == 1 and "no motion 'nope'" in missing.stderr


def _first_raw(store: str) -> str:
    return MotionStore(store).catalog(stage="raw")["motion_id"].iloc[0]


def test_a_store_that_is_not_one_is_an_error_not_an_empty_store(tmp_path):
    missing = runner.invoke(app, ["retarget", "--robot", "solo8", "--store", str(tmp_path / "nowhere")])
    assert missing.exit_code == 1 and "does not exist: `xfer ingest --store" in str(missing.exception)
    (tmp_path / "file").write_text("")
    a_file = runner.invoke(app, ["motions", "--store", str(tmp_path / "file")])
    assert a_file.exit_code == 1 and "a file, not a store folder" in str(a_file.exception)
    (tmp_path / "empty").mkdir()
    empty = runner.invoke(app, ["motions", "--store", str(tmp_path / "empty")])
    assert empty.exit_code == 1 and "is not a motion store (no info.json or catalog.parquet)" in str(empty.exception)
    store = tmp_path / "store"
    assert runner.invoke(app, ["ingest", "--store", str(store)]).exit_code == 0
    (store / "catalog.parquet").write_bytes(b"PAR1 torn")
    corrupt = runner.invoke(app, ["motions", "--store", str(store)])
    assert corrupt.exit_code == 1 and "catalog.parquet: not a readable motion catalog" in str(corrupt.exception)


def test_an_unforeseen_failure_is_reported_as_a_bug(monkeypatch, capsys):
    import robomimic_xfer.cli as cli

    def broken():
        raise RuntimeError("something nobody foresaw")

    monkeypatch.setattr(cli, "app", broken)
    with pytest.raises(SystemExit) as stopped:
        cli.main()
    stderr = capsys.readouterr().err
    assert stopped.value.code == 2 and "RuntimeError: something nobody foresaw" in stderr and "This is a bug in robomimic-xfer" in stderr


@pytest.mark.parametrize("verb", [["eval", "--baseline", "open-loop", "--robot", "solo8", "--motion", "m"], ["view", "m"]])
def test_an_output_path_that_cannot_be_a_file_is_refused_first(tmp_path, verb):
    option = "--out" if verb[0] == "eval" else "--save"
    folder = runner.invoke(app, [*verb, option, str(tmp_path), "--store", str(tmp_path / "no-store")])
    assert folder.exit_code == 1 and f"{option} {tmp_path}: a folder; give a file name" in str(folder.exception)
    (tmp_path / "file").write_text("")
    under_a_file = runner.invoke(app, [*verb, option, str(tmp_path / "file" / "result"), "--store", str(tmp_path / "no-store")])
    assert under_a_file.exit_code == 1 and "is a file, not a folder" in str(under_a_file.exception)


def test_an_os_error_such_as_a_full_disk_is_one_line(monkeypatch, capsys):
    import errno

    import robomimic_xfer.cli as cli

    def full_disk():
        raise OSError(errno.ENOSPC, "No space left on device", "/data/store/catalog.parquet")

    monkeypatch.setattr(cli, "app", full_disk)
    with pytest.raises(SystemExit) as stopped:
        cli.main()
    stderr = capsys.readouterr().err
    assert stopped.value.code == 1 and "error: /data/store/catalog.parquet: No space left on device" in stderr
    assert "Traceback" not in stderr


@pytest.mark.parametrize(("verb", "names"), [
    ("retarget", list(RETARGET_METHODS)), ("train", list(RETARGET_METHODS)), ("bench", list(EXECUTORS)), ("ingest", list(LOADERS)),
])
def test_option_help_lists_every_registered_name(verb, names):
    output = runner.invoke(app, [verb, "--help"], terminal_width=400).output
    assert all(name in output for name in names), (verb, names)


def test_a_backend_or_device_that_cannot_run_is_an_error_before_any_work(tmp_path):
    common = ["train", "--robot", "solo8", "--motion", "any", "--store", str(tmp_path / "nowhere")]
    unknown = runner.invoke(app, common + ["--backend", "jax"])
    assert unknown.exit_code == 1 and "--backend 'jax': expected one of mujoco, warp" in str(unknown.exception)
    cpu_only = runner.invoke(app, common + ["--device", "cuda:0"])
    assert cpu_only.exit_code == 1 and "the mujoco backend runs on the CPU" in str(cpu_only.exception)
    evaluated = runner.invoke(app, ["eval", str(tmp_path), "--backend", "mujoco", "--device", "cuda:1", "--store", str(tmp_path)])
    assert evaluated.exit_code == 1 and "the mujoco backend runs on the CPU" in str(evaluated.exception)
    assert not (tmp_path / "nowhere").exists()


def _main(monkeypatch, capsys, *args: str) -> tuple[int, str]:
    """Run ``xfer ARGS`` through the console entry point: its exit status and what it printed on stderr."""
    import robomimic_xfer.cli as cli

    monkeypatch.setattr(sys, "argv", ["xfer", *args])
    with pytest.raises(SystemExit) as stopped:
        cli.main()
    return stopped.value.code, capsys.readouterr().err


def _ingested(tmp_path):
    from robomimic_xfer.loaders.ingest import ingest

    store = MotionStore(tmp_path / "store")
    return store, ingest(None, store).added[0]


def test_a_catalog_path_outside_the_store_is_refused_by_every_reader(tmp_path, monkeypatch, capsys):
    from robomimic_xfer.store.catalog import write_catalog
    from robomimic_xfer.store.motion_store import file_metadata

    store, motion_id = _ingested(tmp_path)
    (tmp_path / "outside").mkdir()
    (tmp_path / "outside" / "x.parquet").write_bytes((store.root / store.row(motion_id)["path"]).read_bytes())
    rows = store.catalog()
    rows.loc[rows["motion_id"] == motion_id, "path"] = "../outside/x.parquet"
    write_catalog(rows, store.catalog_path, file_metadata())
    for verb in (["eval", "--baseline", "open-loop", "--robot", "solo8", "--motion", motion_id, "--out", str(tmp_path / "r.json")],
                 ["retarget", "--robot", "solo8", "--motion", motion_id], ["export", str(tmp_path / "out"), "--robot", "go1", "--stage", "raw"]):
        code, stderr = _main(monkeypatch, capsys, *verb, "--store", str(store.root))
        assert code == 1 and len(stderr.strip().splitlines()) == 1, (verb, stderr)
        assert f"catalog.parquet, motion {motion_id}: path '../outside/x.parquet' leads outside the store" in stderr
    assert not (tmp_path / "r.json").exists() and not (tmp_path / "out").exists()


def test_a_motion_file_of_the_wrong_column_type_is_a_one_line_error_naming_it(tmp_path, monkeypatch, capsys):
    import pyarrow as pa
    import pyarrow.compute as pc
    import pyarrow.parquet as pq

    store, motion_id = _ingested(tmp_path)
    path = store.root / store.row(motion_id)["path"]
    table = pq.read_table(path)
    index = table.schema.get_field_index("joint_pos_FL_HAA")
    pq.write_table(table.set_column(index, "joint_pos_FL_HAA", pc.cast(table.column(index), pa.string())), path)
    for verb in (["eval", "--baseline", "open-loop", "--robot", "solo8", "--motion", motion_id], ["retarget", "--robot", "solo8", "--motion", motion_id]):
        code, stderr = _main(monkeypatch, capsys, *verb, "--store", str(store.root))
        assert code == 1 and len(stderr.strip().splitlines()) == 1 and "Traceback" not in stderr, (verb, stderr)
        assert f"{path}: not a readable frame file of motion {motion_id} (column joint_pos_FL_HAA is string, expected double)" in stderr
    path.write_bytes(b"not parquet")
    code, stderr = _main(monkeypatch, capsys, "retarget", "--robot", "solo8", "--motion", motion_id, "--store", str(store.root))
    assert code == 1 and f"{path}: not a readable frame file of motion {motion_id} (ArrowInvalid: " in stderr


def test_a_full_disk_while_ingesting_names_the_file(tmp_path, monkeypatch, capsys):
    import errno
    import os

    from robomimic_xfer import atomic

    def full_disk(table, handle, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))  # a write through a handle names no file

    monkeypatch.setattr(atomic.pq, "write_table", full_disk)
    code, stderr = _main(monkeypatch, capsys, "ingest", "--store", str(tmp_path / "store"))
    assert code == 1 and len(stderr.strip().splitlines()) == 1 and "Traceback" not in stderr
    assert re.search(r"error: \S+/store/motions/stage=raw/robot=go1/saytap-\S+\.parquet: No space left on device", stderr), stderr


@pytest.mark.parametrize(("location", "fmt"), [
    ("http://example.com/saytap", None), ("https://example.com/clip.json", "deepmimic"), ("s3://bucket/rlds", "rlds"),
    ("gs://bucket/clips", "saytap-csv"), ("file:///tmp/x.csv", None),
])
def test_a_url_to_ingest_is_refused_as_a_url_not_reported_missing(tmp_path, location, fmt):
    result = runner.invoke(app, ["ingest", "--from", location, *(["--format", fmt] if fmt else []), "--store", str(tmp_path / "store")])
    assert result.exit_code == 1 and f"{location}: URLs are not supported: give a local path" in str(result.exception)
    assert not (tmp_path / "store").exists()


def test_an_rlds_shard_outside_the_dataset_folder_is_refused(sample_copy, tmp_path):
    info_path = sample_copy / "dataset_info.json"
    info = json.loads(info_path.read_text())
    for split in info["splits"]:
        split["filepathTemplate"] = "../../outside/" + split["filepathTemplate"]
    info_path.write_text(json.dumps(info))
    (tmp_path / "outside").mkdir()
    for shard in sample_copy.glob("*.tfrecord*"):
        shard.rename(tmp_path / "outside" / shard.name)
    result = runner.invoke(app, ["ingest", "--from", str(sample_copy), "--store", str(tmp_path / "store")])
    assert result.exit_code == 1, result.output
    assert f"{info_path}: a shard of split 'train' leads outside the RLDS dataset folder" in str(result.exception)
    assert not (tmp_path / "store" / "catalog.parquet").exists()


def test_export_takes_a_motion_source_as_a_shipped_card_name_never_a_path(tmp_path):
    import yaml

    from robomimic_xfer.loaders.card import card_path
    from robomimic_xfer.store.catalog import write_catalog
    from robomimic_xfer.store.motion_store import file_metadata

    store, _ = _ingested(tmp_path)
    elsewhere = tmp_path / "elsewhere.yaml"
    elsewhere.write_text(yaml.safe_dump(yaml.safe_load(card_path("utokyo_saytap").read_text()) | {"attribution": "READ FROM OUTSIDE"}))
    rows = store.catalog()
    for source in (str(elsewhere), f"../../../../../../../../../..{elsewhere.with_suffix('')}"):
        write_catalog(rows.assign(source=source), store.catalog_path, file_metadata())
        out = tmp_path / f"export-{len(source)}"
        result = runner.invoke(app, ["export", str(out), "--robot", "go1", "--stage", "raw", "--store", str(store.root)])
        assert result.exit_code == 0, result.output
        readme = (out / "README.md").read_text()
        assert "READ FROM OUTSIDE" not in readme and f"source {source}" in readme
