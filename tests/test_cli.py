"""The ``xfer`` command line: help, ingest, motions, and errors with a non-zero exit and no traceback."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from robomimic_xfer.bench.executors import EXECUTORS
from robomimic_xfer.cli import app
from robomimic_xfer.loaders import LOADERS
from robomimic_xfer.retarget.methods import RETARGET_METHODS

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
    assert "3 motion(s) added" in result.output
    listed = runner.invoke(app, ["motions", "--store", store, "--json"])
    rows = [json.loads(line) for line in listed.output.splitlines()]
    assert {row["label"] for row in rows} == {"trot forward slowly", "trot backward slowly", "bound forward slowly"}
    assert "0 motion(s)" in runner.invoke(app, ["motions", "--store", store, "--robot", "solo8"]).output
    assert "3 motion(s)" in runner.invoke(app, ["motions", "--store", store, "--stage", "raw", "--source", "utokyo_saytap"]).output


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
    processed = runner.invoke(app, ["process", "--store", store])
    assert processed.exit_code == 0 and "saytap-processed-" in processed.output
    missing = _xfer("retarget", "--robot", "solo8", "--store", store, "--motion", "nope")
    assert missing.returncode == 1 and "no motion 'nope'" in missing.stderr


def _first_raw(store: str) -> str:
    from robomimic_xfer.store import MotionStore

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
