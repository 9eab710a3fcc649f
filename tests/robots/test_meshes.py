"""Collision meshes MuJoCo cannot read are converted (COLLADA with trimesh), never dropped silently; a moving link left
without collision geometry is warned about, by name."""

from __future__ import annotations

import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from robomimic_xfer.cli import app
from robomimic_xfer.robots import load_sim_model
from robomimic_xfer.robots.config import ROBOTS_DIR
from robomimic_xfer.robots.urdf import example_robot_data_urdf

runner = CliRunner()
TRUNK = (0.3762, 0.0935, 0.114)  # go1's trunk collision box (m)


def _box_dae(path: Path, extents, offset) -> Path:
    """A COLLADA box, written by trimesh (its own exporter, so the test does not use the reader under test)."""
    import trimesh

    box = trimesh.creation.box(extents=extents)
    box.apply_translation(offset)
    path.write_bytes(trimesh.exchange.dae.export_collada(box))
    return path


def _go1_variant(folder: Path, edit) -> Path:
    """A go1 robot YAML in ``folder`` whose URDF is go1's, edited by ``edit(root)``."""
    root = ET.parse(example_robot_data_urdf("go1").path).getroot()
    edit(root, folder)
    ET.ElementTree(root).write(folder / "go1_variant.urdf")
    config = yaml.safe_load((ROBOTS_DIR / "go1.yaml").read_text())
    config.update(name="go1_variant", urdf="go1_variant.urdf")
    path = folder / "go1_variant.yaml"
    path.write_text(yaml.safe_dump(config))
    return path


def _link(root: ET.Element, name: str) -> ET.Element:
    return next(link for link in root.iter("link") if link.get("name") == name)


def _trunk_as_dae(root: ET.Element, folder: Path) -> None:
    trunk = _link(root, "trunk")
    collision = trunk.find("collision")
    origin = [float(v) for v in collision.find("origin").get("xyz").split()] if collision.find("origin") is not None else [0, 0, 0]
    _box_dae(folder / "trunk.dae", TRUNK, origin)
    geometry = collision.find("geometry")
    geometry.remove(geometry.find("box"))
    ET.SubElement(geometry, "mesh", filename="trunk.dae")
    if collision.find("origin") is not None:
        collision.remove(collision.find("origin"))


def test_a_collada_collision_mesh_is_converted_and_collides(tmp_path):
    sim = load_sim_model(_go1_variant(tmp_path, _trunk_as_dae))
    model = sim.model
    trunk = sim.body_of_link("trunk")  # the body it is part of: Go1 fixes its trunk to its base
    meshes = [g for g in range(model.ngeom) if model.geom_bodyid[g] == trunk and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH]
    assert len(meshes) == 1 and any("trunk.dae of link trunk: DAE mesh converted to STL (12 triangles)" in n for n in sim.notes)
    vertices = model.mesh_vert[model.mesh_vertadr[model.geom_dataid[meshes[0]]]:][: model.mesh_vertnum[model.geom_dataid[meshes[0]]]]
    # MuJoCo moves a mesh into its principal axes: the box's size survives the conversion
    np.testing.assert_allclose(np.sort(np.ptp(vertices, axis=0)), np.sort(TRUNK), atol=1e-6)
    # the converted trunk is a collision shape: lying on the floor, it is a non-foot contact
    data = mujoco.MjData(model)
    sim.standing_state(data)
    data.qpos[2] = TRUNK[2] / 2 - 0.005
    mujoco.mj_forward(model, data)
    _, nonfoot = sim.ground_contacts(data)
    assert nonfoot > 0


def test_the_conversion_reads_the_vertices_as_pinocchio_does(tmp_path):
    """Pinocchio's mesh loader (coal) is the reference: the STL holds the vertices it reads, unit tag and all."""
    import coal
    import trimesh

    from robomimic_xfer.robots.meshes import converted_mesh

    written = _box_dae(tmp_path / "box.dae", (0.4, 0.1, 0.05), (0.1, 0.0, 0.0))
    in_millimetres = tmp_path / "box_mm.dae"
    in_millimetres.write_text(written.read_text().replace("<up_axis>", '<unit name="millimeter" meter="0.001"/><up_axis>'))
    for path in (written, in_millimetres):
        stl, note = converted_mesh(path)
        ours = trimesh.load(str(stl), process=False).vertices
        reference = np.array(coal.MeshLoader().load(str(path), np.ones(3)).vertices())
        distinct = [np.unique(np.round(vertices, 6), axis=0) for vertices in (ours, reference)]  # STL repeats corners
        np.testing.assert_allclose(*distinct, atol=1e-6)
    assert "not applied" in note and "0.001" in note  # the unit the file states is named, not silently ignored


def test_a_converted_mesh_is_cached(tmp_path):
    from robomimic_xfer.robots.meshes import converted_mesh

    path = _box_dae(tmp_path / "box.dae", (0.1, 0.1, 0.1), (0, 0, 0))
    first, _ = converted_mesh(path)
    stamp = first.stat().st_mtime_ns
    again, _ = converted_mesh(path)
    assert again == first and again.stat().st_mtime_ns == stamp
    path.write_bytes(path.read_bytes().replace(b"0.05", b"0.06"))  # another mesh: another file
    assert converted_mesh(path)[0] != first


def test_a_broken_collada_mesh_is_an_error_naming_the_file_and_link(tmp_path):
    def broken(root, folder):
        _trunk_as_dae(root, folder)
        (folder / "trunk.dae").write_text("<COLLADA>not a mesh")

    with pytest.raises(Exception, match=r"go1_variant.urdf: collision mesh 'trunk.dae' of link 'trunk': .*trunk.dae: cannot read this .dae mesh"):
        load_sim_model(_go1_variant(tmp_path, broken))


def test_a_mesh_no_tool_reads_is_dropped_with_a_note_and_its_link_warned_about(tmp_path):
    def unreadable(root, folder):
        calf = _link(root, "FL_calf")
        for collision in calf.findall("collision"):
            calf.remove(collision)
        collision = ET.SubElement(calf, "collision")
        ET.SubElement(ET.SubElement(collision, "geometry"), "mesh", filename="calf.iges")
        (folder / "calf.iges").write_text("IGES")

    sim = load_sim_model(_go1_variant(tmp_path, unreadable))
    assert any(n.startswith("dropped collision mesh calf.iges of link FL_calf") for n in sim.notes)
    assert any(n.startswith("warning: link FL_calf") and "no collision geometry" in n for n in sim.notes)


def test_robots_check_names_a_link_without_collision_geometry(tmp_path):
    def bare_hip(root, folder):  # the part FR_hip_joint moves: the hip and the thigh's rotor fixed to it
        for name in ("FR_hip", "FR_thigh_rotor"):
            link = _link(root, name)
            for collision in link.findall("collision"):
                link.remove(collision)

    checked = runner.invoke(app, ["robots", "check", str(_go1_variant(tmp_path, bare_hip))], terminal_width=250)
    assert checked.exit_code == 0, checked.output  # it still stands: a warning, not a failure
    assert "link FR_hip (with FR_thigh_rotor fixed to it)" in checked.output and "has no collision geometry" in checked.output
    assert "warning" in checked.output
    shipped = runner.invoke(app, ["robots", "check", "go1"], terminal_width=250)
    assert "warning" not in shipped.output and "collision geometry of go1, per link" in shipped.output


def test_hyq_keeps_every_collada_mesh():
    sim = load_sim_model("hyq")
    converted = [n for n in sim.notes if "DAE mesh converted to STL" in n]
    assert len(converted) == 9 and not any(n.startswith("dropped") for n in sim.notes)
    model = sim.model
    for link in ("trunk", "lf_upperleg", "rh_hipassembly"):
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, link)
        assert any(model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH for g in range(model.ngeom) if model.geom_bodyid[g] == body)
