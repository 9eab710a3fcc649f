"""The imitation task's configuration: a YAML file validated by this schema (keys documented in docs/train.md).

Shipped tasks live in ``tasks/`` beside this file and are named by their file stem: ``faithful`` (the default, the
recipe measured best in docs/train.md), ``robust`` (``faithful`` with domain randomisation) and ``paper`` (the
paper's setup: its reward weights with Opt-Mimic's sigmas, terminations on non-foot contact only, no reference state
initialisation). A task YAML may start from another with ``extends: NAME|YAML`` and give only the keys it changes.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import Field, ValidationError, field_validator, model_validator

from ..robots.mjcf import MODEL_PHYSICS_HZ
from ..yaml_config import (ConfigError, StrictModel, describe_validation_error, merged, read_yaml_mapping, shipped_names,
                           shipped_or_path, validate_yaml_content)
from .backends import BACKENDS, DEFAULT_BACKEND
from .joint_layout import DEFAULT_LAYOUT, LAYOUTS
from .morphology_randomization import MorphologyRandomization
from .motion_sampling import MOTION_SAMPLERS
from .randomization import Randomization
from .rewards import FOOT_CONTACT_KERNELS, JOINT_ERRORS

TASKS_DIR = Path(__file__).with_name("tasks")
DEFAULT_TASK_NAME = "faithful"
REWARD_TERMS = ("orientation", "joints", "foot_contact", "action_difference", "max_torque")
SIGMA_TERMS = ("orientation", "joints", "action_difference")  # the terms with a Gaussian kernel of a fixed sigma
# rsl-rl-lib's ``resolve_nn_activation`` names
ACTIVATIONS = ("elu", "selu", "relu", "crelu", "lrelu", "tanh", "sigmoid", "softplus", "gelu", "swish", "mish", "identity")
MAX_HOLD_S = 60.0
MIN_POLICY_HZ = 1.0  # one policy step a second
MAX_POLICY_HZ = 1000.0  # one policy step per physics step at 1 kHz
MAX_PHYSICS_HZ = 10000.0
MAX_LAYER_WIDTH = 4096
MAX_STEPS_PER_ENV = 10_000  # policy steps per copy per iteration: 200 s at 50 Hz, longer than any episode
MAX_THREADS = 256
MAX_EXTENDS_DEPTH = 8


class Control(StrictModel):
    action_scale: float = Field(gt=0, le=math.pi)  # rad: angle correction = action_scale * tanh(action)
    velocity_scale: float = Field(ge=0)  # rad/s: velocity correction (eq. 1); 0 leaves velocities uncorrected
    hold_s: float = Field(ge=0, le=MAX_HOLD_S)  # s standing in the reference's first pose before an episode starts
    policy_hz: float = Field(default=50.0, ge=MIN_POLICY_HZ, le=MAX_POLICY_HZ)  # the policy's rate: every reference is resampled to it
    physics_hz: float = Field(default=MODEL_PHYSICS_HZ, gt=0, le=MAX_PHYSICS_HZ)  # training's physics rate (evaluation: 1 kHz)

    @model_validator(mode="after")
    def _whole_physics_steps(self) -> "Control":
        for name, rate in (("physics_hz", self.physics_hz), ("the evaluation's physics rate", MODEL_PHYSICS_HZ)):
            steps = rate / self.policy_hz
            if steps < 1 or abs(steps - round(steps)) > 1e-9:
                raise ValueError(f"{name} {rate:g} must be a whole multiple of policy_hz {self.policy_hz:g}, so each "
                                 "policy step is a whole number of physics steps in training and in evaluation")
        return self

class Observation(StrictModel):
    reference_frames: int = Field(default=0, ge=0)  # upcoming reference frames (joint targets, contacts) the actor sees
    history_steps: int = Field(default=0, ge=0, le=50)  # past policy steps (observed angles, corrections) the actor sees
    layout: Literal[tuple(LAYOUTS)] = DEFAULT_LAYOUT  # type: ignore[valid-type]  # joint blocks: the robot's joints or 12 canonical slots


class MotionSampling(StrictModel):
    kind: Literal[tuple(MOTION_SAMPLERS)] = "tracking_error"  # type: ignore[valid-type]  # how each episode's motion is drawn
    uniform_share: float = Field(default=0.3, ge=0, le=1)  # tracking_error: this share of the draws stays uniform
    smoothing: float = Field(default=0.01, gt=0, le=1)  # tracking_error: weight of each policy step in a motion's running error
    robots: Literal[tuple(MOTION_SAMPLERS)] = "uniform"  # type: ignore[valid-type]  # how a run over several robots splits its copies
    resplit_iterations: int = Field(default=50, ge=1)  # robots tracking_error: PPO iterations between two splits


class Rewards(StrictModel):
    weights: dict[str, Annotated[float, Field(ge=0)]]  # orientation, joints, foot_contact, action_difference, max_torque
    sigmas: dict[str, Annotated[float, Field(gt=0)]]  # orientation (rad), joints (rad), action_difference
    torque_sigma_per_limit: float = Field(gt=0)  # max-torque sigma = this * the robot's torque limit
    joint_error: Literal[JOINT_ERRORS] = "norm"  # type: ignore[valid-type]  # norm over the joints, or their RMS
    foot_contact_match: Literal[FOOT_CONTACT_KERNELS] = "all"  # type: ignore[valid-type]  # all four feet, or per foot

    @field_validator("weights")
    @classmethod
    def _known_terms(cls, value: dict[str, float]) -> dict[str, float]:
        unknown = sorted(set(value) - set(REWARD_TERMS))
        if unknown:
            raise ValueError(f"unknown reward term(s) {', '.join(unknown)}; expected some of {', '.join(REWARD_TERMS)}")
        return value

    @field_validator("sigmas")
    @classmethod
    def _every_sigma(cls, value: dict[str, float]) -> dict[str, float]:
        unknown, missing = sorted(set(value) - set(SIGMA_TERMS)), [name for name in SIGMA_TERMS if name not in value]
        if unknown or missing:
            problem = "; ".join(part for part in (unknown and f"unknown sigma(s) {', '.join(unknown)}",
                                                  missing and f"missing {', '.join(missing)}") if part)
            raise ValueError(f"{problem}; expected exactly {', '.join(SIGMA_TERMS)}")
        return value


class Terminations(StrictModel):
    nonfoot_contact: bool  # end the episode when a non-foot part touches the floor
    orientation_error_rad: float | None = Field(default=None, gt=0)  # end it past this orientation error
    joint_rmse_rad: float | None = Field(default=None, gt=0)  # end it past this RMS joint angle error

    def off(self) -> "Terminations":
        """The same with every termination disabled (evaluation plays whole references)."""
        return Terminations(nonfoot_contact=False)


class PCAReward(StrictModel):
    enabled: bool
    window: int = Field(gt=1)
    components: int = Field(gt=0)
    sigma: float = Field(gt=0)
    weight: float = Field(ge=0)


class PPO(StrictModel):
    envs: int = Field(gt=0)
    steps_per_env: int = Field(gt=0, le=MAX_STEPS_PER_ENV)
    iterations: int = Field(gt=0)
    hidden_dims: list[Annotated[int, Field(gt=0, le=MAX_LAYER_WIDTH)]] = Field(min_length=1)
    activation: Literal[ACTIVATIONS]  # type: ignore[valid-type]
    init_std: float = Field(gt=0, le=10)
    output_init_scale: float = Field(default=1.0, ge=0, le=1)  # the actor's last layer starts at this times rsl-rl's weights (bias 0 when < 1)
    obs_normalization: bool
    learning_rate: float = Field(gt=0, le=1)
    epochs: int = Field(gt=0)
    mini_batches: int = Field(gt=0)
    gamma: float = Field(gt=0, le=1)
    lam: float = Field(gt=0, le=1)
    clip: float = Field(gt=0)
    entropy_coef: float = Field(ge=0)
    desired_kl: float = Field(gt=0)
    save_interval: int = Field(gt=0)

    @model_validator(mode="after")
    def _mini_batches_fit(self) -> "PPO":
        samples = self.envs * self.steps_per_env
        if self.mini_batches > samples:
            raise ValueError(f"mini_batches {self.mini_batches} is more than the {samples} samples of an iteration (envs x steps_per_env)")
        return self


NETWORK_KEYS = ("hidden_dims", "activation", "obs_normalization")  # the ``ppo`` keys that shape the actor and critic


class TaskConfig(StrictModel):
    control: Control
    observation: Observation = Observation()
    rewards: Rewards
    terminations: Terminations
    reference_state_init: bool  # start episodes at a random reference frame (Opt-Mimic's RSI; the paper: off)
    motion_sampling: MotionSampling = MotionSampling()  # which motion each episode plays, when training on several
    pca: PCAReward
    randomization: Randomization = Randomization()  # domain randomisation during training (off: the nominal model)
    morphology_randomization: MorphologyRandomization = MorphologyRandomization()  # variants of each training robot (off: none)
    ppo: PPO
    threads: int = Field(gt=0, le=MAX_THREADS)
    backend: Literal[tuple(BACKENDS)] = DEFAULT_BACKEND  # type: ignore[valid-type]  # the simulation backend (``backends.py``)
    device: str | None = None  # its device: with warp, default the first CUDA GPU ("cpu": Warp's CPU device)

    @model_validator(mode="after")
    def _variants_need_the_canonical_layout(self) -> "TaskConfig":
        if self.morphology_randomization.variants and self.observation.layout != "canonical":
            raise ValueError(f"morphology_randomization.variants {self.morphology_randomization.variants}: one policy over a robot and "
                             f"its variants needs observation.layout canonical, not {self.observation.layout!r}")
        if self.morphology_randomization.variants and self.pca.enabled:
            raise ValueError("morphology_randomization.variants: the PCA motion reward is fitted to one robot's motions; "
                             "train a robot and its variants without it")
        return self

    @property
    def network(self) -> dict:
        """What shapes the actor and critic (``NETWORK_KEYS``): each checkpoint records it, a resume or fine-tuning
        run must match it."""
        return {key: getattr(self.ppo, key) for key in NETWORK_KEYS}


def shipped_tasks() -> list[str]:
    return shipped_names(TASKS_DIR)


def task_path(name_or_path: str | Path | None = None) -> Path:
    """The YAML of a shipped task by name (default: ``faithful``), or the task YAML path given."""
    return shipped_or_path(name_or_path or DEFAULT_TASK_NAME, TASKS_DIR, "task")


def load_task(name_or_path: str | Path | None = None) -> TaskConfig:
    path = task_path(name_or_path)
    return validate_yaml_content(path, _task_content(path, 0), TaskConfig)


def _task_content(path: Path, depth: int) -> dict:
    """The task YAML's keys, laid over those of the task it ``extends`` (a shipped name, or a YAML path relative to it)."""
    content = read_yaml_mapping(path)
    base = content.pop("extends", None)
    if base is None:
        return content
    if depth >= MAX_EXTENDS_DEPTH:
        raise ConfigError(f"{path}: extends: more than {MAX_EXTENDS_DEPTH} tasks deep (a cycle?)")
    if not isinstance(base, str):
        raise ConfigError(f"{path}: extends: expected a task name or YAML path, got {base!r}")
    base_path = task_path(path.parent / base if base.endswith((".yaml", ".yml")) else base)
    return merged(_task_content(base_path, depth + 1), content)


def with_overrides(task: TaskConfig, overrides: dict[str, Any], source: str = "overrides") -> TaskConfig:
    """``task`` with dotted keys replaced (``{"terminations.joint_rmse_rad": null}``), validated again; an unknown
    key or a bad value is an error naming ``source`` and the key."""
    data = task.model_dump()
    for dotted, value in overrides.items():
        *parents, leaf = dotted.split(".")
        node = data
        for part in parents:
            if not isinstance(node.get(part), dict):
                raise ConfigError(f"{source}: {dotted}: unknown task key")
            node = node[part]
        if leaf not in node and not (parents and parents[-1] in ("weights", "sigmas")):
            raise ConfigError(f"{source}: {dotted}: unknown task key")
        node[leaf] = value
    try:
        return TaskConfig.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(describe_validation_error(Path(source), exc)) from exc
