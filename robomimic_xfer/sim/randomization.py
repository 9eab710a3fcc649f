"""Domain randomisation: the task's ``randomization`` factors, drawn per episode and copy, and how each is applied.

``FACTORS`` is the registry of the scalar factors a copy can be given (training draws them from the task's ranges;
an evaluation sweep fixes one at a time, ``evaluate/robustness.py``). Model factors (friction, payload, motor
strength, PD gains) change a per-copy ``MjModel`` that ``mujoco.rollout`` steps; latency delays the PD targets by
whole policy steps and then by physics steps; pushes change the base's horizontal velocity; observation noise is
added to the actor's proprioception. Every key is documented in docs/train.md ("Domain randomisation"); all are off
by default and in the ``paper`` task, and with all off the environment steps exactly as without this module.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Annotated

import numpy as np
from pydantic import AfterValidator, Field, model_validator

from ..robots.mjcf import SimModel
from ..yaml_config import FROM_LIST, StrictModel


@dataclass(frozen=True)
class Factor:
    name: str
    nominal: float  # the value of the unperturbed model
    model: bool  # changes the MuJoCo model (a per-copy copy of it)
    summary: str


FACTORS = {factor.name: factor for factor in (
    Factor("friction", 1.0, True, "sliding friction coefficient of every contact (the models' own is 1.0)"),
    Factor("payload_fraction", 0.0, True, "mass added to the base at its centre of mass, as a fraction of the robot's mass"),
    Factor("motor_strength", 1.0, True, "every applied torque, and the torque limits, times this"),
    Factor("pd_gains", 1.0, True, "kp and kd times this"),
    Factor("latency_ms", 0.0, False, "PD targets applied this many ms late: whole policy steps, then physics steps"),
    Factor("push_mps", 0.0, False, "each push changes the base's horizontal velocity by this much (m/s)"),
)}

MAX_LATENCY_MS = 500.0  # a latency a robot could run under at all (half a second)

# the MjModel fields the model factors set (friction, base mass and centre of mass, actuator gains and force limits)
MODEL_FIELDS = ("geom_friction", "body_mass", "body_ipos", "actuator_gainprm", "actuator_biasprm", "actuator_forcerange")


def _ordered(bounds: tuple[float, float]) -> tuple[float, float]:
    if bounds[0] > bounds[1]:
        raise ValueError(f"[low, high]: low {bounds[0]} is above high {bounds[1]}")
    return bounds


Range = Annotated[tuple[Annotated[float, Field(ge=0)], Annotated[float, Field(ge=0)]], FROM_LIST, AfterValidator(_ordered)]  # [low, high]


class ObservationNoise(StrictModel):
    joint_pos_rad: float = Field(default=0.0, ge=0)  # std of the noise on each observed joint angle
    joint_vel_radps: float = Field(default=0.0, ge=0)  # ... on each observed joint velocity
    base_quat: float = Field(default=0.0, ge=0)  # ... on each component of the observed base quaternion


class Pushes(StrictModel):
    interval_s: Range = (1.0, 3.0)  # time between pushes, drawn per push


class Randomization(StrictModel):
    """Ranges drawn uniformly per episode and copy; a factor left out (null) stays at its nominal value."""

    friction: Range | None = None
    payload_fraction: Range | None = None
    motor_strength: Range | None = None
    pd_gains: Range | None = None
    latency_ms: Range | None = None
    push_mps: Range | None = None
    com_offset_m: float = Field(default=0.0, ge=0)  # the base's centre of mass moved by up to this along each axis
    observation_noise: ObservationNoise = ObservationNoise()
    pushes: Pushes = Pushes()
    nominal_share: float = Field(default=0.0, ge=0, le=1)  # this share of episodes plays the nominal model
    critic_sees_factors: bool = True  # the critic observes each copy's drawn factors (the actor never does)
    curriculum_steps: int = Field(default=0, ge=0)  # policy steps (all copies) over which the draws widen from nominal to the ranges

    @model_validator(mode="after")
    def _positive(self) -> "Randomization":
        for name, bounds in (("motor_strength", self.motor_strength), ("pd_gains", self.pd_gains), ("pushes.interval_s", self.pushes.interval_s)):
            if bounds is not None and bounds[0] == 0:
                raise ValueError(f"{name}: low must be above 0")
        if self.latency_ms is not None and self.latency_ms[1] > MAX_LATENCY_MS:
            raise ValueError(f"latency_ms: high {self.latency_ms[1]:g} is above {MAX_LATENCY_MS:g} ms")
        return self

    @property
    def ranges(self) -> dict[str, tuple[float, float]]:
        return {name: getattr(self, name) for name in FACTORS if getattr(self, name) is not None}

    @property
    def randomizes_model(self) -> bool:
        """Some factor or the centre of mass is drawn per episode (observation noise aside)."""
        return bool(self.ranges) or self.com_offset_m > 0


def nominal_factors(envs: int) -> dict[str, np.ndarray]:
    """Every factor at its nominal value, (envs,) each."""
    return {name: np.full(envs, factor.nominal) for name, factor in FACTORS.items()}


class Randomizer:
    """The factors of ``envs`` copies (``values``: name -> (envs,), ``com_offset`` (envs, 3)), redrawn for the copies
    that ``draw`` is given unless ``fixed``; the per-copy models and PD constants they make."""

    def __init__(self, config: Randomization, sim: SimModel, envs: int, policy_dt: float, rng: np.random.Generator,
                 fixed: dict[str, np.ndarray] | None = None):
        self.config, self.rng = config, rng
        self.policy_dt, self.physics_dt = policy_dt, float(sim.model.opt.timestep)
        self.values = nominal_factors(envs)
        self.com_offset = np.zeros((envs, 3))
        self.fixed = fixed is not None
        unknown = sorted(set(fixed or {}) - set(FACTORS))
        if unknown:
            raise ValueError(f"unknown randomisation factor(s) {', '.join(unknown)}; expected some of {', '.join(FACTORS)}")
        for name, value in (fixed or {}).items():
            self.values[name] = np.broadcast_to(np.asarray(value, dtype=np.float64), (envs,)).copy()
        varied = set(fixed or config.ranges)
        self.models = None  # one model per copy, when a model factor can change; else every copy steps sim.model
        self.model_fields = None  # the same as arrays: MODEL_FIELDS name -> (envs, ...), a new dict whenever they change
        if any(FACTORS[name].model for name in varied) or (config.com_offset_m > 0 and not self.fixed):
            self.models = [copy.deepcopy(sim.model) for _ in range(envs)]
            self._nominal = _NominalModel(sim)
        self.latency = "latency_ms" in varied
        self.pushes = "push_mps" in varied
        self.noise = config.observation_noise if not self.fixed else ObservationNoise()
        self.next_push = np.full(envs, np.iinfo(np.int64).max)
        self.spread = 1.0  # how far the draws reach from nominal: 0 (nominal) to 1 (the whole ranges)
        self.widen(0)
        self.apply(np.arange(envs))

    def widen(self, policy_steps: int) -> None:
        """Set the curriculum's ``spread`` for a run that has taken ``policy_steps`` (all copies together): draws move
        from nominal (0) to the task's whole ranges (1) linearly over ``curriculum_steps``; without one, always 1."""
        if self.config.curriculum_steps and not self.fixed:
            self.spread = min(1.0, policy_steps / self.config.curriculum_steps)

    def draw(self, envs: np.ndarray) -> None:
        """New factors for the copies ``envs`` (those starting an episode), applied to their models."""
        if len(envs) == 0:
            return
        if not self.fixed:
            for name, bounds in self.config.ranges.items():
                self.values[name][envs] = self._widened(self.rng.uniform(bounds[0], bounds[1], len(envs)), FACTORS[name].nominal)
            if self.config.com_offset_m > 0:
                self.com_offset[envs] = self._widened(self.rng.uniform(-self.config.com_offset_m, self.config.com_offset_m, (len(envs), 3)), 0.0)
            if self.config.nominal_share > 0:
                nominal = envs[self.rng.random(len(envs)) < self.config.nominal_share]
                for name, factor in FACTORS.items():
                    self.values[name][nominal] = factor.nominal
                self.com_offset[nominal] = 0.0
        self.apply(envs)

    def _widened(self, drawn: np.ndarray, nominal: float) -> np.ndarray:
        """``drawn`` moved towards ``nominal`` by the curriculum: unchanged at spread 1."""
        return drawn if self.spread == 1.0 else nominal + self.spread * (drawn - nominal)

    def apply(self, envs: np.ndarray) -> None:
        if self.models is not None:
            self.model_fields = self._nominal.fields(self.values, self.com_offset)
            for env in envs:
                for name, value in self.model_fields.items():
                    getattr(self.models[env], name)[:] = value[env]
        if self.pushes:
            self.next_push[envs] = self._push_interval(len(envs))

    # --- what the environment reads ---
    def critic_features(self) -> np.ndarray:
        """(envs, k): each randomised factor of each copy scaled to [0, 1] over the task's range, then the centre of
        mass offset over its bound in [-1, 1]; none (k = 0) when the task randomises nothing or hides the factors."""
        config, envs = self.config, len(self.com_offset)
        if not (config.critic_sees_factors and config.randomizes_model):
            return np.zeros((envs, 0))
        columns = [(self.values[name] - low) / (high - low) if high > low else np.zeros(envs)
                   for name, (low, high) in config.ranges.items()]
        if config.com_offset_m > 0:
            columns += list((self.com_offset / config.com_offset_m).T)
        return np.column_stack(columns)

    def pd_scale(self) -> np.ndarray:
        """(envs,): the factor on kp and kd in the applied torque (PD gains times motor strength)."""
        return self.values["pd_gains"] * self.values["motor_strength"]

    def torque_limits(self, limits: np.ndarray) -> np.ndarray:
        """(envs, dof): each copy's torque limits."""
        return self.values["motor_strength"][:, None] * limits

    def delayed(self, history: np.ndarray, substeps: int) -> np.ndarray:
        """(envs, substeps, ...) the targets each physics step applies, from ``history`` (envs, H, ...) of this
        and earlier policy steps' targets (index 0: this step's): latency L is k = L // policy step whole steps,
        then the rest in physics steps, during which the targets of step k + 1 back still act."""
        envs = len(history)
        latency_s = self.values["latency_ms"] / 1000.0
        whole = np.minimum(np.floor(latency_s / self.policy_dt + 1e-9).astype(np.int64), history.shape[1] - 2)
        rest = np.rint((latency_s - whole * self.policy_dt) / self.physics_dt).astype(np.int64)
        older = np.arange(substeps)[None, :] < rest[:, None]  # (envs, substeps): still the older targets
        index = whole[:, None] + older
        return history[np.arange(envs)[:, None], index]

    def history_length(self) -> int:
        """Policy steps of targets to keep: the largest latency's whole steps, plus two."""
        if not self.latency:
            return 1
        high = self.values["latency_ms"].max() if self.fixed else self.config.latency_ms[1]
        return int(np.floor(high / 1000.0 / self.policy_dt + 1e-9)) + 2

    def push(self, episode_steps: np.ndarray) -> np.ndarray:
        """(envs, 2): the horizontal base velocity change of each copy this policy step (zero for most), and the
        next push of those pushed drawn."""
        kicks = np.zeros((len(episode_steps), 2))
        if not self.pushes:
            return kicks
        due = np.flatnonzero(episode_steps >= self.next_push)
        if len(due):
            angle = self.rng.uniform(0, 2 * np.pi, len(due))
            kicks[due] = self.values["push_mps"][due, None] * np.stack([np.cos(angle), np.sin(angle)], axis=1)
            self.next_push[due] = episode_steps[due] + self._push_interval(len(due))
        return kicks

    def observation_noise(self, joint_pos: np.ndarray, joint_vel: np.ndarray, quat: np.ndarray) -> tuple[np.ndarray, ...]:
        """The actor's proprioception with the configured Gaussian noise added (unchanged when it is off)."""
        noise = self.noise
        if noise.joint_pos_rad > 0:
            joint_pos = joint_pos + self.rng.normal(0, noise.joint_pos_rad, joint_pos.shape)
        if noise.joint_vel_radps > 0:
            joint_vel = joint_vel + self.rng.normal(0, noise.joint_vel_radps, joint_vel.shape)
        if noise.base_quat > 0:
            quat = quat + self.rng.normal(0, noise.base_quat, quat.shape)
            quat = quat / np.linalg.norm(quat, axis=1, keepdims=True)
        return joint_pos, joint_vel, quat

    def _push_interval(self, count: int) -> np.ndarray:
        low, high = self.config.pushes.interval_s
        return np.maximum(1, np.rint(self.rng.uniform(low, high, count) / self.policy_dt)).astype(np.int64)


class _NominalModel:
    """The unperturbed model's values that the model factors scale or add to, and the fields they make."""

    def __init__(self, sim: SimModel):
        import mujoco

        model = sim.model
        self.nominal = {name: getattr(model, name).copy() for name in MODEL_FIELDS}
        self.actuators = sim.actuator_index
        self.base = int(model.jnt_bodyid[list(model.jnt_type).index(mujoco.mjtJoint.mjJNT_FREE)])
        self.total_mass = sim.morphology.total_mass

    def fields(self, values: dict[str, np.ndarray], com_offset: np.ndarray) -> dict[str, np.ndarray]:
        """``MODEL_FIELDS`` of copies with factor ``values`` (name -> (n,)) and ``com_offset`` (n, 3): name -> (n, ...)."""
        nominal, base, actuators = self.nominal, self.base, self.actuators
        fields = {name: np.repeat(value[None], len(com_offset), axis=0) for name, value in nominal.items()}
        fields["geom_friction"][:, :, 0] = nominal["geom_friction"][:, 0] * (values["friction"][:, None] / FACTORS["friction"].nominal)
        fields["body_mass"][:, base] = nominal["body_mass"][base] + values["payload_fraction"] * self.total_mass
        fields["body_ipos"][:, base] = nominal["body_ipos"][base] + com_offset
        scale = (values["pd_gains"] * values["motor_strength"])[:, None]
        fields["actuator_gainprm"][:, actuators, 0] = nominal["actuator_gainprm"][actuators, 0] * scale
        fields["actuator_biasprm"][:, actuators, 1:3] = nominal["actuator_biasprm"][actuators, 1:3] * scale[..., None]
        fields["actuator_forcerange"][:, actuators] = nominal["actuator_forcerange"][actuators] * values["motor_strength"][:, None, None]
        return fields
