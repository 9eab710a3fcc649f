"""Morphology descriptors derived from a URDF or an MJCF with Pinocchio: legs, joint roles, segment lengths, feet,
stance.

Legs get canonical names from the hip's position in the base frame (front/hind from x, left/right from y); a
joint's role comes from its rotation axis in the world frame at the neutral pose (about x: ``HAA``; about y: the
first is ``HFE``, the second ``KFE``), never from its local frame or its name. Joints are always matched by name.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..canonical import CANONICAL_JOINTS
from ..errors import XferError
from .config import RobotSpec, load_robot_spec
from .model_file import ModelFile, locate_model_file
from .urdf import UrdfSource
from .urdf_lock import LockError

AXIS_TOLERANCE = 0.9  # |cos| between a joint axis and x or y for it to count as that axis
MIN_SEGMENT = 1e-3  # m: a thigh or shank shorter than this is a leg of zero length


@dataclass(frozen=True)
class JointInfo:
    """One actuated joint: its names, role, world axis at the neutral pose, limits and standing angle."""

    name: str
    canonical: str
    axis_world: tuple[float, float, float]
    axis_sign: int  # +1 if the axis points along +x (HAA) or +y (HFE, KFE) in the world frame, else -1
    lower: float
    upper: float
    torque_limit: float
    standing: float

    @property
    def leg(self) -> str:
        return self.canonical.split("_")[0]

    @property
    def role(self) -> str:
        return self.canonical.split("_")[1]


@dataclass(frozen=True)
class LegInfo:
    """One leg: its joints from base to foot, foot frame, segment lengths (m) and knee direction at the stance."""

    leg: str
    joints: tuple[str, ...]
    foot_frame: str
    hip_position: tuple[float, float, float]  # first joint, base frame, neutral pose
    hip_offset: float  # HAA axis to HFE axis (0 without HAA)
    thigh: float  # HFE to KFE
    shank: float  # KFE to the foot frame
    knee_direction: int  # +1: the knee sits ahead (+x) of the hip-foot line when standing; -1: behind


@dataclass(frozen=True)
class Morphology:
    """What retargeting and simulation need to know about a robot, derived from its URDF or MJCF and its YAML."""

    robot: str
    spec: RobotSpec = field(repr=False, compare=False)
    model_file: ModelFile = field(repr=False)  # the URDF or MJCF (``model_file``)
    base_link: str
    joints: tuple[JointInfo, ...]  # canonical order
    legs: dict[str, LegInfo]
    total_mass: float
    foot_radius: float
    standing_base_height: float
    pinocchio_joint_order: tuple[str, ...]

    @property
    def dof(self) -> int:
        return len(self.joints)

    @property
    def joint_names(self) -> list[str]:
        return [joint.name for joint in self.joints]

    @property
    def canonical_joints(self) -> list[str]:
        return [joint.canonical for joint in self.joints]

    def joint(self, name: str) -> JointInfo:
        """A joint by the robot's name or by canonical name."""
        for joint in self.joints:
            if name in (joint.name, joint.canonical):
                return joint
        raise KeyError(f"robot {self.robot} has no joint {name!r}; joints: {', '.join(self.joint_names)}")

    def has(self, canonical: str) -> bool:
        return canonical in self.canonical_joints

    def urdf_for(self, user: str) -> UrdfSource:
        """The robot's URDF, for ``user`` (the Rerun viewer, the PyBullet engine); an XferError naming the robot and
        ``user`` when the robot is described by an MJCF."""
        return self.model_file.urdf_source(self.robot, user)


@lru_cache(maxsize=32)
def _cached(path: Path, stamp: tuple[int, ...]) -> Morphology:
    return derive_morphology(load_robot_spec(path))


def robot_stamp(spec: RobotSpec) -> tuple[int, ...]:
    """What tells versions of a robot apart in memory: the modification times of its YAML and of the URDF or MJCF
    it names (an edited model file is read again, not served from the cache)."""
    return tuple(path.stat().st_mtime_ns for path in (spec.path, locate_model_file(spec).path))


def load_morphology(name_or_path: str | Path) -> Morphology:
    """The morphology of a shipped robot (by name) or of a robot YAML (by path), cached per version of its files."""
    spec = load_robot_spec(name_or_path)
    return _cached(spec.path, robot_stamp(spec))


def build_pinocchio_model(model_file: ModelFile, spec: RobotSpec):
    """The URDF or MJCF as a Pinocchio model with a free-flyer base (no meshes loaded); errors name ``spec``'s YAML."""
    try:
        return model_file.pinocchio_model()
    except XferError as exc:
        raise spec.error(model_file.key, str(exc)) from exc


def derive_morphology(spec: RobotSpec) -> Morphology:
    """Derive the morphology of ``spec``'s robot; errors name the YAML file and key."""
    import pinocchio as pin

    source = locate_model_file(spec)
    replaced_limits = frozenset(spec.config.joint_limits.joints if spec.config.joint_limits else ())
    try:
        source.check(replaced_limits)
    except LockError as exc:
        raise spec.error(f"locked_joints.joints.{exc.joint}", str(exc)) from exc
    except XferError as exc:
        raise spec.error(source.key, str(exc)) from exc
    model = build_pinocchio_model(source, spec)
    actuated = _actuated_joints(model, spec, source)
    chains = _leg_chains(model, actuated, spec, source)
    neutral = model.createData()
    pin.computeJointJacobians(model, neutral, pin.neutral(model))
    pin.updateFramePlacements(model, neutral)
    canonical, axes = _classify(model, neutral, chains, spec)
    names = [model.names[j] for j in actuated]
    by_name = {model.names[j]: j for j in actuated}
    standing = _standing_angles(spec, names)
    q_stand = pin.neutral(model)
    for name, angle in standing.items():
        q_stand[model.idx_qs[by_name[name]]] = angle
    stand = model.createData()
    pin.framesForwardKinematics(model, stand, q_stand)
    feet = _foot_frames(model, chains, canonical, spec)
    legs = {}
    for chain in chains:
        leg = canonical[model.names[chain[0]]].split("_")[0]
        legs[leg] = _leg_info(model, neutral, stand, chain, canonical, feet[leg], leg)
    _refuse_zero_length_segments(legs, spec, source)
    lower, upper = _joint_limits(model, spec, by_name)
    torque = _torque_limits(model, spec, by_name)
    joints = []
    for name in sorted(names, key=lambda n: CANONICAL_JOINTS.index(canonical[n])):
        axis = axes[name]
        dominant = axis[0] if canonical[name].endswith("HAA") else axis[1]
        joints.append(
            JointInfo(
                name=name,
                canonical=canonical[name],
                axis_world=tuple(float(a) for a in axis),
                axis_sign=1 if dominant > 0 else -1,
                lower=lower[name],
                upper=upper[name],
                torque_limit=torque[name],
                standing=standing[name],
            )
        )
    base_link = _base_link(model, spec)
    foot_radius = _foot_radius(source, feet, spec)
    base_frame = stand.oMf[model.getFrameId(base_link)]
    lowest = min((base_frame.inverse() * stand.oMf[model.getFrameId(frame)]).translation[2] for frame in feet.values())
    base_height = spec.config.standing.base_height or float(foot_radius - lowest)
    return Morphology(
        robot=spec.name,
        spec=spec,
        model_file=source,
        base_link=base_link,
        joints=tuple(joints),
        legs=legs,
        total_mass=float(sum(inertia.mass for inertia in model.inertias)),
        foot_radius=foot_radius,
        standing_base_height=base_height,
        pinocchio_joint_order=tuple(names),
    )


def _actuated_joints(model, spec: RobotSpec, source: ModelFile) -> list[int]:
    joints = list(range(2, model.njoints))  # 0 is the universe, 1 the free-flyer base
    odd = [model.names[j] for j in joints if model.joints[j].nv != 1]
    if odd:
        raise spec.error(source.key, f"{source.path.name}: joints {odd} are not 1-DoF revolute joints, expected a legged robot")
    return joints


def joint_chains(model, joints: list[int]) -> list[list[int]]:
    """The chains of ``joints`` (a Pinocchio model's joint ids) from the free-flyer base (joint 1) to each leaf, base
    first."""
    parents = {j: model.parents[j] for j in joints}
    chains = []
    for leaf in (j for j in joints if j not in parents.values()):
        chain = [leaf]
        while parents.get(chain[-1], 1) != 1:
            chain.append(parents[chain[-1]])
        chains.append(chain[::-1])
    return chains


def quadruped_shaped(model, joints: list[int]) -> bool:
    """The shape the morphology takes for a quadruped: ``joints`` all one-DoF, in four chains of 2 or 3 from the base."""
    chains = joint_chains(model, joints)
    return all(model.joints[j].nv == 1 for j in joints) and len(chains) == 4 and all(len(c) in (2, 3) for c in chains)


def _leg_chains(model, actuated: list[int], spec: RobotSpec, source: ModelFile) -> list[list[int]]:
    chains = joint_chains(model, actuated)
    if not quadruped_shaped(model, actuated):
        found = "; ".join(" -> ".join(model.names[j] for j in c) for c in chains) or "no joints"
        raise spec.error(
            source.key,
            f"{source.path.name} is not a quadruped: expected 4 leg chains of 2 or 3 joints from the base, "
            f"found {len(chains)} ({found})",
        )
    return chains


def _classify(model, data, chains, spec: RobotSpec) -> tuple[dict[str, str], dict[str, np.ndarray]]:
    import pinocchio as pin

    canonical, axes = {}, {}
    overrides = spec.config.overrides.canonical_joints
    for chain in chains:
        hip = data.oMi[chain[0]].translation
        leg = ("F" if hip[0] > 0 else "H") + ("L" if hip[1] > 0 else "R")
        flexions = 0
        for j in chain:
            jacobian = pin.getJointJacobian(model, data, j, pin.ReferenceFrame.LOCAL)
            local_axis = jacobian[3:, model.idx_vs[j]]
            axis = data.oMi[j].rotation @ local_axis
            axes[model.names[j]] = axis
            if abs(axis[0]) > AXIS_TOLERANCE:
                role = "HAA"
            elif abs(axis[1]) > AXIS_TOLERANCE:
                role = ("HFE", "KFE")[min(flexions, 1)]
                flexions += 1
            else:
                role = None
            name = model.names[j]
            if name in overrides:
                canonical[name] = overrides[name]
            elif role is None:
                raise spec.error(
                    "overrides.canonical_joints",
                    f"joint {name} rotates about {np.round(axis, 3).tolist()} in the world frame, neither x nor y: "
                    "give its canonical name here",
                )
            else:
                canonical[name] = f"{leg}_{role}"
    for name in overrides:
        if name not in canonical:
            raise spec.error(f"overrides.canonical_joints.{name}", f"no actuated joint {name!r} in the {spec.model_kind}")
    values = list(canonical.values())
    duplicated = sorted({v for v in values if values.count(v) > 1})
    if duplicated:
        raise spec.error("overrides.canonical_joints", f"derived canonical joints {duplicated} twice; name the joints here")
    for chain in chains:
        if not {"HFE", "KFE"} <= {canonical[model.names[j]].split("_")[1] for j in chain}:
            derived = ", ".join(f"{model.names[j]} {canonical[model.names[j]]}" for j in chain)
            raise spec.error("overrides.canonical_joints", f"a leg needs a hip (HFE) and a knee (KFE) joint about y, derived "
                                                           f"{derived}: give the canonical names here")
    return canonical, axes


def _standing_angles(spec: RobotSpec, names: list[str]) -> dict[str, float]:
    given = spec.config.standing.joints
    unknown = sorted(set(given) - set(names))
    if unknown:
        raise spec.error(f"standing.joints.{unknown[0]}", f"no actuated joint {unknown[0]!r} in the {spec.model_kind} (joints: {', '.join(names)})")
    missing = [name for name in names if name not in given]
    if missing:
        raise spec.error("standing.joints", f"missing angles for {', '.join(missing)}; expected every actuated joint")
    return dict(given)


def _foot_frames(model, chains, canonical, spec: RobotSpec) -> dict[str, str]:
    import pinocchio as pin

    feet_config = spec.config.feet
    if feet_config is not None:
        for leg, frame in feet_config.items():
            if not model.existFrame(frame):
                raise spec.error(f"feet.{leg}", f"no frame {frame!r} in the {spec.model_kind}")
        return dict(feet_config)
    feet = {}
    for chain in chains:
        leaf = chain[-1]
        leg = canonical[model.names[chain[0]]].split("_")[0]
        candidates = [
            (np.linalg.norm(frame.placement.translation), frame.type == pin.FrameType.BODY, frame.name)
            for frame in model.frames
            if frame.parentJoint == leaf
        ]
        feet[leg] = max(candidates)[2]
    return feet


def _leg_info(model, neutral, stand, chain, canonical, foot: str, leg: str) -> LegInfo:
    """Segment lengths at the neutral pose; knee direction at the standing pose."""
    roles = {canonical[model.names[j]].split("_")[1]: j for j in chain}
    at_neutral = {role: neutral.oMi[j].translation for role, j in roles.items()}
    foot_id = model.getFrameId(foot)
    hip, knee, toe = (stand.oMi[roles["HFE"]].translation, stand.oMi[roles["KFE"]].translation, stand.oMf[foot_id].translation)
    along = np.dot(knee - hip, toe - hip) / max(np.dot(toe - hip, toe - hip), 1e-12)
    knee_ahead = knee[0] - (hip + along * (toe - hip))[0]
    return LegInfo(
        leg=leg,
        joints=tuple(model.names[j] for j in chain),
        foot_frame=foot,
        hip_position=tuple(float(v) for v in neutral.oMi[chain[0]].translation),
        hip_offset=float(np.linalg.norm(at_neutral["HFE"] - at_neutral["HAA"])) if "HAA" in at_neutral else 0.0,
        thigh=float(np.linalg.norm(at_neutral["KFE"] - at_neutral["HFE"])),
        shank=float(np.linalg.norm(neutral.oMf[foot_id].translation - at_neutral["KFE"])),
        knee_direction=1 if knee_ahead > 0 else -1,
    )


def _refuse_zero_length_segments(legs: dict[str, LegInfo], spec: RobotSpec, source: ModelFile) -> None:
    """A thigh (HFE to KFE) or a shank (KFE to the foot frame) shorter than ``MIN_SEGMENT``: a leg of zero length."""
    for info in legs.values():
        for segment, length in (("thigh", info.thigh), ("shank", info.shank)):
            if length < MIN_SEGMENT:
                key = f"feet.{info.leg}" if segment == "shank" and spec.config.feet else source.key
                chain = " -> ".join((*info.joints, info.foot_frame))
                raise spec.error(key, f"{source.path}: leg {info.leg} ({chain}) has a {segment} of {length * 1000:.2f} mm at "
                                      f"the neutral pose: expected at least {MIN_SEGMENT * 1000:g} mm")


def _joint_limits(model, spec: RobotSpec, by_name: dict[str, int]) -> tuple[dict[str, float], dict[str, float]]:
    lower = {name: float(model.lowerPositionLimit[model.idx_qs[j]]) for name, j in by_name.items()}
    upper = {name: float(model.upperPositionLimit[model.idx_qs[j]]) for name, j in by_name.items()}
    if spec.config.joint_limits:
        for name, (low, high) in spec.config.joint_limits.joints.items():
            if name not in by_name:
                raise spec.error(f"joint_limits.joints.{name}", f"no actuated joint {name!r} in the {spec.model_kind}")
            lower[name], upper[name] = low, high
    return lower, upper


def _torque_limits(model, spec: RobotSpec, by_name: dict[str, int]) -> dict[str, float]:
    limits = {name: float(model.effortLimit[model.idx_vs[j]]) for name, j in by_name.items()}
    config = spec.config.torque_limits
    if config:
        if config.default is not None:
            limits = dict.fromkeys(limits, config.default)
        for name, value in config.joints.items():
            if name not in by_name:
                raise spec.error(f"torque_limits.joints.{name}", f"no actuated joint {name!r} in the {spec.model_kind}")
            limits[name] = value
    bad = [name for name, value in limits.items() if not 0 < value < np.inf]
    if bad:
        raise spec.error("torque_limits", f"the {spec.model_kind} gives no positive effort limit for {', '.join(bad)}; set one here")
    return limits


def _base_link(model, spec: RobotSpec) -> str:
    import pinocchio as pin

    bodies = [frame.name for frame in model.frames if frame.type == pin.FrameType.BODY]
    name = spec.config.base_link or bodies[0]
    if name not in bodies:
        raise spec.error("base_link", f"no link {name!r} in the {spec.model_kind} (links include: {', '.join(bodies[:8])}, ...)")
    return name


def _foot_radius(source: ModelFile, feet: dict[str, str], spec: RobotSpec) -> float:
    """The foot sphere's radius from the collision geometry of the foot links or bodies (0 when not a sphere)."""
    if spec.config.overrides.foot_radius is not None:
        return spec.config.overrides.foot_radius
    return source.foot_radius(feet)
