"""The training physics rate (``control.physics_hz``): its validation, the environment stepping at it, every
evaluation at the models' own 1 kHz whatever rate a policy trained at, and the rates named in results and tables."""

from __future__ import annotations

import numpy as np
import pytest

from robomimic_xfer.bench.leaderboard import render_markdown
from robomimic_xfer.evaluate import evaluate_open_loop, evaluate_run, load_protocol
from robomimic_xfer.robots import load_sim_model
from robomimic_xfer.robots.mjcf import MODEL_PHYSICS_HZ
from robomimic_xfer.sim.env import ImitationEnv
from robomimic_xfer.sim.reference import load_reference
from robomimic_xfer.sim.task import load_task, shipped_tasks, with_overrides
from robomimic_xfer.train.runner import TrainRequest, train
from robomimic_xfer.yaml_config import ConfigError
from tests.conftest import tiny_task

SHORT = load_protocol(seeds=[0], gain_scales=[1.0])


def at_rate(task, hz: float):
    return with_overrides(task, {"control.physics_hz": hz}, "test")


def test_the_rate_is_validated_and_every_shipped_task_names_one():
    assert MODEL_PHYSICS_HZ == 1000.0
    assert all(load_task(name).control.physics_hz in (250.0, 500.0, 1000.0) for name in shipped_tasks())
    assert at_rate(load_task(), 500).control.physics_hz == 500.0
    for bad, message in ((0, "greater than 0"), (-500, "greater than 0"), (20000, "less than or equal"),
                         (75, "whole multiple of policy_hz 50"), (1010, "whole multiple of policy_hz 50")):
        with pytest.raises(ConfigError, match=rf"control.*{message}"):
            at_rate(load_task(), bad)
    # a policy rate the 1 kHz evaluation cannot step whole is refused too, whatever training's rate
    with pytest.raises(ConfigError, match="evaluation's physics rate 1000 must be a whole multiple of policy_hz 30"):
        with_overrides(load_task(), {"control.policy_hz": 30, "control.physics_hz": 600}, "test")


def test_the_environment_steps_at_the_tasks_rate(solo8_motion):
    store, motion_id = solo8_motion
    sim, reference = load_sim_model("solo8"), load_reference(store, "solo8", motion_id)
    task = load_task().model_copy(update={"threads": 1})
    runs = {}
    for hz in (1000, 500, 250):
        env = ImitationEnv(sim, reference, at_rate(task, hz), 2, seed=0)
        assert env.sim.model.opt.timestep == pytest.approx(1.0 / hz) and env.substeps == hz // 50
        for _ in range(20):
            _, _, _, info = env.step(np.zeros((2, env.num_actions)))
        assert info.torque.shape == (2, hz // 50, 8)
        runs[hz] = info.state
        env.batch.close()
    assert sim.model.opt.timestep == 0.001  # the shared model is never changed
    assert not np.allclose(runs[1000], runs[500]) and not np.allclose(runs[500], runs[250])  # another physics


def test_evaluation_plays_at_1_khz_whatever_rate_the_task_trains_at(solo8_motion):
    store, motion_id = solo8_motion
    fine = evaluate_open_loop(store, "solo8", motion_id, SHORT, load_task())
    coarse = evaluate_open_loop(store, "solo8", motion_id, SHORT, at_rate(load_task(), 250))
    assert coarse.metrics == fine.metrics and coarse.physics_hz == fine.physics_hz == MODEL_PHYSICS_HZ
    assert coarse.task.control.physics_hz == 250.0  # the task as given, its training rate recorded


def test_a_policy_trained_at_500_hz_is_evaluated_at_1_khz_and_tables_name_both(solo8_motion, tmp_path):
    store, motion_id = solo8_motion
    run = tmp_path / "run"
    train(TrainRequest("solo8", [motion_id], at_rate(tiny_task(), 500), run, record=False), store)
    result = evaluate_run(run, store, SHORT)
    assert result.training.physics_hz == 500.0 and result.physics_hz == 1000.0
    assert result.metrics["completed_fraction"] == 1.0 and 0.0 <= result.metrics["contact_match"] <= 1.0
    entry = {"robot": "solo8", "motion": "trot", "motion_id": motion_id, "method": "PPO", "metrics": result.metrics,
             "training": result.training.model_dump(), "physics_hz": result.physics_hz, "replay": None, "seed": 0}
    open_loop = {**entry, "method": "open loop", "training": None}
    document = {"suite": "tiny", "description": "tiny", "toolkit_version": "0", "budget": {"minutes": 1, "iterations": None, "envs": None},
                "protocol": SHORT.model_dump(), "cells": [open_loop, entry]}
    assert "Physics: trained at 500 Hz (`control.physics_hz`), evaluated at 1000 Hz." in render_markdown(document)
    legacy = {**entry, "training": {key: value for key, value in entry["training"].items() if key != "physics_hz"}}
    legacy.pop("physics_hz")  # a cell written before the key: trained and evaluated at 1 kHz
    assert "Physics: trained at 1000 Hz" in render_markdown({**document, "cells": [legacy]})
