"""PPO end to end: two iterations, checkpoints, resume, the exported policy, and requests refused before training."""

from __future__ import annotations

import json

import pytest
import torch
import yaml
from typer.testing import CliRunner

from robomimic_xfer.cli import app
from robomimic_xfer.errors import XferError
from robomimic_xfer.retarget.pipeline import retarget_many
from robomimic_xfer.sim.task import DEFAULT_TASK, load_task
from robomimic_xfer.train.runner import TrainRequest, train
from robomimic_xfer.yaml_config import ConfigError
from tests.conftest import tiny_task

TINY = tiny_task()


def test_two_iterations_checkpoint_resume_and_export(solo8_motion, tmp_path):
    store, motion_id = solo8_motion
    run = tmp_path / "run"
    policy_path = train(TrainRequest("solo8", motion_id, TINY, run), store)
    assert sorted(p.name for p in (run / "checkpoints").iterdir()) == ["model_0.pt", "model_1.pt"]
    lines = [json.loads(line) for line in (run / "metrics.jsonl").read_text().splitlines()]
    assert [line["iteration"] for line in lines] == [0, 1]
    assert {"reward/orientation", "reward/foot_contact", "track/contact_match", "loss/surrogate"} <= set(lines[0])
    config = json.loads((run / "config.json").read_text())
    assert config["robot"] == "solo8" and config["observation_size"] == 22 and config["task"]["ppo"]["envs"] == 4
    policy = torch.jit.load(str(policy_path))
    assert policy(torch.zeros(3, 22)).shape == (3, 8)
    train(TrainRequest("solo8", motion_id, TINY, run, resume=run), store)
    iterations = [json.loads(line)["iteration"] for line in (run / "metrics.jsonl").read_text().splitlines()]
    assert iterations == [0, 1, 2, 3]  # resumed after the last checkpoint


def test_bad_requests_fail_before_training(solo8_motion, tmp_path):
    store, motion_id = solo8_motion
    with pytest.raises(XferError, match="expected a motion retargeted for anymal_c"):
        train(TrainRequest("anymal_c", motion_id, TINY, tmp_path / "a"), store)
    assert not (tmp_path / "a").exists()
    run = tmp_path / "solo"
    train(TrainRequest("solo8", motion_id, TINY, run), store)
    (anymal,) = retarget_many(store, "anymal_c", "mask", [store.row(motion_id)["parent_id"]])
    with pytest.raises(XferError, match="trained for robot 'solo8', not 'anymal_c'"):
        train(TrainRequest("anymal_c", anymal.motion_id, TINY, tmp_path / "b", resume=run), store)
    broken = yaml.safe_load(DEFAULT_TASK.read_text())
    broken["ppo"]["learning_rat"] = 1.0
    path = tmp_path / "task.yaml"
    path.write_text(yaml.safe_dump(broken))
    with pytest.raises(ConfigError, match="task.yaml: ppo.learning_rat: unknown key"):
        load_task(path)


def test_train_command_retargets_first_and_writes_a_run(solo8_motion, tmp_path):
    store, motion_id = solo8_motion
    raw_id = store.load(store.row(motion_id)["parent_id"]).provenance.parent_id
    result = CliRunner().invoke(app, ["train", "--robot", "solo8", "--motion", raw_id, "--iterations", "1", "--envs", "4",
                                      "--run-dir", str(tmp_path / "cli-run"), "--store", str(store.root)])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "cli-run" / "policy.pt").exists() and "trained solo8" in result.output
