"""The simulation tests' shared motion: the bundled sample's "trot forward slowly", processed, per test module."""

from __future__ import annotations

import pytest

from robomimic_xfer.loaders.ingest import ingest
from robomimic_xfer.retarget.pipeline import processed_motion
from robomimic_xfer.store import MotionStore


@pytest.fixture(scope="module")
def trot(tmp_path_factory):
    store = MotionStore(tmp_path_factory.mktemp("trot") / "store")
    ingest(None, store)
    raw = store.catalog(stage="raw")
    return processed_motion(store, raw[raw["label"] == "trot forward slowly"]["motion_id"].iloc[0])
