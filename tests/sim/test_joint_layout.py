"""The observation layouts (``observation.layout``) and the morphology descriptor: joints in canonical slots for 8-
and 12-DoF robots, descriptor features derived from the URDF and YAML, and the environment under each layout."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
import yaml

from robomimic_xfer.canonical import CANONICAL_JOINTS, LEGS
from robomimic_xfer.retarget.pipeline import retarget_motion
from robomimic_xfer.robots import load_morphology, load_sim_model
from robomimic_xfer.robots.config import ROBOTS_DIR
from robomimic_xfer.robots.descriptor import DESCRIPTOR_SIZE, FEATURES, LENGTH_SCALE_M, morphology_descriptor
from robomimic_xfer.sim.env import ImitationEnv
from robomimic_xfer.sim.joint_layout import LAYOUTS, joint_layout
from robomimic_xfer.sim.reference import reference_from_motion
from robomimic_xfer.sim.task import load_task, with_overrides

CANONICAL = with_overrides(load_task(), {"observation.layout": "canonical"}, "test")


def _feature(descriptor: np.ndarray, name: str) -> np.ndarray:
    start = 0
    for feature, size, _ in FEATURES:
        if feature == name:
            return descriptor[start : start + size]
        start += size
    raise KeyError(name)


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("robot", ["solo8", "go1"])
def test_joint_blocks_round_trip_in_every_layout(layout, robot):
    morphology = load_morphology(robot)
    slots = joint_layout(layout, morphology)
    values = np.random.default_rng(0).normal(size=(3, morphology.dof))
    wide = slots.widen(values)
    assert wide.shape == (3, 12 if layout == "canonical" else morphology.dof)
    assert np.array_equal(slots.narrow(wide), values)
    actions = np.random.default_rng(1).normal(size=(3, 2 * morphology.dof))  # angle and velocity corrections
    assert np.array_equal(slots.narrow_actions(slots.widen_actions(actions)), actions)
    if layout == "canonical":
        absent = [i for i, joint in enumerate(CANONICAL_JOINTS) if not morphology.has(joint)]
        assert len(absent) == 12 - morphology.dof and not wide[:, absent].any()
        assert [CANONICAL_JOINTS[i] for i in slots.slots] == morphology.canonical_joints
        assert slots.widen_actions(actions).shape == (3, 24)


def test_the_descriptor_reads_the_robot_not_its_name(tmp_path):
    """A Go1 copy with a longer front-left shank (its URDF) and stiffer gains (its YAML): the descriptor moves with
    them and nothing else; Solo8's absent HAA joints are 0 and marked absent."""
    from robomimic_xfer.robots.urdf import example_robot_data_urdf

    urdf = example_robot_data_urdf("go1").path.read_text()
    longer = re.sub(r'(<joint name="FL_foot_fixed".*?<origin rpy="0 0 0" xyz=")0 0 -0.213', r"\g<1>0 0 -0.3", urdf, count=1, flags=re.S)
    assert longer != urdf
    (tmp_path / "longleg.urdf").write_text(longer)
    content = yaml.safe_load((ROBOTS_DIR / "go1.yaml").read_text()) | {"name": "longleg", "urdf": "longleg.urdf"}
    content["pd"]["kp"] = 10 * content["pd"]["kp"]
    (tmp_path / "longleg.yaml").write_text(yaml.safe_dump(content))
    go1, longleg = load_morphology("go1"), load_morphology(tmp_path / "longleg.yaml")
    before, after = morphology_descriptor(go1), morphology_descriptor(longleg)
    assert before.shape == after.shape == (DESCRIPTOR_SIZE,) and DESCRIPTOR_SIZE == sum(size for _, size, _ in FEATURES)
    shanks = _feature(after, "segments").reshape(4, 3)[:, 2] * LENGTH_SCALE_M
    assert shanks[LEGS.index("FL")] == pytest.approx(0.3, abs=1e-6) and shanks[1:] == pytest.approx([0.213] * 3, abs=1e-6)
    assert _feature(after, "pd_gains")[0] == pytest.approx(_feature(before, "pd_gains")[0] + 1.0)
    assert _feature(after, "mass") == pytest.approx(_feature(before, "mass"))
    changed = {name for name, _, _ in FEATURES if not np.allclose(_feature(before, name), _feature(after, name))}
    assert changed == {"segments", "pd_gains", "standing_height"}  # the longer leg stands the base higher
    assert _feature(after, "standing_height") > _feature(before, "standing_height")
    solo8 = morphology_descriptor(load_morphology("solo8"))
    present = _feature(solo8, "joint_present")
    assert [joint for joint, flag in zip(CANONICAL_JOINTS, present) if flag] == load_morphology("solo8").canonical_joints
    haa = [i for i, joint in enumerate(CANONICAL_JOINTS) if joint.endswith("HAA")]
    assert not _feature(solo8, "joint_lower")[haa].any() and not _feature(solo8, "torque_limit")[haa].any()
    assert _feature(solo8, "mass")[0] == pytest.approx(math.log10(load_morphology("solo8").total_mass / 10))


def _env(trot, robot: str, task) -> ImitationEnv:
    sim = load_sim_model(robot)
    return ImitationEnv(sim, reference_from_motion(retarget_motion(trot, robot, "mask"), sim.morphology.canonical_joints), task, envs=2)


def test_the_canonical_layout_gives_every_robot_one_size_and_ignores_absent_joints(trot):
    solo8, go1 = _env(trot, "solo8", CANONICAL), _env(trot, "go1", CANONICAL)
    try:
        (actor, privileged), (go1_actor, go1_privileged) = solo8.observations(), go1.observations()
        assert actor.shape == go1_actor.shape and privileged.shape == go1_privileged.shape
        assert solo8.num_actions == go1.num_actions == 12
        frames = CANONICAL.observation.reference_frames
        assert actor.shape[1] == 4 + 12 + 12 + 2 + frames * (12 + 4) + DESCRIPTOR_SIZE
        assert np.allclose(actor[:, -DESCRIPTOR_SIZE:], morphology_descriptor(solo8.sim.morphology))
        haa = [i for i, joint in enumerate(CANONICAL_JOINTS) if joint.endswith("HAA")]
        assert not actor[:, 4:16][:, haa].any() and not actor[:, 16:28][:, haa].any()  # angles and velocities
    finally:
        solo8.batch.close()
        go1.batch.close()
    # the same actions but in the absent HAA slots: the same physics; a present slot's action does move the robot
    actions = np.random.default_rng(0).normal(size=(2, 12))
    absent, present = actions.copy(), actions.copy()
    absent[:, haa] += 5.0
    present[:, CANONICAL_JOINTS.index("FL_KFE")] += 5.0
    states = []
    for each in (actions, absent, present):
        env = _env(trot, "solo8", CANONICAL)
        env.step(each)
        states.append(env.states.copy())
        env.batch.close()
    assert np.array_equal(states[0], states[1]) and not np.array_equal(states[0], states[2])


def test_the_robot_layout_keeps_the_robots_own_sizes(trot):
    env = _env(trot, "solo8", load_task())
    try:
        frames = env.task.observation.reference_frames
        assert env.observations()[0].shape == (2, 4 + 8 + 8 + 2 + frames * (8 + 4)) and env.num_actions == 8
    finally:
        env.batch.close()
