"""The batched simulation: the settled start and a replay stepped in control periods are exactly one uninterrupted
``mj_step`` loop (the solver's warm start carried between calls), and probing finds the contacts ``mj_step`` finds."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from robomimic_xfer.canonical import LEGS
from robomimic_xfer.retarget.playback import play_open_loop
from robomimic_xfer.robots import load_sim_model
from robomimic_xfer.sim.batch import BatchSim
from tests.sim.conftest import processed_sample_motion


def mj_step_replay(sim, joint_pos, joint_vel, fps, hold_s):
    """The replay written as a plain ``mj_step`` loop: qpos after each frame and per-frame majority foot contacts."""
    model, data = sim.model, mujoco.MjData(sim.model)
    sim.standing_state(data, height_margin=0.002, pose=joint_pos[0])
    for _ in range(int(round(hold_s / model.opt.timestep))):
        mujoco.mj_step(model, data)
    substeps = int(round(1.0 / (fps * model.opt.timestep)))
    qpos, contacts, feet = [], [], []
    for frame in range(len(joint_pos)):
        data.ctrl[:] = sim.pd_ctrl(joint_pos[frame], joint_vel[frame])
        down = np.zeros(4)
        for _ in range(substeps):
            mujoco.mj_step(model, data)
            down += sim.ground_contacts(data)[0]
        qpos.append(data.qpos.copy())
        contacts.append(down * 2 >= substeps)
        feet.append(data.xpos[[sim.foot_bodies[leg] for leg in LEGS]].copy())
    return np.array(qpos), np.array(contacts), np.array(feet)


@pytest.fixture(scope="module")
def bound(tmp_path_factory):
    return processed_sample_motion(tmp_path_factory, "bound forward slowly")


@pytest.mark.parametrize("threads", [1, 2])
def test_the_settled_state_is_the_mj_step_hold(threads):
    sim = load_sim_model("solo8")
    pose = np.tile([0.8, -1.6], 4)
    data = mujoco.MjData(sim.model)
    sim.standing_state(data, height_margin=0.002, pose=pose)
    for _ in range(300):
        mujoco.mj_step(sim.model, data)
    batch = BatchSim(sim, threads)
    try:
        assert np.array_equal(batch.settled_state(pose, 0.3), batch.state_of(data))
    finally:
        batch.close()


def test_the_replay_is_exactly_an_mj_step_loop(bound):
    sim = load_sim_model("go1")
    frames = slice(30, 90)  # standing, then the bound's first strides
    joint_pos, joint_vel = bound.field("joint_pos")[frames], bound.field("joint_vel")[frames]
    playback = play_open_loop(sim, joint_pos, joint_vel, bound.fps, hold_s=0.5)
    qpos, contacts, feet = mj_step_replay(sim, joint_pos, joint_vel, bound.fps, hold_s=0.5)
    assert np.array_equal(playback.joint_pos, qpos[:, sim.qpos_index]) and np.array_equal(playback.base_quat, qpos[:, 3:7])
    assert np.array_equal(playback.contacts, contacts) and 0 < contacts.mean() < 1
    origin = playback.base_pos[0, :2] - qpos[0, :2]
    np.testing.assert_array_equal(playback.feet_pos[..., 2], feet[..., 2])
    np.testing.assert_allclose(playback.feet_pos[..., :2] - feet[..., :2], np.broadcast_to(origin, feet[..., :2].shape), atol=1e-12)


def test_a_warm_start_not_carried_changes_the_steps(bound):
    """Why the replay carries it: restarting the solver cold every control period is not the same physics."""
    sim = load_sim_model("go1")
    joint_pos = bound.field("joint_pos")[30:60]
    batch = BatchSim(sim, threads=1)
    try:
        start = batch.settled_state(joint_pos[0], 0.2)
        carried, cold, warmstart = start.copy(), start.copy(), batch.final_warmstart()
        for target in joint_pos:
            ctrl = sim.pd_ctrl(target)[None]
            carried = batch.step(carried[None], ctrl, 20, warmstart)[0, -1]
            warmstart = batch.final_warmstart()
            cold = batch.step(cold[None], ctrl, 20)[0, -1]
        assert not np.array_equal(carried, cold)
    finally:
        batch.close()


def test_applied_forces_are_mj_steps_qfrc_applied():
    """``step_with_applied_forces`` is ``mj_step`` with ``qfrc_applied`` set: a torque on the base, exactly."""
    sim = load_sim_model("go1")
    data = mujoco.MjData(sim.model)
    sim.standing_state(data, height_margin=0.002)
    applied = np.zeros(sim.model.nv)
    applied[3:6] = (3.0, -2.0, 1.0)  # the free joint's rotational dofs: a torque in the base frame, N m
    batch = BatchSim(sim, threads=1)
    try:
        start, ctrl = batch.state_of(data)[None], data.ctrl[None].copy()
        pushed = batch.step_with_applied_forces(start, ctrl, applied[None], 50)[0, -1]
        plain = batch.step(start, ctrl, 50)[0, -1]
        data.qfrc_applied[:] = applied
        for _ in range(50):
            mujoco.mj_step(sim.model, data)
        assert np.array_equal(pushed, batch.state_of(data)) and not np.array_equal(pushed, plain)
    finally:
        batch.close()
