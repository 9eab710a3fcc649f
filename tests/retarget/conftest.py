"""A store with the bundled sample ingested and processed once per test session (processing replays in MuJoCo)."""

from __future__ import annotations

import shutil

import pytest

from robomimic_xfer.loaders.ingest import ingest
from robomimic_xfer.retarget.pipeline import process_many
from robomimic_xfer.store import MotionStore


@pytest.fixture(scope="session")
def processed_store(tmp_path_factory) -> MotionStore:
    store = MotionStore(tmp_path_factory.mktemp("processed") / "store")
    ingest(None, store)
    process_many(store, None)
    return store


@pytest.fixture
def work_store(processed_store, tmp_path) -> MotionStore:
    """A private copy of the processed store, for tests that add motions."""
    shutil.copytree(processed_store.root, tmp_path / "store")
    return MotionStore(tmp_path / "store")


def by_label(store: MotionStore, label: str, stage: str = "processed"):
    rows = store.catalog(stage=stage)
    return store.load(rows[rows["label"] == label]["motion_id"].iloc[0])
