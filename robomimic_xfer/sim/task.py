"""The imitation task's configuration: a YAML file validated by this schema (keys documented in docs/train.md).

``default_task.yaml`` beside this file holds the defaults: the paper's reward weights with Opt-Mimic's sigmas.
"""

from __future__ import annotations

from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field

from ..yaml_config import load_yaml_model

DEFAULT_TASK = Path(__file__).with_name("default_task.yaml")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Control(_Strict):
    action_scale: float = Field(gt=0)  # rad: angle correction = action_scale * tanh(action)
    velocity_scale: float = Field(ge=0)  # rad/s: velocity correction (eq. 1); 0 leaves velocities uncorrected
    hold_s: float = Field(ge=0)  # s standing in the reference's first pose before an episode starts


class Rewards(_Strict):
    weights: dict[str, float]  # orientation, joints, foot_contact, action_difference, max_torque
    sigmas: dict[str, float]  # orientation (rad), joints (rad), action_difference
    torque_sigma_per_limit: float = Field(gt=0)  # max-torque sigma = this * the robot's torque limit


class Terminations(_Strict):
    nonfoot_contact: bool  # end the episode when a non-foot part touches the floor
    orientation_error_rad: float | None = Field(default=None, gt=0)  # end it past this orientation error


class PCAReward(_Strict):
    enabled: bool
    window: int = Field(gt=1)
    components: int = Field(gt=0)
    sigma: float = Field(gt=0)
    weight: float = Field(ge=0)


class PPO(_Strict):
    envs: int = Field(gt=0)
    steps_per_env: int = Field(gt=0)
    iterations: int = Field(gt=0)
    hidden_dims: list[int]
    activation: str
    init_std: float = Field(gt=0)
    obs_normalization: bool
    learning_rate: float = Field(gt=0)
    epochs: int = Field(gt=0)
    mini_batches: int = Field(gt=0)
    gamma: float = Field(gt=0, le=1)
    lam: float = Field(gt=0, le=1)
    clip: float = Field(gt=0)
    entropy_coef: float = Field(ge=0)
    desired_kl: float = Field(gt=0)
    save_interval: int = Field(gt=0)


class TaskConfig(_Strict):
    control: Control
    rewards: Rewards
    terminations: Terminations
    reference_state_init: bool  # start episodes at a random reference frame (Opt-Mimic's RSI; the paper: off)
    pca: PCAReward
    ppo: PPO
    threads: int = Field(gt=0)


def load_task(path: str | Path | None = None) -> TaskConfig:
    return load_yaml_model(Path(path) if path else DEFAULT_TASK, TaskConfig)
