"""MuJoCo models built from a robot's URDF or MJCF and its YAML through ``mujoco.MjSpec``, cached on disk.

A URDF is patched before MuJoCo reads it (``urdf_patch``): visuals dropped (MuJoCo cannot read the .dae meshes most
URDFs use for them), ``package://`` collision meshes resolved, collision meshes in formats MuJoCo cannot read
converted or dropped (and reported), inertias that are not positive definite made so, and links without inertial
data left massless (so the total mass matches Pinocchio). An MJCF is read as it is, less its own actuators, free
joint, world geoms, keyframes and sensors (``mjcf_file``). Then a free base, a floor, a 1 kHz ``implicitfast``
timestep and one PD actuator per joint are added, and every jointless body but the feet is fused into its parent
(``fuse_static``). Each actuator is

    u = kp (q_target - q) + kd (qdot_target - qdot), clipped to the torque limit,

as a MuJoCo ``general`` actuator with gain kp and bias (0, -kp, -kd); its control input is
``q_target + (kd / kp) qdot_target`` (see ``SimModel.pd_ctrl``).
"""

from __future__ import annotations

import copy
import hashlib
import json
from dataclasses import dataclass, field, replace
from functools import cached_property, lru_cache
from pathlib import Path

import numpy as np

from .. import __version__
from ..canonical import LEGS
from ..atomic import write_text_atomic
from ..errors import XferError
from ..paths import cache_dir
from .collision_parts import parts_without_collision
from .fuse_static import fuse_static
from .config import load_robot_spec
from .morphology import Morphology, load_morphology, robot_stamp
from .mujoco_log import route_mujoco_warnings

MODEL_PHYSICS_HZ = 1000.0  # every model's own physics rate: the one evaluation plays at, whatever training used
TIMESTEP = 1.0 / MODEL_PHYSICS_HZ
FOOT_SHANK_FRACTION = 0.25  # a lower-leg contact this fraction of the shank from the foot frame is a foot contact


@dataclass
class SimModel:
    """A compiled MuJoCo model of a robot, with joint, actuator and geom indices in canonical joint order."""

    model: object  # mujoco.MjModel
    morphology: Morphology
    qpos_index: np.ndarray  # qpos address of each joint, canonical order
    dof_index: np.ndarray  # qvel address of each joint, canonical order
    actuator_index: np.ndarray  # actuator id of each joint, canonical order
    foot_geoms: dict[str, list[int]]  # leg -> the foot link's geoms: their floor contacts are that foot's
    sole_geoms: dict[str, list[int]]  # leg -> the lower leg's other geoms: foot contacts only near the foot
    foot_bodies: dict[str, int]  # leg -> MuJoCo body of the foot frame
    floor_geom: int
    notes: list[str] = field(default_factory=list)  # what was patched to build the model
    fused_links: dict[str, str] = field(default_factory=dict)  # link fixed to its parent -> the body it was fused into
    gain_scale: float = 1.0  # kp and kd are the robot YAML's times this (see ``with_gain_scale``)

    def foot_contact_distance(self, leg: str) -> float:
        """A contact on a sole geom within this distance (m) of the foot frame is a foot contact: the lowest
        quarter of the shank, at least two foot radii. A knee is a shank length away."""
        return max(FOOT_SHANK_FRACTION * self.morphology.legs[leg].shank, 2 * self.morphology.foot_radius)

    @property
    def kp(self) -> float:
        return self.gain_scale * self.morphology.spec.config.pd.kp

    @property
    def kd(self) -> float:
        return self.gain_scale * self.morphology.spec.config.pd.kd

    def with_gain_scale(self, scale: float) -> "SimModel":
        """A copy whose PD gains (kp and kd, so also the actuators) are ``scale`` times the robot YAML's."""
        model = copy.deepcopy(self.model)
        model.actuator_gainprm[self.actuator_index, 0] *= scale / self.gain_scale
        model.actuator_biasprm[self.actuator_index, 1:3] *= scale / self.gain_scale
        return replace(self, model=model, gain_scale=scale)

    def with_physics_hz(self, hz: float) -> "SimModel":
        """This model stepped ``hz`` times a second (itself when it already is): a copy with that timestep."""
        if abs(1.0 / hz - self.model.opt.timestep) < 1e-12:
            return self
        model = copy.deepcopy(self.model)
        model.opt.timestep = 1.0 / hz
        return replace(self, model=model)

    def pd_ctrl(self, q_target: np.ndarray, qdot_target: np.ndarray | None = None) -> np.ndarray:
        """Actuator controls (MuJoCo order) that make the PD track ``q_target``, ``qdot_target`` (canonical order)."""
        q_target = np.asarray(q_target, dtype=np.float64)
        target = q_target if qdot_target is None else q_target + (self.kd / self.kp) * np.asarray(qdot_target)
        ctrl = np.zeros(self.model.nu)
        ctrl[self.actuator_index] = target
        return ctrl

    def standing_state(self, data, height_margin: float = 0.0, pose: np.ndarray | None = None) -> None:
        """Put ``data`` at rest on the floor in ``pose`` (joint angles, canonical order; default the standing pose):
        base upright, lowest foot ``height_margin`` above the floor, PD aimed at the setpoint that holds that pose
        against gravity (see ``statics``)."""
        import mujoco

        from .statics import holding_setpoint

        joints = np.array([joint.standing for joint in self.morphology.joints] if pose is None else pose, dtype=np.float64)
        mujoco.mj_resetData(self.model, data)
        data.qpos[:3] = (0.0, 0.0, 1.0)
        data.qpos[3:7] = (1.0, 0.0, 0.0, 0.0)
        data.qpos[self.qpos_index] = joints
        mujoco.mj_kinematics(self.model, data)
        lowest = min(data.xpos[body][2] for body in self.foot_bodies.values()) - self.morphology.foot_radius
        if pose is None:
            data.qpos[2] = self.morphology.standing_base_height + height_margin
        else:
            data.qpos[2] = 1.0 - lowest + height_margin
        data.ctrl[:] = self.pd_ctrl(holding_setpoint(self.morphology, joints))
        mujoco.mj_forward(self.model, data)

    def ground_contacts(self, data) -> tuple[np.ndarray, int]:
        """Which feet touch the floor (bool per leg, canonical order) and how many non-foot floor contacts there are,
        in one ``MjData`` (``classify_contacts`` holds the rule)."""
        feet, others = self.ground_contacts_of([self.contacts_of(data)], data.xpos[self._foot_body_ids][None])
        return feet[0], int(others[0])

    def contacts_of(self, data) -> tuple[np.ndarray, np.ndarray]:
        """The raw contacts of ``data``: geom pairs (n, 2) and points (n, 3), copied."""
        return data.contact.geom[: data.ncon].copy(), data.contact.pos[: data.ncon].copy()

    def ground_contacts_of(self, contacts: list[tuple[np.ndarray, np.ndarray]], feet_xpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``ground_contacts`` of many copies at once: ``contacts`` per copy (``contacts_of``) and each copy's foot
        frames (copies, 4, 3); returns feet down (copies, 4) bool and non-foot floor contacts (copies,)."""
        counts = [len(geoms) for geoms, _ in contacts]
        owner = np.repeat(np.arange(len(contacts)), counts)
        geoms = np.concatenate([g for g, _ in contacts]) if sum(counts) else np.empty((0, 2), dtype=np.int64)
        points = np.concatenate([p for _, p in contacts]) if sum(counts) else np.empty((0, 3))
        return self.ground_contacts_flat(owner, geoms, points, feet_xpos)

    def ground_contacts_flat(self, owner: np.ndarray, geoms: np.ndarray, points: np.ndarray, feet_xpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``ground_contacts_of`` with every copy's contacts in one list: ``owner`` (n,) the copy of each contact,
        ``geoms`` (n, 2), ``points`` (n, 3), ``feet_xpos`` (copies, 4, 3)."""
        copies = len(feet_xpos)
        floor, role = self.classify_contacts(geoms, points, feet_xpos[owner])
        foot = floor & (role >= 0)
        feet = np.zeros((copies, len(LEGS)), dtype=bool)
        feet[owner[foot], role[foot]] = True
        return feet, np.bincount(owner[floor & ~foot], minlength=copies)

    def classify_contacts(self, geoms: np.ndarray, points: np.ndarray, feet_xpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The one rule for what a floor contact is: (n,) bool, the contact is with the floor, and (n,) its leg
        index, -1 for a non-foot contact. ``feet_xpos`` (n, 4, 3): the foot frames of each contact's copy.

        A contact on a foot geom is a foot contact; on a sole geom (the lower leg's other geoms: Go1's calf box,
        Solo's lower-leg mesh that includes the foot) it is one only within ``foot_contact_distance`` of the foot
        frame, so a knee on the floor still counts as a knee.
        """
        floor = (geoms == self.floor_geom).any(axis=1)
        other = np.where(geoms[:, 0] == self.floor_geom, geoms[:, 1], geoms[:, 0])
        role = np.where(floor, self._geom_role[other], -1)  # leg index of a foot geom, 4 + leg of a sole geom, -1 otherwise
        sole = floor & (role >= len(LEGS))
        if sole.any():
            legs = role[sole] - len(LEGS)
            distance = np.linalg.norm(points[sole] - feet_xpos[np.flatnonzero(sole), legs], axis=1)
            role[sole] = np.where(distance <= self._foot_distances[legs], legs, -1)
        return floor, role

    def floor_contacts(self, data) -> tuple[np.ndarray, np.ndarray]:
        """Every floor contact of ``data``: its point (n, 3) in the world and its leg index (n,), -1 for a non-foot one."""
        geoms, points = self.contacts_of(data)
        floor, role = self.classify_contacts(geoms, points, np.broadcast_to(data.xpos[self._foot_body_ids], (len(geoms), len(LEGS), 3)))
        return points[floor], role[floor]

    @cached_property
    def _geom_role(self) -> np.ndarray:
        role = np.full(self.model.ngeom, -1, dtype=np.int64)
        for index, leg in enumerate(LEGS):
            role[self.sole_geoms[leg]] = len(LEGS) + index
            role[self.foot_geoms[leg]] = index
        return role

    def body_of_link(self, link: str) -> int:
        """The MuJoCo body a URDF link (or MJCF body) is part of: its own, or the one it was fused into
        (``fuse_static``); -1 for a name the robot does not have."""
        import mujoco

        return mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, self.fused_links.get(link, link))

    @cached_property
    def _foot_body_ids(self) -> np.ndarray:
        return np.array([self.foot_bodies[leg] for leg in LEGS])

    @cached_property
    def _foot_distances(self) -> np.ndarray:
        return np.array([self.foot_contact_distance(leg) for leg in LEGS])


def build_spec(morphology: Morphology):
    """The robot as a ``mujoco.MjSpec``: its URDF or MJCF, free base, floor, PD actuators, limits."""
    import mujoco

    spec_file, model_file = morphology.spec, morphology.model_file
    try:
        spec, notes = model_file.mujoco_spec()
    except XferError as exc:
        raise spec_file.error(model_file.key, str(exc)) from exc
    spec.modelname = morphology.robot
    spec.option.timestep = TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.worldbody.first_body().add_freejoint(name="base_free")
    spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.05])
    pd = spec_file.config.pd
    for joint in morphology.joints:
        mj_joint = spec.joint(joint.name)
        mj_joint.range = [joint.lower, joint.upper]
        mj_joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        spec.add_actuator(
            name=joint.canonical,
            target=joint.name,
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            gaintype=mujoco.mjtGain.mjGAIN_FIXED,
            biastype=mujoco.mjtBias.mjBIAS_AFFINE,
            gainprm=[pd.kp] + [0.0] * 9,
            biasprm=[0.0, -pd.kp, -pd.kd] + [0.0] * 7,
            forcelimited=mujoco.mjtLimited.mjLIMITED_TRUE,
            forcerange=[-joint.torque_limit, joint.torque_limit],
        )
    notes += _exclude_standing_overlaps(spec, morphology)
    return spec, notes


def _exclude_standing_overlaps(spec, morphology: Morphology) -> list[str]:
    """Exclude self-collision between the body pairs whose collision shapes already touch in the standing pose
    (as MoveIt's "default" pairs): an overlap of the model, not a collision of the robot, which MuJoCo's filter
    (it skips a parent and its child only) would push apart on every step. A note per pair, with the overlap."""
    import mujoco

    model = spec.compile()
    data = mujoco.MjData(model)
    data.qpos[2], data.qpos[3] = 1.0, 1.0  # the base 1 m up, upright: no floor contact
    for joint in morphology.joints:
        data.qpos[model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint.name)]] = joint.standing
    mujoco.mj_kinematics(model, data)
    mujoco.mj_collision(model, data)
    overlaps: dict[tuple[str, str], float] = {}
    for geoms, distance in zip(data.contact.geom[: data.ncon], data.contact.dist[: data.ncon]):
        pair = tuple(sorted(mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, model.geom_bodyid[g]) for g in geoms))
        overlaps[pair] = max(overlaps.get(pair, 0.0), -float(distance))
    notes = []
    for (first, second), depth in sorted(overlaps.items()):
        spec.add_exclude(bodyname1=first, bodyname2=second)
        notes.append(f"self-collision of {first} and {second} excluded: their collision shapes overlap by {depth * 1000:.1f} mm "
                     "in the standing pose")
    return notes


CONVERSION_MODULES = tuple(Path(__file__).with_name(name) for name in  # what reads and patches a model file, beside this one
                           ("urdf.py", "meshes.py", "collision_parts.py", "urdf_patch.py", "urdf_lock.py", "mjcf_file.py",
                            "fuse_static.py"))


def _cache_key(morphology: Morphology) -> str:
    digest = hashlib.sha256()
    for path in (*morphology.model_file.cache_files(), morphology.spec.path, Path(__file__), *CONVERSION_MODULES):
        digest.update(path.read_bytes())
    digest.update(__version__.encode())
    return f"{morphology.robot}-{digest.hexdigest()[:16]}"


def _compiled(morphology: Morphology):
    """The MjModel, its notes and its fused links, from the disk cache when this URDF or MJCF, YAML and toolkit have
    built it before."""
    import mujoco

    folder = cache_dir() / "models"
    key = _cache_key(morphology)
    xml_path, info_path = folder / f"{key}.xml", folder / f"{key}.info.json"
    if xml_path.exists() and info_path.exists():
        info = json.loads(info_path.read_text())
        return mujoco.MjModel.from_xml_path(str(xml_path)), info["notes"], info["fused_links"]
    spec, notes = build_spec(morphology)
    unfused = spec.compile()
    notes += parts_without_collision(unfused)  # named by the links as written, before any is fused
    spec, fused_links = fuse_static(spec, unfused, [leg.foot_frame for leg in morphology.legs.values()])
    folder.mkdir(parents=True, exist_ok=True)
    write_text_atomic(json.dumps({"notes": notes, "fused_links": fused_links}), info_path)
    write_text_atomic(spec.to_xml(), xml_path)
    # always the model read back from the XML: the XML rounds numbers, and a fresh build must simulate exactly
    # like a cached one (bench cells in other processes read the cache)
    return mujoco.MjModel.from_xml_path(str(xml_path)), notes, fused_links


def build_sim_model(morphology: Morphology) -> SimModel:
    """Compile (or load from cache) the MuJoCo model and index its joints, actuators and foot geoms by name."""
    import mujoco

    model, notes, fused_links = _compiled(morphology)
    joint_ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j.name) for j in morphology.joints]
    actuators = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, j.canonical) for j in morphology.joints]
    feet = {leg: _foot_geoms(model, morphology, leg) for leg in LEGS}
    return SimModel(
        model=model,
        morphology=morphology,
        qpos_index=model.jnt_qposadr[joint_ids],
        dof_index=model.jnt_dofadr[joint_ids],
        actuator_index=np.array(actuators),
        foot_geoms={leg: core for leg, (core, _, _) in feet.items()},
        sole_geoms={leg: sole for leg, (_, sole, _) in feet.items()},
        foot_bodies={leg: body for leg, (_, _, body) in feet.items()},
        floor_geom=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor"),
        notes=list(notes),
        fused_links=fused_links,
    )


def _descends(model, body: int, ancestor: int) -> bool:
    while body > 0:
        if body == ancestor:
            return True
        body = model.body_parentid[body]
    return False


def _foot_geoms(model, morphology: Morphology, leg: str) -> tuple[list[int], list[int], int]:
    """The foot link's geoms; the other geoms below the leg's last joint (the lower leg: its floor contacts are
    foot contacts only near the foot); and the foot's body."""
    import mujoco

    info = morphology.legs[leg]
    foot = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, info.foot_frame)
    if foot < 0:
        if morphology.model_file.key == "urdf":
            raise morphology.spec.error(f"feet.{leg}", f"foot frame {info.foot_frame!r} is not a link, so MuJoCo has no body for it")
        raise morphology.spec.error(f"feet.{leg}", f"foot frame {info.foot_frame!r} is not a body, so MuJoCo has no body for it: "
                                                   "give the foot (its sphere geom) a body of its own in the MJCF")
    core = [g for g in range(model.ngeom) if _descends(model, model.geom_bodyid[g], foot)]
    if not core:
        raise morphology.spec.error(f"feet.{leg}", f"foot {info.foot_frame!r} has no collision geometry in MuJoCo")
    last_joint = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, info.joints[-1])
    lower_leg = model.jnt_bodyid[last_joint]
    sole = [g for g in range(model.ngeom) if g not in core and _descends(model, model.geom_bodyid[g], lower_leg)]
    return core, sole, foot


@lru_cache(maxsize=16)
def _cached_sim_model(path: Path, stamp: tuple[int, ...]) -> SimModel:
    return build_sim_model(load_morphology(path))


def load_sim_model(name_or_path: str | Path) -> SimModel:
    """The MuJoCo model of a shipped robot (by name) or a robot YAML (by path), cached in memory and on disk."""
    route_mujoco_warnings()
    spec = load_robot_spec(name_or_path)
    return _cached_sim_model(spec.path, robot_stamp(spec))
