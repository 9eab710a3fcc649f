"""The PyBullet sim-to-sim engine against MuJoCo's evaluation: open-loop tracking, observations, contacts, policies,
and the engine registry."""

from __future__ import annotations

import dataclasses
import sys

import mujoco
import numpy as np
import pytest

pytest.importorskip("pybullet")

from robomimic_xfer.canonical import LEGS
from robomimic_xfer.errors import XferError
from robomimic_xfer.evaluate.engines import DEFAULT_ENGINE, ENGINES, engine_recorder
from robomimic_xfer.evaluate.protocol import load_protocol
from robomimic_xfer.evaluate.pybullet_engine import BulletRobot, actor_observation, record_rollouts_pybullet
from robomimic_xfer.evaluate.recording import Rollouts, record_rollouts
from robomimic_xfer.robots import load_sim_model
from robomimic_xfer.sim.batch import BatchSim
from robomimic_xfer.sim.env import ImitationEnv
from robomimic_xfer.sim.library import FIELDS
from robomimic_xfer.sim.reference import load_reference
from robomimic_xfer.sim.task import load_task

TASK = load_task()
PROTOCOL = load_protocol(seeds=[0], gain_scales=[1.0])
FRAMES = 100  # 2 s of the trot: enough to walk, short enough for a few seconds per engine

# Measured (Solo8, the three bundled motions retargeted by mask, their first 100 frames, seeds 0-2): each engine's
# joint RMSE against the reference 0.15-0.18 rad, the two within 0.015 rad of each other (0.005 on this trot); the
# per-frame joint angles of the two engines 0.019-0.043 rad RMS apart (0.019 on this trot). The tolerances are about
# twice the worst measured, and far below what a convention error gives (a swapped quaternion order or joint order
# tracks nothing: errors of the order of the 0.2 rad the reference itself is away from).
JOINT_RMSE_TOLERANCE_RAD = 0.03  # |joint RMSE (MuJoCo) - joint RMSE (PyBullet)|
PER_FRAME_TOLERANCE_RAD = 0.05  # RMS over frames and joints of joint angle (MuJoCo) - joint angle (PyBullet)
BASE_HEIGHT_TOLERANCE_M = 0.01  # mean base height (measured 2 mm apart: Bullet's contacts barely penetrate)
PROGRESS_TOLERANCE = 0.3  # forward progress within this fraction of MuJoCo's (measured 0.175 m against 0.199 m)


def _cut(reference, frames: int):
    """The reference's first ``frames`` frames (as tests/sim/test_env.py's ``_cut``)."""
    return dataclasses.replace(reference, motion_id=f"{reference.motion_id}-first-{frames}",
                               **{name: getattr(reference, name)[:frames] for name in FIELDS})


@pytest.fixture(scope="module")
def solo8():
    return load_sim_model("solo8")


@pytest.fixture(scope="module")
def trot(solo8_motion):
    store, motion_id = solo8_motion
    return load_reference(store, "solo8", motion_id)


@pytest.fixture(scope="module")
def both_engines(solo8, trot):
    reference = _cut(trot, FRAMES)
    return reference, record_rollouts(solo8, reference, TASK, PROTOCOL), record_rollouts_pybullet(solo8, reference, TASK, PROTOCOL)


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(values))))


def test_open_loop_pybullet_tracks_the_reference_as_mujoco_does(both_engines):
    reference, mj, pb = both_engines
    ref_joints = reference.joint_pos[: mj.frames]
    mj_rmse, pb_rmse = _rms(mj.joint_pos - ref_joints), _rms(pb.joint_pos - ref_joints)
    assert abs(mj_rmse - pb_rmse) < JOINT_RMSE_TOLERANCE_RAD, (mj_rmse, pb_rmse)
    assert _rms(mj.joint_pos - pb.joint_pos) < PER_FRAME_TOLERANCE_RAD
    assert abs(mj.base_pos[..., 2].mean() - pb.base_pos[..., 2].mean()) < BASE_HEIGHT_TOLERANCE_M
    mj_progress, pb_progress = (r.base_pos[:, -1, 0] - r.base_pos[:, 0, 0] for r in (mj, pb))
    assert (mj_progress > 0.1).all() and (pb_progress > 0.1).all()  # the trot forward walks forward in both
    assert np.all(np.abs(pb_progress - mj_progress) < PROGRESS_TOLERANCE * mj_progress)
    assert np.sign(pb.base_vel[..., 0].mean()) == np.sign(mj.base_vel[..., 0].mean())
    # both stay upright: no fall, and the base above 60 % of the standing height throughout
    assert (pb.base_pos[..., 2] > 0.6 * 0.24).all() and (mj.base_pos[..., 2] > 0.6 * 0.24).all()


def test_rollouts_have_mujocos_fields_and_shapes(both_engines):
    _, mj, pb = both_engines
    assert (pb.fps, pb.physics_dt) == (mj.fps, mj.physics_dt)
    for field in dataclasses.fields(Rollouts):
        if field.name in ("fps", "physics_dt", "rewards", "states"):
            continue
        mine, theirs = getattr(pb, field.name), getattr(mj, field.name)
        assert mine.shape == theirs.shape and mine.dtype == theirs.dtype, field.name
    assert pb.states.shape == mj.states.shape[:2] + (0,)
    assert pb.rewards.keys() == mj.rewards.keys()
    assert all(pb.rewards[key].shape == mj.rewards[key].shape for key in mj.rewards)
    assert np.all((pb.rewards["joints"] > 0) & (pb.rewards["joints"] <= 1))
    np.testing.assert_array_equal(pb.joint_target, mj.joint_target)  # open loop: the reference's angles, in both


def test_observation_is_the_environments_for_the_same_state(solo8, trot):
    """A constructed state (tilted, moving base; bent, moving joints) set in MuJoCo's environment and in PyBullet
    gives the same actor observation, base velocity and foot frames."""
    reference = _cut(trot, 40)
    quiet = TASK.model_copy(update={"terminations": TASK.terminations.off(), "reference_state_init": False})
    env = ImitationEnv(solo8, reference, quiet, 1)
    rng = np.random.default_rng(3)
    qpos, qvel = env.batch.qpos, env.batch.qvel
    state = env.states[0].copy()
    quat = rng.normal(size=4)
    quat = quat / np.linalg.norm(quat) * np.sign(quat[0])
    position = state[qpos].copy()
    position[:7] = [0.3, -0.2, 0.4, *quat]
    position[solo8.qpos_index] = reference.joint_pos[5] + rng.normal(0, 0.3, solo8.morphology.dof)
    velocity = rng.normal(0, 1.0, solo8.model.nv)
    state[qpos], state[qvel] = position, velocity
    env.states[:] = state
    env.index[:] = 7
    expected = env.observations()[0]
    with BulletRobot(solo8) as robot:
        robot.set_state(position[:3], position[3:7], position[solo8.qpos_index], velocity[solo8.dof_index], velocity[:3], velocity[3:6])
        got = robot.state()
        observation = actor_observation(got.base_quat[None], got.joint_pos[None], got.joint_vel[None], 7, reference,
                                        quiet.observation.reference_frames)
        np.testing.assert_allclose(observation, expected, atol=1e-9)
        np.testing.assert_allclose(got.base_velocity, env._base_velocity()[0], atol=1e-6)  # PyBullet keeps base velocities in float32
        np.testing.assert_allclose(got.base_pos, position[:3], atol=1e-9)
        feet = env.batch.probe(state).xpos[[solo8.foot_bodies[leg] for leg in LEGS]]
        np.testing.assert_allclose(robot.feet_pos(), feet, atol=1e-6)
    env.batch.close()


def test_settled_robot_stands_on_four_feet_where_mujocos_does(solo8, trot):
    with BulletRobot(solo8) as robot:
        robot.settle(trot.joint_pos[0], TASK.control.hold_s)
        feet, others = robot.ground_contacts()
        assert feet.all() and others == 0
        geoms, _ = robot.floor_contacts()
        assert set(geoms[:, 1]) == {geom for leg in LEGS for geom in solo8.foot_geoms[leg]}
        state = robot.state()
    batch = BatchSim(solo8, 1)
    settled = batch.settled_state(trot.joint_pos[0], TASK.control.hold_s)
    batch.close()
    position = settled[batch.qpos]
    # measured: 1.8 mm higher (MuJoCo's soft contacts sink 0.6-0.8 mm), joints within 0.008 rad, tilt within 0.002
    assert abs(state.base_pos[2] - position[2]) < 0.005
    np.testing.assert_allclose(state.joint_pos, position[solo8.qpos_index], atol=0.02)
    np.testing.assert_allclose(state.base_quat, position[3:7], atol=0.01)


def test_links_fused_in_mujoco_map_to_the_body_they_went_into():
    """ANYmal C's URDF has 79 links, its MuJoCo model 18 bodies (``fuse_static``): every PyBullet link finds its body,
    and the robot stands on its four feet in its standing pose."""
    sim = load_sim_model("anymal_c")
    assert len(sim.fused_links) > 40
    with BulletRobot(sim) as robot:
        assert len(robot.link_body) == len(sim.fused_links) + sim.model.nbody - 1  # every link but the world
        for name, link in robot.link_of.items():
            assert robot.link_body[link] == sim.body_of_link(name) >= 0
        robot.settle(np.array([joint.standing for joint in sim.morphology.joints]), TASK.control.hold_s)
        feet, others = robot.ground_contacts()
        assert feet.all() and others == 0


def test_kneeling_robot_has_nonfoot_contacts_by_mujocos_rule(solo8):
    """Thighs straight down, shanks folded up: the robot rests on its knees, feet in the air. PyBullet counts the
    knees as non-foot contacts, and MuJoCo does too in the same state (1 mm lower: its contacts need overlap)."""
    pose = np.array([0.0, -2.2, 0.0, -2.2, 0.0, 2.2, 0.0, 2.2])  # FL, FR, HL, HR (HFE, KFE)
    with BulletRobot(solo8) as robot:
        robot.set_state([0.0, 0.0, 0.22], [1.0, 0.0, 0.0, 0.0], pose)
        robot.pd_steps(pose, np.zeros(solo8.morphology.dof), 500)
        feet, others = robot.ground_contacts()
        assert not feet.any() and others >= 4
        geoms, _ = robot.floor_contacts()
        knees = {solo8.model.geom_bodyid[geom] for geom in geoms[:, 1]}
        state = robot.state()
    data = mujoco.MjData(solo8.model)
    data.qpos[:3], data.qpos[3:7] = state.base_pos - [0.0, 0.0, 0.001], state.base_quat
    data.qpos[solo8.qpos_index] = state.joint_pos
    mujoco.mj_kinematics(solo8.model, data)
    mujoco.mj_collision(solo8.model, data)
    mj_feet, mj_others = solo8.ground_contacts(data)
    assert not mj_feet.any() and mj_others >= 4
    floor = (data.contact.geom[: data.ncon] == solo8.floor_geom).any(axis=1)
    touching = data.contact.geom[: data.ncon][floor].max(axis=1)
    assert {solo8.model.geom_bodyid[geom] for geom in touching} == knees


def test_policy_sees_actor_observations_and_corrects_the_targets(solo8, trot):
    reference = _cut(trot, 12)
    dof = solo8.morphology.dof
    action = np.linspace(-1.0, 1.0, dof)
    seen = []

    def policy(observations: np.ndarray) -> np.ndarray:
        seen.append(observations.copy())
        return np.tile(action, (len(observations), 1))

    protocol = load_protocol(seeds=[0, 1], gain_scales=[1.0])
    task = TASK.model_copy(update={"control": TASK.control.model_copy(update={"hold_s": 0.3})})  # a quicker start
    rollouts = record_rollouts_pybullet(solo8, reference, task, protocol, policy)
    width = 4 + 2 * dof + 2 + TASK.observation.reference_frames * (dof + 4)
    assert len(seen) == reference.frames - 1 and all(obs.shape == (2, width) for obs in seen)
    expected = reference.joint_pos[:-1] + TASK.control.action_scale * np.tanh(action)
    np.testing.assert_allclose(rollouts.joint_target, np.broadcast_to(expected, rollouts.joint_target.shape))
    np.testing.assert_allclose(seen[3][:, 4 : 4 + dof], rollouts.joint_pos[:, 2], atol=1e-12)  # the state it acts on
    assert rollouts.rewards["action_difference"][:, 1:].min() == pytest.approx(1.0)  # a constant correction
    open_loop = record_rollouts_pybullet(solo8, reference, task, protocol)
    assert np.abs(rollouts.joint_pos[:, -1] - open_loop.joint_pos[:, -1]).max() > 0.05


def test_policy_with_a_memory_sees_its_last_angles_and_corrections(solo8, trot):
    """``observation.history_steps`` in PyBullet: the same memory, in the same place, as ``ImitationEnv``'s."""
    reference = _cut(trot, 8)
    dof = solo8.morphology.dof
    seen = []

    def policy(observations: np.ndarray) -> np.ndarray:
        seen.append(observations.copy())
        return np.full((len(observations), dof), 0.4)

    task = TASK.model_copy(update={"control": TASK.control.model_copy(update={"hold_s": 0.3}),
                                   "observation": TASK.observation.model_copy(update={"history_steps": 2})})
    record_rollouts_pybullet(solo8, reference, task, PROTOCOL, policy)
    width = 4 + 2 * dof + 2 + task.observation.reference_frames * (dof + 4)
    assert all(obs.shape == (1, width + 2 * (dof + dof)) for obs in seen)
    angles = [obs[0, 4 : 4 + dof] for obs in seen]
    memory = [obs[0, width:] for obs in seen]
    np.testing.assert_array_equal(memory[0], np.concatenate([angles[0], angles[0], np.zeros(2 * dof)]))
    correction = task.control.action_scale * np.tanh(0.4)
    np.testing.assert_allclose(memory[3], np.concatenate([angles[2], angles[1], np.full(2 * dof, correction)]))


def test_engine_registry():
    assert DEFAULT_ENGINE == "mujoco" and set(ENGINES) == {"mujoco", "pybullet"}
    assert engine_recorder("mujoco") is record_rollouts
    assert engine_recorder("pybullet") is record_rollouts_pybullet
    assert ENGINES["pybullet"].extra == "sim2sim" and ENGINES["mujoco"].extra is None
    with pytest.raises(XferError, match="mujoco, pybullet"):
        engine_recorder("gazebo")


def test_pybullet_engine_without_pybullet_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "pybullet", None)  # import pybullet now raises ImportError
    with pytest.raises(XferError, match=r"pip install 'robomimic-xfer\[sim2sim\]'"):
        engine_recorder("pybullet")
    assert engine_recorder("mujoco") is record_rollouts
