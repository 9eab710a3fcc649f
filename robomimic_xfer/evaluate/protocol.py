"""The evaluation protocol: a YAML file validated by this schema (keys documented in docs/metrics.md).

``default_protocol.yaml`` beside this file holds the defaults. Every evaluation plays the whole reference once per
(gain scale, seed) pair, terminations off, from the settled first pose with each joint angle perturbed by Gaussian
noise drawn from that seed.
"""

from __future__ import annotations

from pathlib import Path

from pydantic import Field

from ..yaml_config import StrictModel, load_yaml_model

DEFAULT_PROTOCOL = Path(__file__).with_name("default_protocol.yaml")


class EvalProtocol(StrictModel):
    seeds: list[int] = Field(min_length=1)  # one rollout per seed (joint-noise draw) and gain scale
    joint_noise_rad: float = Field(ge=0)  # standard deviation of the starting joint-angle perturbation
    gain_scales: list[float] = Field(min_length=1)  # PD gains (kp and kd) times each of these
    fall_height_fraction: float = Field(gt=0, lt=1)  # fallen: base below this fraction of the standing height...
    fall_tilt_rad: float = Field(gt=0)  # ... or the base's up axis tilted past this angle
    threads: int = Field(default=2, gt=0)  # MuJoCo threads; results do not depend on it

    @property
    def rollouts(self) -> int:
        return len(self.seeds) * len(self.gain_scales)


def load_protocol(path: str | Path | None = None, **overrides) -> EvalProtocol:
    protocol = load_yaml_model(Path(path) if path else DEFAULT_PROTOCOL, EvalProtocol)
    return protocol.model_validate(protocol.model_dump() | overrides) if overrides else protocol
