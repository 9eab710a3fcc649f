"""Shared fixtures: the real data in ../shared/data (tests that need it skip when it is absent) and temp stores."""

from __future__ import annotations

import importlib.util
import shutil
from pathlib import Path

import pytest

from robomimic_xfer.loaders.card import CARDS_DIR
from robomimic_xfer.loaders.ingest import SAMPLE_LOCATION
from robomimic_xfer.store import MotionStore

SHARED_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"
LEROBOT_SAMPLE = CARDS_DIR / "saytap_sample" / "lerobot" / "utokyo_saytap"  # the bundled sample, LeRobot v3.0
EXCERPT_FILES = ("trot_forward_slowly.csv", "trot_backward_slowly.csv", "bound_forward_slowly.csv")


def sample_builder():
    """``datasets/build_saytap_sample.py``, the script that builds the bundled sample, as a module."""
    spec = importlib.util.spec_from_file_location("build_saytap_sample", Path(__file__).parents[1] / "datasets" / "build_saytap_sample.py")
    builder = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(builder)
    return builder


SAMPLE_EPISODES = sample_builder().EPISODES  # the bundled sample's excerpt files -> labels, in episode order
SAMPLE_LABELS = tuple(SAMPLE_EPISODES.values())


def shared_path(*parts: str) -> Path:
    """A path under ../shared/data, or a skip when that data is not here."""
    path = SHARED_DATA.joinpath(*parts)
    if not path.exists():
        pytest.skip(f"real data not available: {path}")
    return path


@pytest.fixture
def excerpts_dir() -> Path:
    return shared_path("saytap_go1_excerpts")


@pytest.fixture
def store(tmp_path: Path) -> MotionStore:
    return MotionStore(tmp_path / "store")


@pytest.fixture
def sample_copy(tmp_path: Path) -> Path:
    """A writable copy of the bundled RLDS sample."""
    target = tmp_path / "rlds" / "0.1.0"
    shutil.copytree(SAMPLE_LOCATION, target)
    return target


def csv_windows(excerpts: Path, out: Path, count: int, rows: int = 60) -> Path:
    """``count`` CSV files, each a distinct window of real excerpt rows, in a fresh folder ``out``."""
    out.mkdir(parents=True)
    lines = [line for name in EXCERPT_FILES for line in (excerpts / name).read_text().splitlines()]
    for index in range(count):
        start = index * 7
        (out / f"window_{index:03d}.csv").write_text("\n".join(lines[start : start + rows]) + "\n")
    return out


@pytest.fixture(scope="module")
def solo8_motion(tmp_path_factory) -> tuple[MotionStore, str]:
    """A store with the bundled sample and its "trot forward slowly" retargeted to Solo8 by mask, per test module."""
    from robomimic_xfer.loaders.ingest import ingest
    from robomimic_xfer.retarget.pipeline import retarget_many

    store = MotionStore(tmp_path_factory.mktemp("solo8") / "store")
    ingest(None, store)
    raw = store.catalog(stage="raw")
    (motion,) = retarget_many(store, "solo8", "mask", [raw[raw["label"] == "trot forward slowly"]["motion_id"].iloc[0]])
    return store, motion.motion_id


@pytest.fixture(scope="session")
def lerobot_retargeted(tmp_path_factory) -> MotionStore:
    """A store with the LeRobot copy of the bundled sample, every episode retargeted to Solo8 by mask (read only)."""
    from robomimic_xfer.loaders.ingest import ingest
    from robomimic_xfer.retarget.pipeline import retarget_many

    store = MotionStore(tmp_path_factory.mktemp("lerobot") / "store")
    ingest(str(LEROBOT_SAMPLE), store)
    retarget_many(store, "solo8", "mask", list(store.catalog(stage="raw")["motion_id"]))
    return store


def cell_result(motion_id: str, method: str):
    """A bench cell's result as ``xfer bench`` writes it, for ``motion_id`` and the method named ``method``."""
    from robomimic_xfer.evaluate import EvalResult, load_protocol
    from robomimic_xfer.evaluate.result import CellRecord
    from robomimic_xfer.sim.task import load_task

    cell = CellRecord(suite="tiny", key=f"solo8/trot/{method}", robot="solo8", motion="trot forward slowly",
                      method={"name": method, "retarget": "mask", "policy": "ppo", "pca": False}, seed=0, digest="0" * 16)
    return EvalResult(toolkit_version="0.1.0", subject="policy", robot="solo8", motion_id=motion_id, run_dir=None,
                      protocol=load_protocol(), task=load_task(), pca_source="store", evaluated_on={}, metrics={}, cell=cell)


def tiny_task():
    """The default task cut to 2 PPO iterations of 4 copies x 8 steps, a checkpoint after each."""
    from robomimic_xfer.sim.task import load_task

    task = load_task()
    return task.model_copy(update={"ppo": task.ppo.model_copy(update={"iterations": 2, "envs": 4, "steps_per_env": 8, "save_interval": 1})})


@pytest.fixture
def tiny_run(solo8_motion, tmp_path) -> Path:
    """A run directory of 2 PPO iterations on ``solo8_motion``."""
    from robomimic_xfer.train.runner import TrainRequest, train

    store, motion_id = solo8_motion
    train(TrainRequest("solo8", [motion_id], tiny_task(), tmp_path / "run"), store)
    return tmp_path / "run"


@pytest.fixture(autouse=True, scope="session")
def _model_cache(tmp_path_factory):
    """Built MuJoCo models go to a per-session cache, never the user's."""
    import os

    os.environ["XFER_CACHE"] = str(tmp_path_factory.mktemp("xfer-cache"))
