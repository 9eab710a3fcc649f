"""The built wheel carries the shipped robots, dataset cards, bundled sample and suites, and works outside the
repository: installed into a fresh virtual environment (reusing this one's dependencies), run from an empty folder."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from robomimic_xfer.bench.suite import LEADERBOARDS_DIR, load_suite
from tests.conftest import SAMPLE_LABELS

ROOT = Path(__file__).resolve().parents[1]


def run(command: list[str], cwd: Path, env: dict | None = None) -> subprocess.CompletedProcess:
    result = subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True)
    assert result.returncode == 0, f"{' '.join(command)}\n{result.stdout}\n{result.stderr}"
    return result


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    """The bin folder of a fresh virtual environment with only the wheel installed in it."""
    work = tmp_path_factory.mktemp("wheel")
    run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", str(ROOT), "-w", str(work / "dist")], work)
    (wheel,) = (work / "dist").glob("robomimic_xfer-*.whl")
    run([sys.executable, "-m", "venv", str(work / "venv")], work)
    (site,) = (work / "venv" / "lib").glob("python*/site-packages")
    (site / "reuse_dependencies.pth").write_text("\n".join(p for p in sys.path if p.endswith("site-packages")) + "\n")
    run([str(work / "venv" / "bin" / "python"), "-m", "pip", "install", "--no-deps", "--no-index", "-q", str(wheel)], work)
    return work / "venv" / "bin"


def test_the_wheel_works_from_an_empty_folder(installed, tmp_path):
    env = {key: value for key, value in os.environ.items() if key not in ("XFER_STORE", "PYTHONPATH")}
    where = run([str(installed / "python"), "-c", "import robomimic_xfer.shipped as s; print(s.shipped_dir('robots'))"], tmp_path, env)
    assert str(installed.parent) in where.stdout and "_shipped" in where.stdout  # the wheel's copy, not the checkout
    robots = run([str(installed / "xfer"), "robots", "list"], tmp_path, env)
    assert all(name in robots.stdout for name in ("solo8", "anymal_c", "go1"))
    ingested = run([str(installed / "xfer"), "ingest", "--store", "store"], tmp_path, env)
    assert f"{len(SAMPLE_LABELS)} motion(s) added" in ingested.stdout
    retargeted = run([str(installed / "xfer"), "retarget", "--robot", "solo8", "--store", "store"], tmp_path, env)
    assert "saytap-solo8-mask-trot-forward-slowly" in retargeted.stdout
    checked = run([str(installed / "xfer"), "bench", "smoke", "--check"], tmp_path, env)
    assert "are current" in checked.stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == ["store"]  # nothing else written into the working folder


def test_an_installed_copy_writes_shipped_suite_tables_to_the_bench_folder(tmp_path, monkeypatch):
    loaded = load_suite("smoke")
    assert loaded.writable(tmp_path) == loaded and loaded.json_path == LEADERBOARDS_DIR / "smoke.json"  # a checkout
    monkeypatch.setattr("robomimic_xfer.bench.suite.installed_copy", lambda: True)
    moved = loaded.writable(tmp_path)
    assert moved.json_path == tmp_path / "smoke.json" and moved.markdown_path == tmp_path / "smoke.md"
