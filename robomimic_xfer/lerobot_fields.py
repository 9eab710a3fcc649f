"""Canonical motion fields as LeRobot features, for everything the toolkit exports (motions and rollouts).

``observation.state`` holds the joint angles then the joint velocities (rad, rad/s, in the robot's joint order);
``observation.base_pos`` (m, world), ``observation.base_quat`` (w, x, y, z), ``observation.base_lin_vel`` (m/s,
base frame), ``observation.base_ang_vel`` (rad/s, base frame) and ``observation.contact`` (1 = foot on the floor,
legs FL FR HL HR) follow when present; ``action`` is the joint targets. Values stay float64, so a dataset ingested
again gives back the same numbers. Every export carries a dataset card that maps these features back to canonical
columns (``card_text``).
"""

from __future__ import annotations

import numpy as np
import yaml

from .canonical import LEGS, VECTOR_FIELDS
from .lerobot_layout import Episode, Feature

FIELD_ORDER = ("joint_pos", "joint_vel", "base_pos", "base_quat", "base_lin_vel", "base_ang_vel", "contact")
STATE = "observation.state"
ACTION = "action"


def _widths(fields: list[str], dof: int) -> dict[str, int]:
    return {field: dof if field.startswith("joint_") else len(LEGS) if field == "contact" else len(VECTOR_FIELDS[field]) for field in fields}


def ordered_fields(fields) -> list[str]:
    """``fields`` in export order; ``joint_pos`` is required."""
    present = [field for field in FIELD_ORDER if field in set(fields)]
    if "joint_pos" not in present:
        raise ValueError("joint_pos is required to export a motion")
    return present


def feature_name(field: str) -> str:
    return STATE if field.startswith("joint_") else f"observation.{field}"


def features_for(fields: list[str], joint_names: list[str]) -> dict[str, Feature]:
    """The LeRobot features of an export holding ``fields`` (in ``ordered_fields`` order) of these joints."""
    names: dict[str, list[str]] = {}
    for field in fields:
        if field.startswith("joint_"):
            suffix = "pos" if field == "joint_pos" else "vel"
            names.setdefault(STATE, []).extend(f"{joint}.{suffix}" for joint in joint_names)
        elif field == "contact":
            names[feature_name(field)] = [f"{leg}.contact" for leg in LEGS]
        else:
            names[feature_name(field)] = [f"{field}.{axis}" for axis in VECTOR_FIELDS[field]]
    features = {name: Feature("float64", len(labels), labels) for name, labels in names.items()}
    features[ACTION] = Feature("float64", len(joint_names), [f"{joint}.target" for joint in joint_names])
    return features


def episode(task: str, fields: dict[str, np.ndarray], action: np.ndarray) -> Episode:
    """One episode from (frames, width) arrays per canonical field (``ordered_fields`` order) and joint targets."""
    columns: dict[str, list[np.ndarray]] = {}
    for field, values in fields.items():
        columns.setdefault(feature_name(field), []).append(np.asarray(values, dtype=np.float64))
    stacked = {name: np.hstack(parts) for name, parts in columns.items()}
    return Episode(task=task, columns={**stacked, ACTION: np.asarray(action, dtype=np.float64)})


def card_text(*, name: str, title: str, robot: str, licence: str, attribution: str, fields: list[str],
              joint_names: list[str], canonical_joints: list[str]) -> str:
    """The dataset card (YAML, docs/datasets.md) that reads an export with these fields back into the store."""
    widths = _widths(fields, len(joint_names))
    frame, start = {}, 0
    for field in fields:
        frame[field] = [start, start + widths[field]]
        start += widths[field]
    card = {
        "name": name, "title": title, "id_prefix": "xfer", "robot": robot, "licence": licence, "attribution": attribution,
        "formats": ["lerobot"], "lerobot": {"features": list(dict.fromkeys(feature_name(field) for field in fields))},
        "frame_width": start, "frame": frame,
        "joints": [{"name": joint, "canonical": canonical} for joint, canonical in zip(joint_names, canonical_joints)],
    }
    header = "# Written by robomimic-xfer with this dataset: how its features map to canonical store columns (docs/datasets.md).\n"
    return header + yaml.safe_dump(card, sort_keys=False, width=120)
