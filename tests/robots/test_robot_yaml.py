"""Robot YAML: schema errors name the file and key; a robot added by YAML alone works; non-quadrupeds are refused."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from robomimic_xfer.cli import app
from robomimic_xfer.errors import XferError
from robomimic_xfer.robots import load_morphology, load_sim_model
from robomimic_xfer.robots.config import ROBOTS_DIR
from robomimic_xfer.yaml_config import ConfigError

runner = CliRunner()
HYQ_STANDING = {  # example-robot-data's HyQ SRDF "standing" pose
    f"{leg}_{joint}_joint": angle
    for leg, hfe, kfe in (("lf", 0.75, -1.5), ("rf", 0.75, -1.5), ("lh", -0.75, 1.5), ("rh", -0.75, 1.5))
    for joint, angle in (("haa", -0.2), ("hfe", hfe), ("kfe", kfe))
}


def _write(folder: Path, name: str, content: dict) -> Path:
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(content))
    return path


def _solo8(edit) -> dict:
    content = yaml.safe_load((ROBOTS_DIR / "solo8.yaml").read_text())
    edit(content)
    return content


@pytest.fixture
def hyq_yaml(tmp_path) -> Path:
    content = {
        "name": "hyq",
        "description": "IIT HyQ, added from YAML only",
        "urdf": "hyq",
        "standing": {"joints": HYQ_STANDING},
        "pd": {"kp": 400.0, "kd": 10.0, "source": "test: stiff enough for an 87 kg robot"},
    }
    return _write(tmp_path, "hyq", content)


def test_hyq_added_by_yaml_only_works_through_show_and_check(hyq_yaml):
    hyq = load_morphology(hyq_yaml)
    assert hyq.dof == 12 and hyq.joint("HR_KFE").name == "rh_kfe_joint"
    shown = runner.invoke(app, ["robots", "show", str(hyq_yaml)])
    assert shown.exit_code == 0 and "lh_haa_joint -> lh_hfe_joint -> lh_kfe_joint" in shown.output
    checked = runner.invoke(app, ["robots", "check", str(hyq_yaml)])
    assert checked.exit_code == 0, checked.output
    assert "stands" in checked.output and "dropped collision mesh" in checked.output  # HyQ's .dae collision meshes


def test_a_urdf_path_relative_to_the_yaml_works(tmp_path):
    from robomimic_xfer.robots.urdf import example_robot_data_urdf

    folder = tmp_path / "robots"
    folder.mkdir()
    relative = os.path.relpath(example_robot_data_urdf("solo8").path, folder)
    solo = load_morphology(_write(folder, "mysolo", _solo8(lambda c: c.update(name="mysolo", urdf=relative))))
    assert solo.dof == 8 and solo.urdf.path.name == "solo.urdf"


def test_a_biped_is_refused_clearly(tmp_path):
    content = {
        "name": "bolt",
        "urdf": "bolt",
        "standing": {"joints": {}},
        "pd": {"kp": 3.0, "kd": 0.3, "source": "test"},
    }
    with pytest.raises(ConfigError, match=r"bolt.yaml: urdf: bolt.urdf is not a quadruped: expected 4 leg chains .* found 2"):
        load_morphology(_write(tmp_path, "bolt", content))


def test_an_arm_is_refused_clearly(tmp_path):
    content = {"name": "ur5", "urdf": "ur5", "standing": {"joints": {}}, "pd": {"kp": 1.0, "kd": 0.1, "source": "test"}}
    with pytest.raises(ConfigError, match=r"ur5.yaml: urdf: .*is not a quadruped: expected 4 leg chains .* found 1"):
        load_morphology(_write(tmp_path, "ur5", content))


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda c: c.update(colour="blue"), r"colour: unknown key"),
        (lambda c: c["pd"].pop("source"), r"pd.source: Field required"),
        (lambda c: c["standing"]["joints"].update(FL_HAA=0.0), r"standing.joints.FL_HAA: no actuated joint 'FL_HAA' in the URDF"),
        (lambda c: c["standing"]["joints"].pop("HR_KFE"), r"standing.joints: missing angles for HR_KFE"),
        (lambda c: c.update(feet={"FL": "FL_FOOT", "FR": "FR_FOOT", "HL": "HL_FOOT", "HR": "NOSE"}), r"feet.HR: no frame 'NOSE' in the URDF"),
        (lambda c: c.update(feet={"FL": "FL_FOOT"}), r"feet: .*expected one foot frame for each leg"),
        (lambda c: c["joint_limits"]["joints"].update(FL_ELBOW=[0, 1]), r"joint_limits.joints.FL_ELBOW: no actuated joint"),
        (lambda c: c["joint_limits"]["joints"].update(FL_HFE=[1, 0]), r"joint_limits.joints: .*lower limit 1.0 is not below"),
        (lambda c: c.update(base_link="torso"), r"base_link: no link 'torso' in the URDF"),
        (lambda c: c.update(urdf="no_such_robot"), r"urdf: 'no_such_robot' is neither a path ending in .urdf nor"),
        (lambda c: c.update(urdf="missing.urdf"), r"urdf: no URDF file at"),
        (lambda c: c.update(overrides={"canonical_joints": {"FL_HFE": "FL_WING"}}), r"overrides.canonical_joints: .*FL_WING"),
        (lambda c: c["pd"].update(kp=float("inf")), r"pd.kp: Input should be a finite number"),
    ],
)
def test_bad_robot_yaml_errors_name_file_and_key(tmp_path, edit, message):
    path = _write(tmp_path, "broken", _solo8(edit))
    with pytest.raises(ConfigError, match=rf"broken.yaml: {message}"):
        load_morphology(path)


def test_unknown_robot_name_lists_the_shipped_ones():
    with pytest.raises(XferError, match="shipped robots: a1, anymal, anymal_c, go1, go2, solo12, solo8"):
        load_sim_model("spot")


@pytest.mark.parametrize(("prefix", "message"), [
    ('<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY lol "lol">]>\n', r"urdf: .*evil.urdf: <!DOCTYPE declarations are not allowed"),
    ("<robot name='broken'", r"urdf: .*evil.urdf: not valid XML"),
])
def test_a_urdf_with_entity_declarations_or_broken_xml_is_refused(tmp_path, prefix, message):
    from robomimic_xfer.robots.urdf import example_robot_data_urdf

    original = example_robot_data_urdf("solo8").path.read_text()
    body = original.split("?>", 1)[1] if original.startswith("<?xml") else original
    (tmp_path / "evil.urdf").write_text(prefix + ("" if "broken" in prefix else body))
    with pytest.raises(ConfigError, match=message):
        load_morphology(_write(tmp_path, "evil", _solo8(lambda c: c.update(name="evil", urdf=str(tmp_path / "evil.urdf")))))


def test_a_copied_urdf_finds_its_package_meshes_and_a_missing_mesh_is_named(tmp_path):
    from robomimic_xfer.robots.urdf import example_robot_data_urdf

    content = yaml.safe_load((ROBOTS_DIR / "solo12.yaml").read_text()) | {"name": "my_solo12", "urdf": "solo12.urdf"}
    urdf = example_robot_data_urdf("solo12").path.read_text()
    assert "package://example-robot-data/" in urdf
    (tmp_path / "solo12.urdf").write_text(urdf)  # a plain copy: its meshes are in example-robot-data's share folder
    checked = runner.invoke(app, ["robots", "check", str(_write(tmp_path, "my_solo12", content))])
    assert checked.exit_code == 0, checked.output
    mesh = "package://example-robot-data/robots/solo_description/meshes/stl/solo12/solo12_hip_fe_fl.stl"
    (tmp_path / "broken.urdf").write_text(urdf.replace(mesh, mesh.replace("hip_fe_fl", "wing")))
    broken = _write(tmp_path, "broken_solo12", content | {"name": "broken_solo12", "urdf": "broken.urdf"})
    with pytest.raises(ConfigError, match=r"urdf: .*broken.urdf: collision mesh '.*solo12_wing.stl' of link .* not found "
                                          r"\(package:// folders searched: .*share"):
        load_sim_model(broken)
