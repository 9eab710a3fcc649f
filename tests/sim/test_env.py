"""The imitation environment on every shipped robot, and its zero-correction equivalence with open-loop playback."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from robomimic_xfer.ingest import ingest
from robomimic_xfer.retarget.pipeline import processed_motion, retarget_motion
from robomimic_xfer.robots import load_sim_model
from robomimic_xfer.sim.env import ImitationEnv
from robomimic_xfer.sim.pca import fit_motion_pca, motion_features
from robomimic_xfer.sim.reference import reference_from_motion
from robomimic_xfer.sim.task import load_task
from robomimic_xfer.store import MotionStore
from tests.robots.test_morphology import SHIPPED

TASK = load_task()


@pytest.fixture(scope="module")
def trot(tmp_path_factory):
    store = MotionStore(tmp_path_factory.mktemp("env") / "store")
    ingest(None, store)
    raw = store.catalog(stage="raw")
    return processed_motion(store, raw[raw["label"] == "trot forward slowly"]["motion_id"].iloc[0])


def _reference(trot, robot):
    sim = load_sim_model(robot)
    return sim, reference_from_motion(retarget_motion(trot, robot, "mask"), sim.morphology.canonical_joints)


@pytest.mark.parametrize("robot", SHIPPED)
def test_every_robot_resets_and_steps_without_nan(trot, robot):
    sim, reference = _reference(trot, robot)
    env = ImitationEnv(sim, reference, TASK, envs=4, seed=1)
    actor, privileged = env.observations()
    assert actor.shape == (4, 4 + 2 * sim.morphology.dof + 2)
    rng = np.random.default_rng(0)
    for _ in range(30):
        rewards, terminated, time_outs, info = env.step(rng.normal(0, 1, (4, env.num_actions)))
        assert np.isfinite(rewards).all() and np.isfinite(env.observations()[0]).all()
        assert all(np.isfinite(term).all() and (term >= 0).all() and (term <= 1).all() for term in info["terms"].values())
    env.batch.close()


def test_solo8_observation_is_the_papers_22_values(trot):
    sim, reference = _reference(trot, "solo8")
    env = ImitationEnv(sim, reference, TASK, envs=2)
    assert env.observations()[0].shape == (2, 22) and env.num_actions == 8


def test_zero_correction_reproduces_open_loop_playback_exactly(trot):
    sim, reference = _reference(trot, "solo8")
    quiet = TASK.model_copy(update={"terminations": TASK.terminations.model_copy(update={"nonfoot_contact": False, "orientation_error_rad": None})})
    env = ImitationEnv(sim, reference, quiet, envs=2)
    data = mujoco.MjData(sim.model)
    mujoco.mj_setState(sim.model, data, env.initial_state, env.batch.spec)
    frames = 60
    for frame in range(frames):
        env.step(np.zeros((2, env.num_actions)))
        data.ctrl[:] = sim.pd_ctrl(reference.joint_pos[frame], reference.joint_vel[frame])
        data.qacc_warmstart[:] = 0.0
        for _ in range(env.substeps):
            mujoco.mj_step(sim.model, data)
    np.testing.assert_array_equal(env.states[0], env.batch.state_of(data))
    np.testing.assert_array_equal(env.states[1], env.states[0])


def test_terminations_and_time_outs(trot):
    sim, reference = _reference(trot, "solo8")
    env = ImitationEnv(sim, reference, TASK, envs=2)
    ended = np.zeros(2, dtype=bool)
    for _ in range(reference.frames):
        _, terminated, time_outs, info = env.step(np.zeros((2, env.num_actions)))
        ended |= terminated
        assert not (terminated & time_outs).any()
        assert not (info["nonfoot"] & ~terminated).any()  # a knee on the floor ends the episode
    assert ended.any()  # open loop, Solo8's knees touch the floor on this reference


def test_reference_state_init_starts_at_random_frames(trot):
    sim, reference = _reference(trot, "solo8")
    env = ImitationEnv(sim, reference, TASK.model_copy(update={"reference_state_init": True}), envs=16, seed=3)
    assert len(set(env.index.tolist())) > 4
    joints = env.states[:, env.batch.qpos][:, sim.qpos_index]
    np.testing.assert_allclose(joints, reference.joint_pos[env.index])


def test_pca_term_comes_every_window(trot):
    sim, reference = _reference(trot, "solo8")
    pca = fit_motion_pca([motion_features(reference.base_quat, reference.joint_pos, reference.base_lin_vel, reference.base_ang_vel)])
    task = TASK.model_copy(update={"pca": TASK.pca.model_copy(update={"enabled": True})})
    env = ImitationEnv(sim, reference, task, envs=2, pca=pca)
    values = [env.step(np.zeros((2, env.num_actions)))[3]["terms"]["pca"][0] for _ in range(32)]
    nonzero = [i for i, value in enumerate(values) if value > 0]
    assert nonzero and all(i % 16 == 15 for i in nonzero) and max(values) <= 1.0
