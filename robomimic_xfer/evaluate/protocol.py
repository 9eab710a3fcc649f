"""The evaluation protocol: a YAML file validated by this schema (keys documented in docs/metrics.md).

Shipped protocols live in ``protocols/`` beside this file and are named by their file stem: ``default`` and
``robustness`` (the default's rollouts plus a sweep over the randomisation factors). Every evaluation plays the whole
reference once per (gain scale, seed) pair, terminations off, from the settled first pose with each joint angle
perturbed by Gaussian noise drawn from that seed; a ``sweep`` plays it again once per (factor value, seed).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

from pydantic import Field, field_validator

from ..sim.randomization import FACTORS
from ..yaml_config import StrictModel, load_yaml_model, shipped_names, shipped_or_path

PROTOCOLS_DIR = Path(__file__).with_name("protocols")
DEFAULT_PROTOCOL_NAME = "default"


class EvalProtocol(StrictModel):
    seeds: list[int] = Field(min_length=1)  # one rollout per seed (joint-noise draw) and gain scale
    joint_noise_rad: float = Field(ge=0)  # standard deviation of the starting joint-angle perturbation
    gain_scales: list[float] = Field(min_length=1)  # PD gains (kp and kd) times each of these
    fall_height_fraction: float = Field(gt=0, lt=1)  # fallen: base below this fraction of the standing height...
    fall_tilt_rad: float = Field(gt=0)  # ... or the base's up axis tilted past this angle
    threads: int = Field(default=2, gt=0)  # MuJoCo threads; results do not depend on it
    sweep: dict[str, Annotated[list[Annotated[float, Field(ge=0)]], Field(min_length=1)]] = {}  # factor -> values, each alone

    @field_validator("sweep")
    @classmethod
    def _known_factors(cls, value: dict[str, list[float]]) -> dict[str, list[float]]:
        unknown = sorted(set(value) - set(FACTORS))
        if unknown:
            raise ValueError(f"unknown factor(s) {', '.join(unknown)}; expected some of {', '.join(FACTORS)}")
        for name in ("motor_strength", "pd_gains"):
            if any(v == 0 for v in value.get(name, [])):
                raise ValueError(f"{name}: values must be above 0")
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
