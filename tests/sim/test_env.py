"""The imitation environment on every shipped robot, and its zero-correction equivalence with open-loop playback."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from robomimic_xfer.retarget.pipeline import retarget_motion
from robomimic_xfer.robots import load_sim_model
from robomimic_xfer.sim.env import RESET_FOOT_MARGIN_M, TERMINATIONS, ImitationEnv
from robomimic_xfer.sim.library import FIELDS, MotionLibrary
from robomimic_xfer.sim.pca import fit_motion_pca, motion_features
from robomimic_xfer.sim.reference import reference_from_motion
from robomimic_xfer.sim.task import load_task
from tests.robots.test_morphology import SHIPPED

TASK = load_task()  # the default, faithful task
PAPER = load_task("paper")


def _reference(trot, robot):
    sim = load_sim_model(robot)
    return sim, reference_from_motion(retarget_motion(trot, robot, "mask"), sim.morphology.canonical_joints)


@pytest.mark.parametrize("robot", SHIPPED)
def test_every_robot_resets_and_steps_without_nan(trot, robot):
    sim, reference = _reference(trot, robot)
    env = ImitationEnv(sim, reference, TASK, envs=4, seed=1)
    actor, privileged = env.observations()
    upcoming = TASK.observation.reference_frames * (sim.morphology.dof + 4)
    assert actor.shape == (4, 4 + 2 * sim.morphology.dof + 2 + upcoming)
    rng = np.random.default_rng(0)
    for _ in range(30):
        rewards, terminated, time_outs, info = env.step(rng.normal(0, 1, (4, env.num_actions)))
        assert np.isfinite(rewards).all() and np.isfinite(env.observations()[0]).all()
        assert all(np.isfinite(term).all() and (term >= 0).all() and (term <= 1).all() for term in info.terms.values())
    env.batch.close()


def test_solo8_observation_is_the_papers_22_values(trot):
    sim, reference = _reference(trot, "solo8")
    env = ImitationEnv(sim, reference, PAPER, envs=2)
    assert env.observations()[0].shape == (2, 22) and env.num_actions == 8


def test_upcoming_reference_frames_are_observed(trot):
    sim, reference = _reference(trot, "solo8")
    task = PAPER.model_copy(update={"observation": PAPER.observation.model_copy(update={"reference_frames": 3})})
    env = ImitationEnv(sim, reference, task, envs=2)
    env.index[:] = [10, reference.frames - 2]
    upcoming = env.observations()[0][:, 22:]
    assert upcoming.shape == (2, 3 * (8 + 4))
    np.testing.assert_allclose(upcoming[0, :24], reference.joint_pos[10:13].reshape(-1))
    np.testing.assert_array_equal(upcoming[0, 24:], reference.contacts[10:13].reshape(-1))
    last = reference.frames - 1  # past the end, the last frame repeats
    np.testing.assert_allclose(upcoming[1, :24], reference.joint_pos[[last - 1, last, last]].reshape(-1))


def test_the_actor_remembers_its_last_observed_angles_and_corrections(trot):
    sim, reference = _reference(trot, "solo8")
    task = PAPER.model_copy(update={"observation": PAPER.observation.model_copy(update={"history_steps": 2}),
                                    "terminations": PAPER.terminations.off()})
    env = ImitationEnv(sim, reference, task, envs=2)
    angles = lambda obs: obs[:, 4:12]  # noqa: E731  the observed joint angles
    first = env.observations()[0]
    assert first.shape == (2, 22 + 2 * (8 + 8))
    np.testing.assert_array_equal(first[:, 22:38], np.tile(angles(first), 2))  # before the first step: the first angles
    np.testing.assert_array_equal(first[:, 38:], 0.0)  # ... and no corrections
    actions = [np.full((2, 8), 0.3), np.full((2, 8), -0.2)]
    seen = [first]
    for action in actions:
        env.step(action)
        seen.append(env.observations()[0])
    memory = seen[2][:, 22:]
    np.testing.assert_array_equal(memory[:, :8], angles(seen[1]))  # newest first
    np.testing.assert_array_equal(memory[:, 8:16], angles(seen[0]))
    np.testing.assert_allclose(memory[:, 16:24], task.control.action_scale * np.tanh(-0.2))
    np.testing.assert_allclose(memory[:, 24:32], task.control.action_scale * np.tanh(0.3))
    env.reset(np.array([1]))  # a new episode forgets
    restarted = env.observations()[0]
    np.testing.assert_array_equal(restarted[1, 22:38], np.tile(angles(restarted)[1], 2))
    np.testing.assert_array_equal(restarted[1, 38:], 0.0)
    np.testing.assert_array_equal(restarted[0, 22:], memory[0])
    env.batch.close()


def test_zero_correction_reproduces_open_loop_playback_exactly(trot):
    sim, reference = _reference(trot, "solo8")
    quiet = PAPER.model_copy(update={"terminations": PAPER.terminations.off()})
    env = ImitationEnv(sim, reference, quiet, envs=2)
    data = mujoco.MjData(sim.model)
    mujoco.mj_setState(sim.model, data, env.initial_states[0], env.batch.spec)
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
    env = ImitationEnv(sim, reference, PAPER, envs=2)
    ended = np.zeros(2, dtype=bool)
    for _ in range(reference.frames):
        _, terminated, time_outs, info = env.step(np.zeros((2, env.num_actions)))
        ended |= terminated
        assert not (terminated & time_outs).any()
        assert not (info.nonfoot & ~terminated).any()  # a knee on the floor ends the episode
        np.testing.assert_array_equal(info.terminations["nonfoot_contact"], info.nonfoot)
    assert ended.any()  # open loop, Solo8's knees touch the floor on this reference


@pytest.mark.parametrize(
    ("limits", "expected"),
    [
        ({"nonfoot_contact": True}, {"nonfoot_contact": [True, False, False, False]}),
        ({"nonfoot_contact": False, "orientation_error_rad": 0.35}, {"orientation": [False, True, False, False]}),
        ({"nonfoot_contact": False, "joint_rmse_rad": 0.25}, {"joints": [False, False, True, False]}),
        ({"nonfoot_contact": True, "orientation_error_rad": 0.35, "joint_rmse_rad": 0.25},
         {"nonfoot_contact": [True, False, False, False], "orientation": [False, True, False, False], "joints": [False, False, True, False]}),
        ({"nonfoot_contact": False}, {}),
    ],
)
def test_each_termination_fires_on_its_own_cause_only(trot, limits, expected):
    sim, reference = _reference(trot, "solo8")
    task = TASK.model_copy(update={"terminations": TASK.terminations.model_validate(limits)})
    env = ImitationEnv(sim, reference, task, envs=4)
    # copy 0: a knee on the floor; 1: tilted 0.4 rad; 2: joints 0.3 rad RMS off; 3: tracking within every bound
    causes = env.terminations(nonfoot=np.array([1, 0, 0, 0]), orientation=np.array([0.0, 0.4, 0.1, 0.34]),
                              joints_rms=np.array([0.0, 0.1, 0.3, 0.24]))
    assert list(causes) == list(TERMINATIONS)
    for cause in TERMINATIONS:
        np.testing.assert_array_equal(causes[cause], expected.get(cause, [False] * 4), err_msg=cause)
    env.batch.close()


def test_tracking_failure_ends_the_episode_in_a_step(trot):
    sim, reference = _reference(trot, "solo8")
    task = PAPER.model_copy(update={"terminations": PAPER.terminations.off().model_copy(update={"joint_rmse_rad": 0.25})})
    env = ImitationEnv(sim, reference, task, envs=2)
    actions = np.zeros((2, env.num_actions))
    actions[0] = 3.0  # tanh(3) * 0.5 rad: every target 0.5 rad off the reference
    for _ in range(10):
        _, terminated, _, info = env.step(actions)
        if terminated[0]:
            break
    assert terminated[0] and info.terminations["joints"][0] and info.joint_error[0] > 0.25
    assert not terminated[1]


@pytest.mark.parametrize("robot", ["solo8", "anymal"])
def test_reference_state_init_starts_at_random_frames_feet_on_the_floor(trot, robot):
    sim, reference = _reference(trot, robot)
    env = ImitationEnv(sim, reference, TASK.model_copy(update={"reference_state_init": True}), envs=16, seed=3)
    assert len(set(env.index.tolist())) > 4
    joints = env.states[:, env.batch.qpos][:, sim.qpos_index]
    np.testing.assert_allclose(joints, reference.joint_pos[env.index])
    np.testing.assert_allclose(env.states[:, env.batch.qpos][:, 3:7], reference.base_quat[env.index])
    for state in env.states:  # the mask reference keeps the Go1's height; each start is put down on its own feet
        lowest = env.batch.probe(state).xpos[env.foot_bodies][:, 2].min() - sim.morphology.foot_radius
        assert lowest == pytest.approx(RESET_FOOT_MARGIN_M, abs=1e-9)
    env.batch.close()


def test_pca_term_comes_every_window(trot):
    sim, reference = _reference(trot, "solo8")
    pca = fit_motion_pca([motion_features(reference.base_quat, reference.joint_pos, reference.base_lin_vel, reference.base_ang_vel)])
    task = PAPER.model_copy(update={"pca": PAPER.pca.model_copy(update={"enabled": True})})
    env = ImitationEnv(sim, reference, task, envs=2, pca=pca)
    values = [env.step(np.zeros((2, env.num_actions)))[3].terms["pca"][0] for _ in range(32)]
    nonzero = [i for i, value in enumerate(values) if value > 0]
    assert nonzero and all(i % 16 == 15 for i in nonzero) and max(values) <= 1.0


def _cut(reference, frames: int, lift: float = 0.0):
    """Another motion made of ``reference``'s first ``frames``, its joint angles raised by ``lift`` rad."""
    arrays = {name: getattr(reference, name)[:frames] for name in FIELDS}
    arrays["joint_pos"] = arrays["joint_pos"] + lift
    return dataclasses.replace(reference, motion_id=f"{reference.motion_id}-first-{frames}", **arrays)


def test_several_motions_each_copy_tracks_its_own(trot):
    """A library of the trot and a shorter copy of it lifted by 0.05 rad: each copy observes, is rewarded against and
    times out on the motion it was dealt."""
    sim, long = _reference(trot, "solo8")
    short = _cut(long, 60, lift=0.05)
    task = TASK.model_copy(update={"reference_state_init": False, "terminations": TASK.terminations.off(),
                                   "motion_sampling": TASK.motion_sampling.model_copy(update={"kind": "uniform"})})
    env = ImitationEnv(sim, MotionLibrary.of([long, short]), task, envs=8, seed=2)
    assert set(env.motion.tolist()) == {0, 1} and env.max_episode_length == long.frames - 1
    dof, frames = sim.morphology.dof, TASK.observation.reference_frames
    upcoming = env.observations()[0][:, -frames * (dof + 4):]
    for copy, motion in enumerate(env.motion):  # each copy's window is its own motion's first frames
        expected = (long, short)[motion].joint_pos[:frames].ravel()
        np.testing.assert_allclose(upcoming[copy, : frames * dof], expected)
        np.testing.assert_array_equal(env.states[copy], env.initial_states[motion])  # settled in its own first pose
    settled = env.initial_states[:, env.batch.qpos][:, sim.qpos_index]
    assert np.abs(settled[1] - settled[0]).mean() > 0.02  # the lifted first pose settles elsewhere
    dealt = env.motion.copy()
    for step in range(short.frames - 1):
        _, terminated, time_outs, info = env.step(np.zeros((8, env.num_actions)))
        assert not terminated.any() and (info.motion == dealt).all()
    assert time_outs.tolist() == (dealt == 1).tolist()  # the short motion's copies end, the long one's go on
    assert (env.index[dealt == 0] == short.frames - 1).all() and (env.index[dealt == 1] == 0).all()
    env.batch.close()


def test_reference_state_init_draws_frames_within_each_motion(trot):
    sim, long = _reference(trot, "solo8")
    short = _cut(long, 20)
    env = ImitationEnv(sim, MotionLibrary.of([long, short]), TASK.model_copy(update={"reference_state_init": True}), envs=32, seed=4)
    assert (env.index < env.episode_lengths[env.motion]).all() and env.index[env.motion == 0].max() > 20
    np.testing.assert_allclose(env.states[:, env.batch.qpos][:, sim.qpos_index], env.library.joint_pos[env.motion, env.index])
    env.batch.close()
