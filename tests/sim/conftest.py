"""The simulation tests' shared motions: motions of the bundled sample, processed, per test module."""

from __future__ import annotations

import pytest

from robomimic_xfer.loaders.ingest import ingest
from robomimic_xfer.retarget.pipeline import processed_motion
from robomimic_xfer.store import MotionStore


def processed_sample_motion(tmp_path_factory, label: str):
    """The bundled sample's motion labelled ``label``, processed, in a store of its own."""
    store = MotionStore(tmp_path_factory.mktemp("sample") / "store")
    ingest(None, store)
    raw = store.catalog(stage="raw")
    return processed_motion(store, raw[raw["label"] == label]["motion_id"].iloc[0])


@pytest.fixture(scope="module")
def trot(tmp_path_factory):
    return processed_sample_motion(tmp_path_factory, "trot forward slowly")
