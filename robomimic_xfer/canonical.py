"""Canonical names shared by every robot and every stored motion.

Legs are ``FL, FR, HL, HR`` (front/hind, left/right); joint roles are ``HAA`` (hip abduction/adduction),
``HFE`` (hip flexion/extension) and ``KFE`` (knee flexion/extension). A canonical joint is ``<leg>_<role>``,
e.g. ``HL_KFE``. Store columns are built from these names; a robot's own joint names live in the metadata.
"""

from __future__ import annotations

import re

ROBOT_NAME_PATTERN = r"^[a-z0-9_]+$"  # a robot's name: a store folder name too, so no separators or dots
ROBOT_NAME_RULE = "lower-case letters, digits and _"  # ROBOT_NAME_PATTERN in words, for messages
MOTION_ID_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9_.-]*$"  # a motion id: a file name in the store
MOTION_ID_RULE = "a letter or digit, then letters, digits, _, . and -"  # MOTION_ID_PATTERN in words
LEGS = ("FL", "FR", "HL", "HR")
MIRRORED_LEGS = {"FL": "FR", "FR": "FL", "HL": "HR", "HR": "HL"}  # each leg's counterpart, left and right exchanged
ROLES = ("HAA", "HFE", "KFE")
CANONICAL_JOINTS = tuple(f"{leg}_{role}" for leg in LEGS for role in ROLES)
STAGES = ("raw", "processed", "retargeted")

XYZ = ("x", "y", "z")
QUAT_WXYZ = ("w", "x", "y", "z")

# Per-frame vector fields: name -> column suffixes. Joint fields get one column per canonical joint.
VECTOR_FIELDS = {
    "base_pos": XYZ,  # m, world frame
    "base_quat": QUAT_WXYZ,  # unit quaternion (w, x, y, z), base to world
    "base_lin_vel": XYZ,  # m/s, base frame
    "base_ang_vel": XYZ,  # rad/s, base frame
}
JOINT_FIELDS = ("joint_pos", "joint_vel")  # rad, rad/s
FIELDS = tuple(VECTOR_FIELDS) + JOINT_FIELDS + ("contact",)


def field_columns(field: str, joints: tuple[str, ...] | list[str] = CANONICAL_JOINTS) -> list[str]:
    """Store column names of ``field``: ``base_lin_vel`` -> ``base_lin_vel_x..z``; joints -> ``joint_pos_FL_HAA``..."""
    if field in VECTOR_FIELDS:
        return [f"{field}_{axis}" for axis in VECTOR_FIELDS[field]]
    if field in JOINT_FIELDS:
        return [f"{field}_{joint}" for joint in joints]
    if field == "contact":
        return [f"contact_{leg}" for leg in LEGS]
    raise KeyError(f"unknown motion field {field!r}; expected one of {', '.join(FIELDS)}")


def check_robot_name(name: str) -> str:
    """Return ``name`` if it is a robot name, else raise ValueError saying what a robot name is made of."""
    if not re.fullmatch(ROBOT_NAME_PATTERN, name):
        raise ValueError(f"{name!r} is not a robot name: expected {ROBOT_NAME_RULE} only")
    return name


def check_canonical_joint(name: str) -> str:
    """Return ``name`` if it is a canonical joint name, else raise ValueError naming the valid ones."""
    if name not in CANONICAL_JOINTS:
        raise ValueError(f"{name!r} is not a canonical joint; expected <leg>_<role> with leg in {LEGS} and role in {ROLES}")
    return name
