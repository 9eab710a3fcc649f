"""Morphology descriptors of every shipped robot, derived from the URDF alone, against known values."""

from __future__ import annotations

import pytest

from robomimic_xfer.canonical import CANONICAL_JOINTS, LEGS
from robomimic_xfer.robots import list_robots, load_morphology

SHIPPED = ("a1", "anymal", "anymal_c", "b1", "go1", "go2", "hyq", "laikago", "solo12", "solo8")


def test_the_shipped_robots_are_the_expected_ones():
    assert tuple(list_robots()) == SHIPPED


@pytest.mark.parametrize("robot", SHIPPED)
def test_every_robot_has_four_canonical_legs_and_consistent_joints(robot):
    morphology = load_morphology(robot)
    assert sorted(morphology.legs) == sorted(LEGS)
    assert morphology.canonical_joints == [j for j in CANONICAL_JOINTS if j in morphology.canonical_joints]
    assert sorted(morphology.pinocchio_joint_order) == sorted(morphology.joint_names)
    for joint in morphology.joints:
        assert joint.lower < joint.standing < joint.upper and joint.torque_limit > 0
        dominant = joint.axis_world[0] if joint.role == "HAA" else joint.axis_world[1]
        assert abs(dominant) > 0.9
    for leg in morphology.legs.values():
        assert [morphology.joint(name).leg for name in leg.joints] == [leg.leg] * len(leg.joints)
        assert leg.thigh > 0.1 and leg.shank > 0.1
    assert 0.15 < morphology.standing_base_height < 0.7


def test_solo8_has_eight_joints_and_no_hip_abduction():
    solo8 = load_morphology("solo8")
    assert solo8.dof == 8 and not any(joint.role == "HAA" for joint in solo8.joints)
    for leg in solo8.legs.values():
        assert leg.thigh == pytest.approx(0.16, abs=0.01) and leg.shank == pytest.approx(0.16, abs=0.01)
    # Solo's hind knees bend the other way from its front knees (and from Go1's).
    assert [solo8.legs[leg].knee_direction for leg in LEGS] == [-1, -1, 1, 1]
    assert (solo8.joint("FL_HFE").lower, solo8.joint("FL_HFE").upper) == (-3.1416, 3.1416)  # YAML, not the +-10 placeholders
    assert solo8.joint("HR_KFE").torque_limit == 2.7


def test_go1_matches_its_data_sheet():
    go1 = load_morphology("go1")
    assert go1.dof == 12 and go1.total_mass == pytest.approx(13.1, abs=0.1)
    for leg in go1.legs.values():
        assert leg.thigh == pytest.approx(0.213, abs=0.002) and leg.shank == pytest.approx(0.213, abs=0.002)
        assert leg.knee_direction == -1
    assert go1.joint("HL_KFE").name == "RL_calf_joint" and go1.joint("FR_HAA").name == "FR_hip_joint"
    assert go1.standing_base_height == pytest.approx(0.30, abs=0.01)


def test_anymal_c_legs_map_by_hip_position_and_world_axes():
    anymal_c = load_morphology("anymal_c")
    assert {leg: info.joints[0] for leg, info in anymal_c.legs.items()} == {
        "FL": "LF_HAA", "HL": "LH_HAA", "FR": "RF_HAA", "HR": "RH_HAA",
    }
    assert [anymal_c.joint(c).name for c in ("FL_KFE", "HL_KFE", "FR_KFE", "HR_KFE")] == ["LF_KFE", "LH_KFE", "RF_KFE", "RH_KFE"]
    assert anymal_c.total_mass == pytest.approx(52.1, abs=0.1)


def test_an_edited_urdf_is_read_again_not_served_from_memory(tmp_path):
    """The in-memory caches of morphologies and simulation models know the URDF's version, not only the YAML's."""
    import os
    import xml.etree.ElementTree as ET

    import yaml

    from robomimic_xfer.robots import load_sim_model
    from robomimic_xfer.robots.config import ROBOTS_DIR
    from robomimic_xfer.robots.urdf import example_robot_data_urdf

    source = example_robot_data_urdf("solo8").path
    urdf = tmp_path / "solo8_copy.urdf"
    urdf.write_text(source.read_text())  # its package:// meshes resolve from anywhere
    config = yaml.safe_load((ROBOTS_DIR / "solo8.yaml").read_text())
    config.update(name="solo8_copy", urdf=urdf.name)
    robot = tmp_path / "solo8_copy.yaml"
    robot.write_text(yaml.safe_dump(config))
    mass = load_morphology(robot).total_mass
    before = load_sim_model(robot)
    root = ET.parse(urdf).getroot()
    inertial = next(link.find("inertial/mass") for link in root.iter("link") if link.find("inertial/mass") is not None)
    inertial.set("value", repr(float(inertial.get("value")) + 1.0))
    ET.ElementTree(root).write(urdf)
    stat = urdf.stat()
    os.utime(urdf, ns=(stat.st_atime_ns, stat.st_mtime_ns + 10**9))  # a later version, whatever the clock's resolution
    assert load_morphology(robot).total_mass == pytest.approx(mass + 1.0)
    assert float(load_sim_model(robot).model.body_subtreemass[1]) == pytest.approx(float(before.model.body_subtreemass[1]) + 1.0)
