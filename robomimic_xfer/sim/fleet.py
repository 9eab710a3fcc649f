"""Several robots trained by one policy: the copies of one ``ImitationEnv`` per robot, stacked into one batch.

Each member keeps its own MuJoCo batch, references, rewards and morphology descriptor; the fleet stacks their
observations row-wise (member after member, in the order given) and hands each member its own rows of the actions.
Members of more than one robot must all use the canonical observation layout (``joint_layout.py``), so their
observations and actions have one size. The copies are split between the robots by the task's
``motion_sampling.robots`` (``split_copies``): equally for the whole run (``uniform``), or (``tracking_error``) every
``motion_sampling.resplit_iterations`` anew in proportion to each robot's running joint RMSE (the mean over its
motions' running errors), a member whose share changed being made again with its new copies (``FleetEnv.resplit``).
Within a robot's copies each episode draws one of that robot's motions by the task's motion sampler
(``motion_sampling.py``). A run of one robot is a fleet of one.
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from ..errors import XferError
from .env import ImitationEnv, StepInfo
from .motion_sampling import sampling_shares

Remake = Callable[[int, int, int], ImitationEnv]  # (member, copies, split) -> member k made again with its new copies


def split_copies(envs: int, robots: int, shares: np.ndarray | None = None) -> list[int]:
    """How many of ``envs`` copies each of ``robots`` robots gets: one each, the rest by ``shares`` (largest
    remainders first, ties to the first robots); None: equal shares, the remainder to the first ones."""
    if envs < robots:
        raise XferError(f"ppo.envs {envs}: a run over {robots} robots needs at least one copy per robot")
    wanted = (envs - robots) * (np.full(robots, 1.0 / robots) if shares is None else np.asarray(shares, dtype=float))
    counts = np.floor(wanted + 1e-9).astype(int)
    remainders = np.argsort(-(wanted - counts), kind="stable")[: envs - robots - counts.sum()]
    counts[remainders] += 1
    return [int(count) + 1 for count in counts]


class FleetEnv:
    """The copies of ``members`` (one ``ImitationEnv`` per robot) as one batch of ``num_envs`` copies; ``remake``
    makes a member again with other copies when the copies are split anew (``resplit``)."""

    def __init__(self, members: Sequence[ImitationEnv], remake: Remake | None = None):
        self.members = tuple(members)
        if not self.members:
            raise XferError("a fleet needs at least one robot")
        if len(self.members) > 1:
            _check_one_shape(self.members)
        self.remake, self.splits = remake, 0
        self.robots = [member.sim.morphology.robot for member in self.members]
        self._bound()

    def _bound(self) -> None:
        self.bounds = np.cumsum([0] + [member.num_envs for member in self.members])
        self.num_envs = int(self.bounds[-1])
        self.num_actions = self.members[0].num_actions
        self.max_episode_length = max(member.max_episode_length for member in self.members)
        self.fps = self.members[0].fps

    @property
    def copies(self) -> dict[str, int]:
        """Each robot's copies now."""
        return {robot: member.num_envs for robot, member in zip(self.robots, self.members)}

    @property
    def robot_errors(self) -> np.ndarray:
        """(members,) each robot's running joint RMSE (rad): the mean of its motions' running errors."""
        return np.array([member.sampler.errors.mean() for member in self.members])

    def resplit(self) -> bool:
        """Split the copies between the robots anew by ``motion_sampling.robots`` on their running errors; each
        member whose share changed is made again (``remake``) with its new copies, every one of them starting a new
        episode, its motions' running errors carried over. Returns whether any share changed."""
        sampling = self.members[0].task.motion_sampling
        if len(self.members) == 1 or sampling.robots == "uniform":
            return False
        if self.remake is None:
            raise XferError("this fleet cannot split its copies anew: it was made without a way to remake its members")
        shares = sampling_shares(sampling.robots, self.robot_errors, sampling.uniform_share)
        counts = split_copies(self.num_envs, len(self.members), shares)
        changed = [k for k, (member, count) in enumerate(zip(self.members, counts)) if member.num_envs != count]
        if not changed:
            return False
        remade: dict[int, ImitationEnv] = {}
        try:
            for k in changed:
                remade[k] = self.remake(k, counts[k], self.splits + 1)
                remade[k].sampler.errors[:] = self.members[k].sampler.errors
        except BaseException:
            for member in remade.values():
                member.batch.close()
            raise
        for k in changed:
            self.members[k].batch.close()
        self.members = tuple(remade.get(k, member) for k, member in enumerate(self.members))
        self.splits += 1
        self._bound()
        return True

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
