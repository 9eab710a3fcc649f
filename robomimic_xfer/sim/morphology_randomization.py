"""Morphology randomisation (the task key ``morphology_randomization``): beside each training robot, variants of it
(``robots/variants.py``) with each factor of ``VARIATIONS`` drawn once per variant, uniformly in its range, so one
policy over the robots sees their descriptors spread around each robot instead of one point per robot. Each
variant is a robot of its own in the run (its own copies, references retargeted to it, descriptor computed from
its files); docs/train.md, "Morphology randomisation".
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from pydantic import Field, model_validator

from ..robots.variants import VARIATIONS, Variant, written_variant
from ..yaml_config import StrictModel
from .randomization import Range

MAX_VARIANTS = 64


class MorphologyRandomization(StrictModel):
    variants: int = Field(default=0, ge=0, le=MAX_VARIANTS)  # variants of each training robot, trained beside it; 0: off
    segment_length: Range | None = None  # [low, high]: thigh and shank lengths times this; null: unchanged
    mass: Range | None = None  # [low, high]: every link's mass and inertia times this
    pd_gains: Range | None = None  # [low, high]: kp and kd times this

    @model_validator(mode="after")
    def _positive(self) -> "MorphologyRandomization":
        for name, bounds in self.ranges.items():
            if bounds[0] == 0:
                raise ValueError(f"{name}: low must be above 0")
        if self.variants and not self.ranges:
            raise ValueError(f"variants {self.variants}: give a range for at least one of {', '.join(VARIATIONS)}")
        return self

    @property
    def ranges(self) -> dict[str, tuple[float, float]]:
        return {name: getattr(self, name) for name in VARIATIONS if getattr(self, name) is not None}


def robot_variants(robot: str | Path, config: MorphologyRandomization, seed: int) -> list[Variant]:
    """``config.variants`` variants of ``robot``, named ``<robot>_v<k>``, their factors drawn from ``seed`` (one
    stream per robot name, so adding a robot leaves the others' variants as they were)."""
    from ..robots import load_morphology

    name = load_morphology(robot).robot
    rng = np.random.default_rng([seed, 2, *name.encode()])
    draws = [{factor: float(rng.uniform(*bounds)) for factor, bounds in config.ranges.items()} for _ in range(config.variants)]
    return [written_variant(robot, f"{name}_v{index}", factors) for index, factors in enumerate(draws)]
