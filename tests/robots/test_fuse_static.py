"""Links fixed to their parents are fused into them in the simulation model: fewer bodies, the same robot."""

import mujoco
import numpy as np
import pytest

from robomimic_xfer.canonical import LEGS
from robomimic_xfer.robots.fuse_static import fuse_static
from robomimic_xfer.robots.mjcf import build_spec, load_sim_model


def _centroidal_inertia(model) -> tuple[float, np.ndarray]:
    """Total mass and the inertia about the centre of mass (world axes) of ``model`` at its reference pose."""
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    mass = model.body_mass[1:].sum()
    com = (model.body_mass[1:, None] * data.xipos[1:]).sum(axis=0) / mass
    inertia = np.zeros((3, 3))
    for body in range(1, model.nbody):
        rotation = data.ximat[body].reshape(3, 3)
        offset = data.xipos[body] - com
        inertia += rotation @ np.diag(model.body_inertia[body]) @ rotation.T
        inertia += model.body_mass[body] * (offset @ offset * np.eye(3) - np.outer(offset, offset))
    return mass, inertia


@pytest.mark.parametrize("robot", ["anymal_c", "go1"])
def test_static_links_are_fused_and_the_robot_is_the_same(robot):
    sim = load_sim_model(robot)
    spec, _ = build_spec(sim.morphology)
    unfused = spec.compile()
    assert sim.model.nbody < unfused.nbody and len(sim.fused_links) == unfused.nbody - sim.model.nbody
    assert sim.model.nq == unfused.nq and sim.model.nv == unfused.nv and sim.model.nu == unfused.nu
    for body in range(1, unfused.nbody):  # every link of the URDF is a body of the model, or part of one
        link = mujoco.mj_id2name(unfused, mujoco.mjtObj.mjOBJ_BODY, body)
        assert sim.body_of_link(link) >= 0, link
    for leg in LEGS:  # the feet stay bodies of their own
        assert mujoco.mj_id2name(sim.model, mujoco.mjtObj.mjOBJ_BODY, sim.foot_bodies[leg]) == sim.morphology.legs[leg].foot_frame
    assert sim.body_of_link("no such link") == -1
    (mass, inertia), (unfused_mass, unfused_inertia) = _centroidal_inertia(sim.model), _centroidal_inertia(unfused)
    assert mass == pytest.approx(unfused_mass, rel=1e-6)
    np.testing.assert_allclose(inertia, unfused_inertia, atol=2e-5)  # kg m^2: the inertias summed, as written to 6 digits


def test_fused_model_steps_like_the_unfused_one():
    sim = load_sim_model("anymal_c")
    spec, _ = build_spec(sim.morphology)
    trajectories = []
    for model in (spec.compile(), sim.model):
        data = mujoco.MjData(model)
        sim.standing_state(data, height_margin=0.002)
        hold = data.ctrl.copy()
        positions = []
        for step in range(500):  # a PD wobble on the floor: contacts, every joint moving
            if step % 20 == 0:
                data.ctrl[:] = hold + 0.2 * np.sin(0.05 * step + np.arange(model.nu))
            mujoco.mj_step(model, data)
            positions.append(data.qpos.copy())
        trajectories.append(np.array(positions))
    assert np.abs(trajectories[0] - trajectories[1]).max() < 1e-5


def test_fuse_static_keeps_the_bodies_asked_for_and_names_where_the_others_went():
    sim = load_sim_model("anymal_c")
    spec, _ = build_spec(sim.morphology)
    foot = sim.morphology.legs["FL"].foot_frame
    parent = spec.body(foot).parent.name  # a jointless link between the shank and the foot
    fused, into = fuse_static(spec, spec.compile(), [foot])
    model = fused.compile()
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, foot) >= 0
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, parent) < 0 and parent in into
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, into[parent]) >= 0
    assert model.nsensor == 0  # the sensors that kept the feet are gone
    others = [sim.morphology.legs[leg].foot_frame for leg in LEGS[1:]]
    assert all(other in into for other in others)  # not asked to keep them: fused into their shanks


def test_robots_check_lists_each_fused_link_under_its_body():
    from rich.console import Console

    from robomimic_xfer.robots.report import collision_table

    sim = load_sim_model("anymal_c")
    console = Console(width=400, record=True)
    console.print(collision_table(sim))
    assert "LF_SHANK (with LF_shank_fixed fixed to it)" in console.export_text()  # under the body it went into
