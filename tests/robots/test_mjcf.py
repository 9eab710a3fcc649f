"""MuJoCo models of every shipped robot: masses, joint mapping by name, the PD law, contacts, standing, caching."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from robomimic_xfer.robots import load_morphology, load_sim_model
from robomimic_xfer.paths import cache_dir
from robomimic_xfer.robots.mjcf import build_sim_model
from robomimic_xfer.robots.stand import stand
from tests.robots.test_morphology import SHIPPED


@pytest.mark.parametrize("robot", SHIPPED)
def test_mass_agrees_with_pinocchio_within_one_percent(robot):
    sim = load_sim_model(robot)
    assert sim.model.body_subtreemass[1] == pytest.approx(sim.morphology.total_mass, rel=0.01)
    assert sim.model.opt.timestep == 0.001 and sim.model.nu == sim.morphology.dof


@pytest.mark.parametrize("robot", SHIPPED)
def test_stands_five_seconds_under_pd_on_its_feet(robot):
    report = stand(load_sim_model(robot), seconds=5.0)
    assert not report.fell
    assert report.nonfoot_contact_fraction == 0.0
    assert report.height_error < 0.10, report


def test_joints_map_by_name_not_by_order():
    sim = load_sim_model("go1")  # MuJoCo keeps the URDF order FR, FL, RR, RL; canonical order is FL, FR, HL, HR
    names = [mujoco.mj_id2name(sim.model, mujoco.mjtObj.mjOBJ_JOINT, int(np.flatnonzero(sim.model.jnt_qposadr == a)[0])) for a in sim.qpos_index]
    assert names == sim.morphology.joint_names
    assert names[0] == "FL_hip_joint" and sim.morphology.pinocchio_joint_order[0] == "FL_hip_joint"
    assert mujoco.mj_id2name(sim.model, mujoco.mjtObj.mjOBJ_JOINT, 1) == "FR_hip_joint"


def test_actuators_implement_the_pd_law_with_torque_limits():
    sim = load_sim_model("solo8")
    data = mujoco.MjData(sim.model)
    sim.standing_state(data)
    rng = np.random.default_rng(0)
    q = data.qpos[sim.qpos_index] + rng.normal(0, 0.05, 8)
    qdot = rng.normal(0, 0.5, 8)
    data.qpos[sim.qpos_index], data.qvel[sim.dof_index] = q, qdot
    q_target, qdot_target = q + rng.normal(0, 0.3, 8), rng.normal(0, 1.0, 8)
    data.ctrl[:] = sim.pd_ctrl(q_target, qdot_target)
    mujoco.mj_forward(sim.model, data)
    expected = np.clip(3.0 * (q_target - q) + 0.3 * (qdot_target - qdot), -2.7, 2.7)
    np.testing.assert_allclose(data.actuator_force[sim.actuator_index], expected, atol=1e-9)


def test_solo8_knees_on_the_floor_are_not_foot_contacts():
    """Solo's lower-leg mesh includes the foot: a contact at its knee end must still count as a knee contact."""
    sim = load_sim_model("solo8")
    assert all(sim.sole_geoms[leg] for leg in sim.sole_geoms)  # the lower-leg meshes reach the sole
    data = mujoco.MjData(sim.model)
    sim.standing_state(data)
    # kneel: thighs straight down, shanks folded up, so the knees are the lowest points; lower the base onto them
    for index, joint in enumerate(sim.morphology.joints):
        folded = 2.8 if joint.leg.startswith("H") else -2.8
        data.qpos[sim.qpos_index[index]] = folded if joint.role == "KFE" else 0.0
    data.qpos[2] = 1.0
    mujoco.mj_kinematics(sim.model, data)
    knees = [mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_JOINT, j.name) for j in sim.morphology.joints if j.role == "KFE"]
    data.qpos[2] -= min(data.xanchor[k][2] for k in knees) - 0.005
    mujoco.mj_forward(sim.model, data)
    feet, nonfoot = sim.ground_contacts(data)
    assert nonfoot >= 4 and not feet.any()


def test_a_robot_on_its_belly_has_non_foot_contacts():
    sim = load_sim_model("solo8")
    data = mujoco.MjData(sim.model)
    sim.standing_state(data)
    data.qpos[2] = 0.02  # base almost on the floor: body and knees touch it
    mujoco.mj_forward(sim.model, data)
    feet, nonfoot = sim.ground_contacts(data)
    assert nonfoot > 0
    data.qpos[2] = sim.morphology.standing_base_height
    mujoco.mj_forward(sim.model, data)
    feet, nonfoot = sim.ground_contacts(data)
    assert nonfoot == 0


def test_built_models_are_cached_on_disk_and_reload_identically():
    morphology = load_morphology("anymal_c")
    first = build_sim_model(morphology)
    cached = sorted((cache_dir() / "models").glob("anymal_c-*.xml"))
    assert len(cached) == 1
    again = build_sim_model(morphology)  # from the cached XML this time
    assert (again.model.nbody, again.model.ngeom, again.model.nu) == (first.model.nbody, first.model.ngeom, first.model.nu)
    assert again.foot_geoms == first.foot_geoms and again.sole_geoms == first.sole_geoms and again.notes == first.notes
    np.testing.assert_allclose(again.model.body_mass, first.model.body_mass)


@pytest.mark.parametrize("robot", SHIPPED)
def test_no_self_collision_in_the_standing_pose(robot):
    """Collision shapes that overlap in the standing pose are the model's, not the robot's: their pairs are excluded."""
    sim = load_sim_model(robot)
    data = mujoco.MjData(sim.model)
    sim.standing_state(data, height_margin=0.05)
    assert data.ncon == 0
    assert sim.model.nexclude == sum("self-collision of" in note for note in sim.notes)


def test_anymals_base_and_thighs_overlap_and_are_excluded_but_solo8_keeps_every_pair():
    anymal = load_sim_model("anymal")
    excluded = {note.split(" excluded")[0] for note in anymal.notes if "self-collision" in note}
    assert excluded == {f"self-collision of {leg}_THIGH and base" for leg in ("LF", "LH", "RF", "RH")}
    assert any("70.7 mm" in note for note in anymal.notes)
    assert load_sim_model("solo8").model.nexclude == 0
