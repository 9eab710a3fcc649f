"""Task YAML validation: every number finite and in range, every name a known one, structural limits, each error
naming the file and the key."""

from __future__ import annotations

import pytest
import yaml

from robomimic_xfer.sim.task import load_task, task_path, with_overrides
from robomimic_xfer.yaml_config import ConfigError


def write_task(tmp_path, change) -> object:
    content = yaml.safe_load(task_path().read_text())
    change(content)
    path = tmp_path / "task.yaml"
    path.write_text(yaml.safe_dump(content))
    return path


def set_key(dotted: str, value):
    def change(content):
        *parents, leaf = dotted.split(".")
        node = content
        for part in parents:
            node = node[part]
        node[leaf] = value
    return change


BAD = [
    ("rewards.sigmas.joints", 0, r"rewards.sigmas.joints: Input should be greater than 0"),
    ("rewards.sigmas.jionts", 0.3, r"rewards.sigmas: Value error, unknown sigma.s. jionts; expected exactly orientation, joints, action_difference"),
    ("rewards.weights.foot_contcat", 0.3, r"rewards.weights: Value error, unknown reward term.s. foot_contcat"),
    ("rewards.weights.joints", -0.1, r"rewards.weights.joints: Input should be greater than or equal to 0"),
    ("ppo.init_std", float("inf"), r"ppo.init_std: Input should be a finite number"),
    ("ppo.learning_rate", float("inf"), r"ppo.learning_rate: Input should be a finite number"),
    ("ppo.learning_rate", 5.0, r"ppo.learning_rate: Input should be less than or equal to 1"),
    ("control.action_scale", float("nan"), r"control.action_scale: Input should be a finite number"),
    ("control.action_scale", 10.0, r"control.action_scale: Input should be less than or equal to 3.14"),
    ("control.hold_s", 1e9, r"control.hold_s: Input should be less than or equal to 60"),
    ("ppo.hidden_dims", [], r"ppo.hidden_dims: List should have at least 1 item"),
    ("ppo.hidden_dims", [128, -4], r"ppo.hidden_dims.1: Input should be greater than 0"),
    ("ppo.activation", "sparkle", r"ppo.activation: Input should be 'elu', 'selu'"),
    ("ppo.mini_batches", 100000, r"ppo: Value error, mini_batches 100000 is more than the 768 samples of an iteration"),
    ("ppo.envs", True, r"ppo.envs: Input should be a valid integer"),  # not one copy
    ("ppo.learning_rate", "0.001", r"ppo.learning_rate: Input should be a valid number"),
    ("ppo.obs_normalization", "false", r"ppo.obs_normalization: Input should be a valid boolean"),
    ("control.policy_hz", 0.001, r"control.policy_hz: Input should be greater than or equal to 1"),
    ("ppo.steps_per_env", 10**8, r"ppo.steps_per_env: Input should be less than or equal to 10000"),
    ("threads", 100000, r"threads: Input should be less than or equal to 256"),
    ("randomization.latency_ms", [0, 1e9], r"randomization: Value error, latency_ms: high 1e\+09 is above 500 ms"),
]


@pytest.mark.parametrize(("key", "value", "message"), BAD, ids=[f"{key}={value}" for key, value, _ in BAD])
def test_a_bad_task_value_is_an_error_naming_file_and_key(tmp_path, key, value, message):
    with pytest.raises(ConfigError, match=r"task.yaml: .*" + message):
        load_task(write_task(tmp_path, set_key(key, value)))


def test_overrides_are_read_as_strictly(tmp_path):
    with pytest.raises(ConfigError, match=r"suite.yaml: ppo.envs: Input should be a valid integer"):
        with_overrides(load_task(), {"ppo.envs": True}, "suite.yaml")


def test_a_missing_sigma_is_named(tmp_path):
    with pytest.raises(ConfigError, match="rewards.sigmas: Value error, missing orientation"):
        load_task(write_task(tmp_path, lambda content: content["rewards"]["sigmas"].pop("orientation")))


def test_the_shipped_tasks_are_valid():
    assert load_task("faithful").ppo.activation == "elu" and load_task("paper").rewards.sigmas["joints"] == 0.3
