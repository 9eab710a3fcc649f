"""The morphology descriptor: a robot as a fixed-length vector, what a policy for several robots observes of the
robot it drives (``observation.layout: canonical``, ``sim/joint_layout.py``).

Every feature comes from the ``Morphology`` (Pinocchio's reading of the URDF or MJCF, the robot YAML's stance and
PD gains), never from the robot's name, so a robot added by YAML gets its descriptor as the shipped ones do. Each is
scaled by a fixed constant to about [-1, 1] for the robots in example-robot-data (lengths by 0.5 m, angles by pi,
masses, torques and gains by decades); per-joint features are in the 12 canonical slots, 0 where the robot has no
joint, per-leg ones in leg order FL, FR, HL, HR. ``FEATURES`` lists them, and docs/train.md's table is checked
against it.
"""

from __future__ import annotations

import math

import numpy as np

from ..canonical import CANONICAL_JOINTS, LEGS
from .morphology import Morphology

LENGTH_SCALE_M = 0.5
MASS_UNIT_KG = 10.0
TORQUE_UNIT_NM = 10.0
KP_UNIT = 100.0  # N m / rad
KD_UNIT = 1.0  # N m s / rad

FEATURES = (  # (name, size, what it holds)
    ("joint_present", 12, "1 where the robot has the canonical joint (FL_HAA ... HR_KFE), else 0"),
    ("joint_lower", 12, "each joint's lower limit / pi"),
    ("joint_upper", 12, "each joint's upper limit / pi"),
    ("joint_standing", 12, "each joint's standing angle / pi"),
    ("torque_limit", 12, "log10(each joint's torque limit / 10 N m)"),
    ("hip_position", 12, "each leg's first joint in the base frame at the neutral pose, x, y, z / 0.5 m"),
    ("segments", 12, "each leg's hip offset (HAA to HFE axis), thigh and shank / 0.5 m"),
    ("knee_direction", 4, "each leg's knee: +1 ahead of the hip-foot line when standing, -1 behind"),
    ("mass", 1, "log10(total mass / 10 kg)"),
    ("standing_height", 1, "standing base height / 0.5 m"),
    ("pd_gains", 2, "log10(kp / 100 N m/rad), log10(kd / 1 N m s/rad)"),
)
DESCRIPTOR_SIZE = sum(size for _, size, _ in FEATURES)


def morphology_descriptor(morphology: Morphology) -> np.ndarray:
    """(``DESCRIPTOR_SIZE``,): ``morphology``'s features in ``FEATURES`` order."""
    slots = [CANONICAL_JOINTS.index(joint.canonical) for joint in morphology.joints]

    def per_joint(values) -> np.ndarray:
        out = np.zeros(len(CANONICAL_JOINTS))
        out[slots] = values
        return out

    joints, legs = morphology.joints, [morphology.legs[leg] for leg in LEGS]
    pd = morphology.spec.config.pd
    features = {
        "joint_present": per_joint(1.0),
        "joint_lower": per_joint([joint.lower / math.pi for joint in joints]),
        "joint_upper": per_joint([joint.upper / math.pi for joint in joints]),
        "joint_standing": per_joint([joint.standing / math.pi for joint in joints]),
        "torque_limit": per_joint([math.log10(joint.torque_limit / TORQUE_UNIT_NM) for joint in joints]),
        "hip_position": np.array([leg.hip_position for leg in legs]).ravel() / LENGTH_SCALE_M,
        "segments": np.array([(leg.hip_offset, leg.thigh, leg.shank) for leg in legs]).ravel() / LENGTH_SCALE_M,
        "knee_direction": np.array([leg.knee_direction for leg in legs], dtype=float),
        "mass": np.array([math.log10(morphology.total_mass / MASS_UNIT_KG)]),
        "standing_height": np.array([morphology.standing_base_height / LENGTH_SCALE_M]),
        "pd_gains": np.array([math.log10(pd.kp / KP_UNIT), math.log10(pd.kd / KD_UNIT)]),
    }
    return np.concatenate([features[name] for name, _, _ in FEATURES])
