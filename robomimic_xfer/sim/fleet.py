"""Several robots trained by one policy: the copies of one ``ImitationEnv`` per robot, stacked into one batch.

Each member keeps its own MuJoCo batch, references, rewards and morphology descriptor; the fleet stacks their
observations row-wise (member after member, in the order given) and hands each member its own rows of the actions.
Members of more than one robot must all use the canonical observation layout (``joint_layout.py``), so their
observations and actions have one size. The copies are split between the robots once, for the whole run
(``split_copies``); within a robot's copies each episode draws one of that robot's motions by the task's motion
sampler (``motion_sampling.py``). A run of one robot is a fleet of one.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ..errors import XferError
from .env import ImitationEnv, StepInfo


def split_copies(envs: int, robots: int) -> list[int]:
    """How many of ``envs`` copies each of ``robots`` robots gets: equal shares, the remainder to the first ones."""
    if envs < robots:
        raise XferError(f"ppo.envs {envs}: a run over {robots} robots needs at least one copy per robot")
    return [envs // robots + (k < envs % robots) for k in range(robots)]


class FleetEnv:
    """The copies of ``members`` (one ``ImitationEnv`` per robot) as one batch of ``num_envs`` copies."""

    def __init__(self, members: Sequence[ImitationEnv]):
        self.members = tuple(members)
        if not self.members:
            raise XferError("a fleet needs at least one robot")
        if len(self.members) > 1:
            _check_one_shape(self.members)
        self.robots = [member.sim.morphology.robot for member in self.members]
        self.bounds = np.cumsum([0] + [member.num_envs for member in self.members])
        self.num_envs = int(self.bounds[-1])
        self.num_actions = self.members[0].num_actions
        self.max_episode_length = max(member.max_episode_length for member in self.members)
        self.fps = self.members[0].fps

    @property
    def index(self) -> np.ndarray:
        """(envs,) each copy's current reference frame."""
        return np.concatenate([member.index for member in self.members])

    def observations(self) -> tuple[np.ndarray, np.ndarray]:
        """(actor, privileged) observations of every copy, member after member."""
        parts = [member.observations() for member in self.members]
        return np.vstack([actor for actor, _ in parts]), np.vstack([privileged for _, privileged in parts])

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[StepInfo]]:
        """Each member steps on its rows of ``actions``; returns (rewards, terminated, time_outs) of every copy and
        each member's ``StepInfo``."""
        results = [member.step(actions[low:high]) for member, low, high in zip(self.members, self.bounds[:-1], self.bounds[1:])]
        rewards, terminated, time_outs = (np.concatenate([result[part] for result in results]) for part in range(3))
        return rewards, terminated, time_outs, [result[3] for result in results]

    def widen_randomization(self, policy_steps: int) -> None:
        """The randomisation curriculum of every member at the run's ``policy_steps`` (all copies together)."""
        for member in self.members:
            member.randomizer.widen(policy_steps)

    @property
    def randomization_spread(self) -> float:
        return self.members[0].randomizer.spread

    def close(self) -> None:
        for member in self.members:
            member.batch.close()


def _check_one_shape(members: Sequence[ImitationEnv]) -> None:
    """Members of several robots share one policy: the canonical layout, one policy rate, equal observation sizes."""
    layouts = {member.layout.name for member in members}
    if layouts != {"canonical"}:
        raise XferError(f"one policy over several robots needs observation.layout canonical (docs/train.md), "
                        f"not {', '.join(sorted(layouts - {'canonical'}))}")
    rates = {member.fps for member in members}
    if len(rates) > 1:
        raise XferError(f"the robots' references play at different rates ({', '.join(f'{rate:g}' for rate in sorted(rates))} Hz)")
    sizes = {member.sim.morphology.robot: tuple(block.shape[1] for block in member.observations()) for member in members}
    if len(set(sizes.values())) > 1:
        raise XferError("the robots' observations differ in size (actor, critic): "
                        + ", ".join(f"{robot} {sizes[robot]}" for robot in sizes))
