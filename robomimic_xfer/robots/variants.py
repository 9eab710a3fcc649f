"""Morphology variants of a robot: copies of its URDF with the legs' segments longer or shorter and every link
heavier or lighter, and of its YAML with the PD gains scaled, written as robots of their own (a URDF and a robot
YAML in the cache). They go through the path every robot does (Pinocchio's morphology and descriptor, the MuJoCo
model built by MjSpec), so nothing about a variant is guessed. The task key ``morphology_randomization``
(``sim/morphology_randomization.py``) trains one policy over a robot and such variants of it.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import yaml

from ..errors import XferError
from ..paths import cache_dir
from .config import load_robot_spec
from .model_file import locate_model_file
from .morphology import Morphology, load_morphology

VARIATIONS = {  # factor -> what it scales
    "segment_length": "each leg's thigh and shank: the joint offsets along them, and their links' geometry (uniformly) and inertia",
    "mass": "every link's mass and inertia",
    "pd_gains": "the robot YAML's kp and kd",
}
FORMAT = 1  # in every variant's cache key: raise it when ``scaled_urdf`` changes what it writes


@dataclass(frozen=True)
class Variant:
    name: str
    factors: dict[str, float]  # VARIATIONS name -> its factor
    robot_yaml: Path


def written_variant(robot: str | Path, name: str, factors: dict[str, float]) -> Variant:
    """The variant ``name`` of ``robot`` (a name or robot YAML of a URDF robot) with ``factors`` (``VARIATIONS``
    name -> factor; one left out stays 1): written once to the cache (``cache_dir()/variants``), found there again for
    the same robot files, factors and name."""
    morphology = load_morphology(robot)
    spec = morphology.spec
    if spec.model_key != "urdf":
        raise XferError(f"robot {morphology.robot} ({spec.path}): morphology variants are made from a URDF, and this robot has an MJCF")
    source = locate_model_file(spec).source
    content = yaml.safe_load(spec.path.read_text())
    digest = hashlib.sha256(json.dumps([FORMAT, source.path.read_text(), content, name, factors], sort_keys=True).encode()).hexdigest()[:16]
    folder = cache_dir() / "variants" / f"{name}-{digest}"
    robot_yaml = folder / f"{name}.yaml"
    if not robot_yaml.is_file():
        pd_gain = factors.get("pd_gains", 1.0)
        standing = content["standing"]
        if standing.get("base_height") is not None:  # a height the YAML gives, for legs of the robot's own length
            standing = standing | {"base_height": standing["base_height"] * factors.get("segment_length", 1.0)}
        content |= {"name": name, "urdf": f"{name}.urdf", "package_dirs": [str(path) for path in source.package_dirs], "standing": standing,
                    "description": f"{morphology.robot} scaled: " + ", ".join(f"{key} x{value:.3f}" for key, value in factors.items()),
                    "pd": content["pd"] | {"kp": content["pd"]["kp"] * pd_gain, "kd": content["pd"]["kd"] * pd_gain}}
        urdf = scaled_urdf(source.path.read_text(), source.path.parent, morphology, factors.get("segment_length", 1.0), factors.get("mass", 1.0))
        _write_folder(folder, {f"{name}.urdf": urdf, f"{name}.yaml": yaml.safe_dump(content, sort_keys=False)})
    load_robot_spec(robot_yaml)  # a variant that does not validate is an error here, naming its file
    return Variant(name, factors, robot_yaml)


def _write_folder(folder: Path, files: dict[str, str]) -> None:
    """``files`` into ``folder`` at once: written to a temporary folder beside it, then renamed."""
    folder.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(dir=folder.parent, prefix=f".{folder.name}-"))
    try:
        for file_name, text in files.items():
            (staging / file_name).write_text(text)
        os.replace(staging, folder)
    except OSError:
        shutil.rmtree(staging, ignore_errors=True)
        if not folder.is_dir():  # another process wrote the same variant first: theirs is as good
            raise


def scaled_urdf(text: str, folder: Path, morphology: Morphology, length: float, mass: float) -> str:
    """The URDF ``text`` (read from ``folder``) with every leg's thigh and shank ``length`` times as long (the joint
    offsets from the hip-flexion joint to the knee and from the knee to the foot, the geometry and inertial frames of
    the links between, uniformly, and their inertia by length squared) and every link's mass and inertia ``mass``
    times; relative mesh paths made absolute, so the copy reads the same meshes from anywhere."""
    root = ET.fromstring(text)
    joints = {joint.get("name"): joint for joint in root.findall("joint")}
    links = {link.get("name"): link for link in root.findall("link")}
    parent_joint = {joint.find("child").get("link"): joint for joint in joints.values()}
    for leg in morphology.legs.values():
        hip_flexion, knee = joints[leg.joints[-2]], joints[leg.joints[-1]]
        foot = leg.foot_frame if leg.foot_frame in links else joints[leg.foot_frame].find("child").get("link")
        if parent_joint[foot] is knee:
            raise XferError(f"robot {morphology.robot}: the foot frame {leg.foot_frame} is the shank link itself; a variant "
                            "scales the shank up to a foot link below it")
        for top, start in ((hip_flexion.find("child").get("link"), knee), (knee.find("child").get("link"), parent_joint[foot])):
            joint = start
            while True:  # up the chain from the segment's last joint to its first link
                _scale_origin(joint, length)
                link = joint.find("parent").get("link")
                _scale_link(links[link], length)
                if link == top:
                    break
                joint = parent_joint[link]
    for link in links.values():
        _scale_mass(link, mass)
    for mesh in root.iter("mesh"):
        filename = mesh.get("filename", "")
        if "://" not in filename and not Path(filename).is_absolute():
            mesh.set("filename", str((folder / filename).resolve()))
    return ET.tostring(root, encoding="unicode")


def _scale_origin(element: ET.Element, factor: float) -> None:
    origin = element.find("origin")
    if origin is not None and origin.get("xyz"):
        origin.set("xyz", _times(origin.get("xyz"), factor))


def _scale_link(link: ET.Element, factor: float) -> None:
    """The link's visual and collision geometry and frames ``factor`` times as large, its inertia by factor squared."""
    for part in (*link.findall("visual"), *link.findall("collision")):
        _scale_origin(part, factor)
        for shape in part.find("geometry") if part.find("geometry") is not None else ():
            for key in ("size", "radius", "length", "scale"):
                if key in shape.attrib or (key == "scale" and shape.tag == "mesh"):
                    shape.set(key, _times(shape.get(key, "1 1 1"), factor))
    inertial = link.find("inertial")
    if inertial is not None:
        _scale_origin(inertial, factor)
        _scale_inertia(inertial, factor**2)


def _scale_mass(link: ET.Element, factor: float) -> None:
    inertial = link.find("inertial")
    if inertial is None:
        return
    mass = inertial.find("mass")
    if mass is not None:
        mass.set("value", _times(mass.get("value"), factor))
    _scale_inertia(inertial, factor)


def _scale_inertia(inertial: ET.Element, factor: float) -> None:
    inertia = inertial.find("inertia")
    if inertia is not None:
        for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
            if key in inertia.attrib:
                inertia.set(key, _times(inertia.get(key), factor))


def _times(values: str, factor: float) -> str:
    return " ".join(repr(float(value) * factor) for value in values.split())
