"""Robot YAML ``locked_joints``: each joint fixed at its angle where the URDF is read (robots/urdf_lock.py), so
Pinocchio, MuJoCo, the viewer and PyBullet see the same locked robot; errors name the YAML and the key."""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

from robomimic_xfer.robots import load_morphology, load_sim_model
from robomimic_xfer.robots.mjcf import build_spec
from robomimic_xfer.robots.urdf import UrdfSource, example_robot_data_urdf
from robomimic_xfer.robots.urdf_lock import LockError, lock_joints
from robomimic_xfer.yaml_config import ConfigError

FIXTURES = Path(__file__).with_name("fixture_robots")
ANYMAL_KINOVA = FIXTURES / "anymal_kinova.yaml"
END_EFFECTOR = "j2s6s200_end_effector"

CHAIN = """<robot name="chain">
  <link name="base"/><link name="one"/><link name="two"/><link name="three"/><link name="tip"/>
  <joint name="turn" type="revolute"><parent link="base"/><child link="one"/>
    <origin xyz="0.1 0.2 -0.3" rpy="0.3 -0.2 0.5"/><axis xyz="0 1 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="spin" type="continuous"><parent link="one"/><child link="two"/>
    <origin xyz="0 0.4 0" rpy="-1.2 0.1 0"/><axis xyz="1 0 0"/><dynamics damping="0.1"/></joint>
  <joint name="slide" type="prismatic"><parent link="two"/><child link="three"/>
    <origin xyz="0.05 0 0.1" rpy="0 0.7 0"/><axis xyz="0 0 2"/><limit lower="0" upper="0.5" effort="1" velocity="1"/></joint>
  <joint name="weld" type="fixed"><parent link="three"/><child link="tip"/><origin xyz="0.2 0 0"/></joint>
</robot>"""
ANGLES = {"turn": 0.6, "spin": 2.5, "slide": 0.3}


def _tip(xml: str, angles: dict[str, float]):
    """The placement of frame ``tip`` of the URDF ``xml`` with its joints at ``angles`` (by name)."""
    import pinocchio as pin

    model = pin.buildModelFromXML(xml)
    q = pin.neutral(model)
    for joint in range(1, model.njoints):
        angle, index = angles[model.names[joint]], model.idx_qs[joint]
        if model.nqs[joint] == 2:  # a continuous joint: (cos, sin) of its angle
            q[index : index + 2] = np.cos(angle), np.sin(angle)
        else:
            q[index] = angle
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    return data.oMf[model.getFrameId("tip")]


@pytest.mark.parametrize("locked", [["turn"], ["spin"], ["slide"], ["turn", "spin", "slide"]])
def test_a_locked_joint_is_fixed_where_its_motion_put_its_child(locked):
    """Revolute (a skew axis), continuous and prismatic joints: the tip is where the unlocked chain puts it at the
    angles; the locked joints are fixed and keep no axis, limit or dynamics."""
    root = lock_joints(ET.fromstring(CHAIN), {name: ANGLES[name] for name in locked})
    for name in locked:
        joint = root.find(f"joint[@name='{name}']")
        assert joint.get("type") == "fixed" and [child.tag for child in joint] == ["parent", "child", "origin"]
    moving = {name: angle for name, angle in ANGLES.items() if name not in locked}
    placement, expected = _tip(ET.tostring(root, encoding="unicode"), moving), _tip(CHAIN, ANGLES)
    assert np.allclose(placement.homogeneous, expected.homogeneous, atol=1e-12)


@pytest.mark.parametrize(("locked", "message"), [
    ({"bend": 0.0}, r"no joint 'bend' in the URDF \(its moving joints: turn, spin, slide\)"),
    ({"weld": 0.0}, r"joint 'weld' is already fixed in the URDF"),
    ({"turn": 1.5}, r"1.5 is outside the joint's limits in the URDF, <limit lower=-1 upper=1>"),
    ({"slide": -0.1}, r"-0.1 is outside the joint's limits in the URDF, <limit lower=0 upper=0.5>"),
])
def test_a_joint_that_cannot_be_locked_is_named(locked, message):
    with pytest.raises(LockError, match=message) as raised:
        lock_joints(ET.fromstring(CHAIN), locked)
    assert raised.value.joint == next(iter(locked))
    lock_joints(ET.fromstring(CHAIN), {"spin": 100.0})  # a continuous joint has no limits


def test_a_joint_mimicking_a_locked_one_must_be_locked_too():
    mimicking = CHAIN.replace('<dynamics damping="0.1"/>', '<mimic joint="turn" multiplier="2"/>')
    with pytest.raises(LockError, match=r"joint 'spin' mimics it: lock that joint too"):
        lock_joints(ET.fromstring(mimicking), {"turn": 0.5})
    lock_joints(ET.fromstring(mimicking), {"turn": 0.5, "spin": 1.0})


def _anymal_kinova(tmp_path: Path, edit) -> Path:
    content = yaml.safe_load(ANYMAL_KINOVA.read_text())
    edit(content)
    path = tmp_path / "broken.yaml"
    path.write_text(yaml.safe_dump(content))
    return path


@pytest.mark.parametrize(("edit", "message"), [
    (lambda c: c["locked_joints"]["joints"].update(j2s6s200_joint_7=0.0),
     r"locked_joints.joints.j2s6s200_joint_7: no joint 'j2s6s200_joint_7' in the URDF"),
    (lambda c: c["locked_joints"]["joints"].update(j2s6s200_joint_finger_1=0.0),
     r"locked_joints.joints.j2s6s200_joint_finger_1: joint 'j2s6s200_joint_finger_1' is already fixed in the URDF"),
    (lambda c: c["locked_joints"]["joints"].update(j2s6s200_joint_2=0.5),
     r"locked_joints.joints.j2s6s200_joint_2: 0.5 is outside the joint's limits in the URDF, <limit lower=0.820305 upper=5.46288>"),
    (lambda c: c["locked_joints"]["joints"].update(LF_HAA=0.0),
     r"locked_joints: Value error, joints.LF_HAA: also given a standing angle \(standing.joints.LF_HAA\)"),
    (lambda c: c["locked_joints"].pop("source"), r"locked_joints.source: Field required"),
    (lambda c: c.update(urdf=None, mjcf="anymal.xml"), r"locked_joints: Value error, only for a urdf: lock an MJCF's joint in the MJCF"),
])
def test_bad_locked_joints_errors_name_file_and_key(tmp_path, edit, message):
    with pytest.raises(ConfigError, match=rf"broken.yaml: {message}"):
        load_morphology(_anymal_kinova(tmp_path, edit))


def _anymal_kinova_at(q_arm: dict[str, float]):
    """example-robot-data's anymal_kinova (nothing locked) with the legs at the fixture's standing angles and the
    arm at ``q_arm``: its Pinocchio model and data after forward kinematics."""
    import pinocchio as pin

    content = yaml.safe_load(ANYMAL_KINOVA.read_text())
    model = pin.buildModelFromUrdf(str(example_robot_data_urdf("anymal_kinova").path), pin.JointModelFreeFlyer())
    q = pin.neutral(model)
    for name, angle in (content["standing"]["joints"] | q_arm).items():
        q[model.idx_qs[model.getJointId(name)]] = angle
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    return model, data


def _relative(model, data, frame: str):
    return data.oMf[model.getFrameId("base")].inverse() * data.oMf[model.getFrameId(frame)]


def test_pinocchio_and_mujoco_carry_the_arm_where_the_unlocked_robot_holds_it():
    """The end effector, in the base frame at the standing pose: the unlocked URDF at the locked angles (Pinocchio),
    the morphology's Pinocchio model and the MuJoCo model agree."""
    import mujoco
    import pinocchio as pin

    sim = load_sim_model(ANYMAL_KINOVA)
    morphology = sim.morphology
    expected = _relative(*_anymal_kinova_at(morphology.spec.config.locked_joints.joints), END_EFFECTOR)

    model = morphology.model_file.pinocchio_model()
    assert model.nq == 7 + 12 and not any(name.startswith("j2s6s200") for name in model.names)
    q = pin.neutral(model)
    for joint in morphology.joints:
        q[model.idx_qs[model.getJointId(joint.name)]] = joint.standing
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    assert np.allclose(_relative(model, data, END_EFFECTOR).homogeneous, expected.homogeneous, atol=1e-9)

    assert sim.body_of_link(END_EFFECTOR) == sim.body_of_link("base")  # the locked arm is fused into the base
    unfused = build_spec(morphology)[0].compile()  # where its links are, before they are fused
    mj_data = mujoco.MjData(unfused)
    sim.standing_state(mj_data)  # the fused model's state: the same joints
    mujoco.mj_forward(unfused, mj_data)
    base, tip = (mujoco.mj_name2id(unfused, mujoco.mjtObj.mjOBJ_BODY, name) for name in ("base", END_EFFECTOR))
    rotation = mj_data.xmat[base].reshape(3, 3)
    assert np.allclose(rotation.T @ (mj_data.xpos[tip] - mj_data.xpos[base]), expected.translation, atol=1e-5)
    assert np.allclose(rotation.T @ mj_data.xmat[tip].reshape(3, 3), expected.rotation, atol=1e-5)


def test_robots_show_lists_the_locked_joints():
    from typer.testing import CliRunner

    from robomimic_xfer.cli import app

    shown = CliRunner().invoke(app, ["robots", "show", str(ANYMAL_KINOVA)], env={"COLUMNS": "400"})
    assert shown.exit_code == 0, shown.output
    assert "locked joints" in shown.output and "j2s6s200_joint_1 +4.712, j2s6s200_joint_2 +3.665" in shown.output


def test_the_model_cache_tells_locked_angles_apart(tmp_path):
    from robomimic_xfer.robots.mjcf import _cache_key

    moved = _anymal_kinova(tmp_path, lambda c: c["locked_joints"]["joints"].update(j2s6s200_joint_4=0.3))
    assert _cache_key(load_morphology(moved)) != _cache_key(load_morphology(ANYMAL_KINOVA))
    models = [load_sim_model(path).model for path in (ANYMAL_KINOVA, moved)]
    centres = [model.body("base").ipos for model in models]  # the arm is fused into the base: joint 4 moved its mass
    assert not np.allclose(*centres)


def test_the_viewer_draws_the_locked_robot(tmp_path):
    """A locked robot's viewer URDF is a copy with the locked joints fixed, also where the viewer draws the visual
    meshes (a relative mesh path made absolute: the copy lives in the cache)."""
    from robomimic_xfer.viz.robot import VIEWER
    from robomimic_xfer.viz.urdf_view import viewer_urdf

    morphology = load_morphology(ANYMAL_KINOVA)
    path, _ = viewer_urdf(morphology.urdf_for(VIEWER))
    joints = {joint.get("name"): joint.get("type") for joint in ET.parse(path).getroot().findall("joint")}
    assert {joints[name] for name in morphology.spec.config.locked_joints.joints} == {"fixed"}

    solo8 = example_robot_data_urdf("solo8")
    text = solo8.path.read_text()
    mesh = next(m.get("filename") for m in ET.fromstring(text).iter("mesh") if m.get("filename").startswith("package://"))
    relative = os.path.relpath(solo8.resolve(mesh), tmp_path)
    (tmp_path / "solo.urdf").write_text(text.replace(f'"{mesh}"', f'"{relative}"', 1))
    source = UrdfSource(tmp_path / "solo.urdf", solo8.package_dirs)
    assert viewer_urdf(source) == (tmp_path / "solo.urdf", True)
    path, draws_visuals = viewer_urdf(replace(source, locked=(("FL_KFE", 0.5),)))
    root = ET.parse(path).getroot()
    assert draws_visuals and path != source.path and root.find("joint[@name='FL_KFE']").get("type") == "fixed"
    assert str(solo8.resolve(mesh)) in {m.get("filename") for m in root.iter("mesh")}


def test_pybullet_loads_the_locked_robot():
    import pybullet

    from robomimic_xfer.evaluate.pybullet_engine import BulletRobot

    sim = load_sim_model(ANYMAL_KINOVA)
    with BulletRobot(sim) as robot:
        kinds = [pybullet.getJointInfo(robot.robot, index, physicsClientId=robot.client)[2]
                 for index in range(pybullet.getNumJoints(robot.robot, physicsClientId=robot.client))]
        assert sum(kind != pybullet.JOINT_FIXED for kind in kinds) == 12
        assert END_EFFECTOR in robot.link_of
