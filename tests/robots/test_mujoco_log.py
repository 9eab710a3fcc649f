"""MuJoCo's warnings land in the cache folder's log and as Python warnings, never in the working directory."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from robomimic_xfer.robots import load_sim_model
from robomimic_xfer.robots.mujoco_log import log_path


def test_an_unstable_simulation_is_logged_in_the_cache_not_the_working_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    sim = load_sim_model("solo8")  # installs the handler
    data = mujoco.MjData(sim.model)
    data.qpos[0] = np.nan
    with pytest.warns(RuntimeWarning, match="MuJoCo: Nan, Inf or huge value in QPOS"):
        mujoco.mj_step(sim.model, data)
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
    assert "Nan, Inf or huge value in QPOS" in log_path().read_text()
