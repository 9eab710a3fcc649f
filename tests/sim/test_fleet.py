"""One batch over several robots (``FleetEnv``): each robot's copies stacked in order, each member stepping on its
own rows of the actions, the copies split anew by the robots' tracking errors, and the refusals of members one
policy cannot share."""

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
    return [_maker(trot, task)(k, envs, 0) for k, envs in enumerate(COPIES.values())]


def _maker(trot, task):
    """Member k of ``COPIES`` with ``envs`` copies (the fleet's ``remake``)."""
    def member(k: int, envs: int, split: int) -> ImitationEnv:
        robot = list(COPIES)[k]
        sim = load_sim_model(robot)
        reference = reference_from_motion(retarget_motion(trot, robot, "mask"), sim.morphology.canonical_joints)
        return ImitationEnv(sim, reference, task, envs=envs, seed=10 * split + k)
    return member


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


def test_copies_are_split_by_shares_one_copy_each_at_least():
    assert split_copies(10, 2, np.array([0.75, 0.25])) == [7, 3]
    assert split_copies(7, 3, np.array([0.5, 0.5, 0.0])) == [3, 3, 1]
    assert split_copies(4, 4, np.array([1.0, 0.0, 0.0, 0.0])) == [1, 1, 1, 1]
    assert split_copies(32, 3, np.full(3, 1 / 3)) == split_copies(32, 3) == [11, 11, 10]


def test_a_fleet_splits_its_copies_anew_by_each_robots_tracking_error(trot):
    task = with_overrides(CANONICAL, {"motion_sampling.robots": "tracking_error", "motion_sampling.uniform_share": 0.0}, "test")
    fleet = FleetEnv(_members(trot, task), remake=_maker(trot, task))
    try:
        fleet.members[0].sampler.errors[:] = 0.1  # Solo8 tracked 3 times as well as Go1
        fleet.members[1].sampler.errors[:] = 0.3
        assert fleet.resplit() and fleet.splits == 1
        assert fleet.copies == {"solo8": 2, "go1": 3} and fleet.num_envs == 5 and list(fleet.bounds) == [0, 2, 5]
        assert fleet.members[1].sampler.errors.tolist() == [0.3]  # the running errors carried over
        assert fleet.observations()[0].shape[0] == 5 and fleet.step(np.zeros((5, 12)))[0].shape == (5,)
        assert not fleet.resplit() and fleet.splits == 1  # the same errors: the same split, nothing remade
    finally:
        fleet.close()


def test_a_fleet_keeps_its_split_under_uniform_and_needs_a_remake_to_split(trot):
    uniform = FleetEnv(_members(trot, CANONICAL))
    members = _members(trot, with_overrides(CANONICAL, {"motion_sampling.robots": "tracking_error"}, "test"))
    try:
        uniform.members[1].sampler.errors[:] = 0.5
        assert not uniform.resplit() and uniform.copies == COPIES
        members[1].sampler.errors[:] = 0.5
        with pytest.raises(XferError, match="cannot split its copies anew"):
            FleetEnv(members).resplit()
    finally:
        uniform.close()
        _closing(members)
