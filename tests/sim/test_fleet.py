"""One batch over several robots (``FleetEnv``): each robot's copies stacked in order, each member stepping on its
own rows of the actions, and the refusals of members one policy cannot share."""

from __future__ import annotations

import numpy as np
import pytest

from robomimic_xfer.errors import XferError
from robomimic_xfer.retarget.pipeline import retarget_motion
from robomimic_xfer.robots import load_sim_model
from robomimic_xfer.sim.env import ImitationEnv
from robomimic_xfer.sim.fleet import FleetEnv, split_copies
from robomimic_xfer.sim.reference import reference_from_motion
from robomimic_xfer.sim.task import load_task, with_overrides

CANONICAL = with_overrides(load_task(), {"observation.layout": "canonical"}, "test")
COPIES = {"solo8": 3, "go1": 2}


def _members(trot, task) -> list[ImitationEnv]:
    members = []
    for seed, (robot, envs) in enumerate(COPIES.items()):
        sim = load_sim_model(robot)
        reference = reference_from_motion(retarget_motion(trot, robot, "mask"), sim.morphology.canonical_joints)
        members.append(ImitationEnv(sim, reference, task, envs=envs, seed=seed))
    return members


def _closing(members):
    for member in members:
        member.batch.close()


def test_a_fleet_stacks_each_robots_copies_and_steps_each_on_its_own_rows(trot):
    members, twins = _members(trot, CANONICAL), _members(trot, CANONICAL)
    try:
        own = [member.observations() for member in members]
        fleet, twin = FleetEnv(members), FleetEnv(twins)
        assert fleet.robots == ["solo8", "go1"] and fleet.num_envs == 5 and fleet.num_actions == 12
        actor, privileged = fleet.observations()
        assert np.array_equal(actor, np.vstack([own[0][0], own[1][0]])) and np.array_equal(privileged, np.vstack([own[0][1], own[1][1]]))
        assert not np.array_equal(actor[0, -40:], actor[3, -40:])  # each robot's rows carry its own descriptor
        still = np.zeros((5, 12))
        nudged = still.copy()
        nudged[3:, :] = 2.0  # only the Go1 rows
        rewards, terminated, time_outs, infos = fleet.step(still)
        twin_rewards, *_, twin_infos = twin.step(nudged)
        assert rewards.shape == terminated.shape == time_outs.shape == (5,)
        assert [info.joint_target.shape for info in infos] == [(3, 8), (2, 12)]
        assert np.array_equal(infos[0].state, twin_infos[0].state)  # Solo8 got its rows, untouched
        assert not np.allclose(infos[1].state, twin_infos[1].state)  # Go1 got the nudge
    finally:
        _closing(members + twins)


def test_a_fleet_of_several_robots_needs_the_canonical_layout(trot):
    members = _members(trot, load_task())  # observation.layout robot: Solo8 and Go1 differ in size
    try:
        with pytest.raises(XferError, match=r"one policy over several robots needs observation.layout canonical .*not robot"):
            FleetEnv(members)
        assert FleetEnv(members[:1]).num_envs == 3  # one robot in its own layout is every single-robot run
    finally:
        _closing(members)


def test_copies_are_split_evenly_between_robots():
    assert split_copies(5, 2) == [3, 2] and split_copies(6, 3) == [2, 2, 2] and split_copies(1, 1) == [1]
    with pytest.raises(XferError, match=r"ppo.envs 2: a run over 3 robots needs at least one copy per robot"):
        split_copies(2, 3)
