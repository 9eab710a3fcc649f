"""The evaluation protocol: a YAML file validated by this schema (keys documented in docs/metrics.md).

Shipped protocols live in ``protocols/`` beside this file and are named by their file stem: ``default`` and
``robustness`` (the default's rollouts plus a sweep over the randomisation factors). Every evaluation plays the whole
reference once per (gain scale, seed) pair, terminations off, from the settled first pose with each joint angle
perturbed by Gaussian noise drawn from that seed; a ``sweep`` plays it again once per (factor value, seed).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

from pydantic import Field, field_validator

from ..sim.randomization import FACTORS, MAX_LATENCY_MS
from ..yaml_config import StrictModel, load_yaml_model, shipped_names, shipped_or_path

PROTOCOLS_DIR = Path(__file__).with_name("protocols")
DEFAULT_PROTOCOL_NAME = "default"
MAX_GAIN_SCALE = 10.0  # PD gains at most this many times the robot's (gain_scales, a sweep's pd_gains)
SWEEP_RANGES = {  # factor -> (low, high, whether low itself is allowed): the values a sweep may fix it at
    "friction": (0.0, 3.0, True),
    "payload_fraction": (0.0, 1.0, True),
    "motor_strength": (0.0, 2.0, False),
    "pd_gains": (0.0, MAX_GAIN_SCALE, False),
    "latency_ms": (0.0, MAX_LATENCY_MS, True),
    "push_mps": (0.0, 5.0, True),
}


class EvalProtocol(StrictModel):
    """Every scale and perturbation within a documented range (docs/metrics.md, "The protocol")."""

    seeds: list[Annotated[int, Field(ge=0)]] = Field(min_length=1)  # one rollout per seed (joint-noise draw) and gain scale
    joint_noise_rad: float = Field(ge=0, le=0.5)  # standard deviation of the starting joint-angle perturbation
    gain_scales: list[Annotated[float, Field(gt=0, le=MAX_GAIN_SCALE)]] = Field(min_length=1)  # PD gains (kp and kd) times each
    fall_height_fraction: float = Field(gt=0, lt=1)  # fallen: base below this fraction of the standing height...
    fall_tilt_rad: float = Field(gt=0, le=math.pi)  # ... or the base's up axis tilted past this angle
    threads: int = Field(default=2, gt=0, le=256)  # MuJoCo threads; results do not depend on it
    sweep: dict[str, Annotated[list[float], Field(min_length=1)]] = {}  # factor -> values, each alone

    @field_validator("seeds")
    @classmethod
    def _distinct(cls, seeds: list[int]) -> list[int]:
        repeated = sorted({seed for seed in seeds if seeds.count(seed) > 1})
        if repeated:
            raise ValueError(f"seed {repeated[0]} given twice: each seed plays the same rollout, so give each once")
        return seeds

    @field_validator("sweep")
    @classmethod
    def _known_factors_in_range(cls, value: dict[str, list[float]]) -> dict[str, list[float]]:
        unknown = sorted(set(value) - set(FACTORS))
        if unknown:
            raise ValueError(f"unknown factor(s) {', '.join(unknown)}; expected some of {', '.join(FACTORS)}")
        for name, values in value.items():
            low, high, low_allowed = SWEEP_RANGES[name]
            for v in values:
                if not (low <= v if low_allowed else low < v) or v > high:
                    raise ValueError(f"{name}: {v:g} is outside {'[' if low_allowed else '('}{low:g}, {high:g}]")
        return value

    @property
    def rollouts(self) -> int:
        """Nominal rollouts (the sweep's are counted by ``sweep_rollouts``)."""
        return len(self.seeds) * len(self.gain_scales)

    @property
    def sweep_points(self) -> list[tuple[str, float]]:
        """(factor, value) of every sweep value, in the YAML's order."""
        return [(name, float(value)) for name, values in self.sweep.items() for value in values]

    @property
    def sweep_rollouts(self) -> int:
        return len(self.sweep_points) * len(self.seeds)


def shipped_protocols() -> list[str]:
    return shipped_names(PROTOCOLS_DIR)


def load_protocol(name_or_path: str | Path | None = None, **overrides) -> EvalProtocol:
    """A shipped protocol by name (default: ``default``) or a protocol YAML path, with keys replaced by ``overrides``."""
    protocol = load_yaml_model(shipped_or_path(name_or_path or DEFAULT_PROTOCOL_NAME, PROTOCOLS_DIR, "protocol"), EvalProtocol)
    return protocol.model_validate(protocol.model_dump() | overrides) if overrides else protocol
