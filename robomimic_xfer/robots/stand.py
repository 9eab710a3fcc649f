"""Standing check: hold the standing pose under PD and report whether the robot stands on its feet."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .fall import fallen
from .mjcf import SimModel


@dataclass(frozen=True)
class StandReport:
    seconds: float
    nominal_height: float  # m, the morphology's standing base height
    final_height: float  # m
    min_height: float  # m
    nonfoot_contact_fraction: float  # of physics steps with any non-foot body touching the floor
    feet_down_fraction: float  # of physics steps with all four feet on the floor, at the end (last 0.5 s)
    fell: bool

    @property
    def height_error(self) -> float:
        return abs(self.final_height - self.nominal_height) / self.nominal_height


def stand(sim: SimModel, seconds: float = 2.0) -> StandReport:
    """Start at the standing pose just above the floor and hold it for ``seconds`` under PD."""
    import mujoco

    data = mujoco.MjData(sim.model)
    sim.standing_state(data, height_margin=0.005)
    steps = int(round(seconds / sim.model.opt.timestep))
    heights = np.empty(steps)
    nonfoot = np.zeros(steps, dtype=bool)
    all_feet = np.zeros(steps, dtype=bool)
    for step in range(steps):
        mujoco.mj_step(sim.model, data)
        heights[step] = data.qpos[2]
        feet, others = sim.ground_contacts(data)
        nonfoot[step], all_feet[step] = others > 0, feet.all()
    tail = max(1, int(0.5 / sim.model.opt.timestep))
    nominal = sim.morphology.standing_base_height
    return StandReport(
        seconds=seconds,
        nominal_height=nominal,
        final_height=float(heights[-1]),
        min_height=float(heights.min()),
        nonfoot_contact_fraction=float(nonfoot.mean()),
        feet_down_fraction=float(all_feet[-tail:].mean()),
        fell=bool(fallen(heights, None, nominal).any()),
    )
