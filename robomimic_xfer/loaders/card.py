"""Dataset cards: one YAML file per motion source in ``datasets/``, saying how its fields map to store columns.

Every key is documented in docs/datasets.md. A card is validated on load; a wrong key gets an error naming the
card file and the key.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

from pydantic import AfterValidator, Field, field_validator, model_validator

from ..canonical import CANONICAL_JOINTS, JOINT_FIELDS, VECTOR_FIELDS, check_robot_name
from ..inside import path_inside
from ..shipped import shipped_dir
from ..yaml_config import FROM_LIST, StrictModel, load_yaml_model, shipped_names, shipped_or_path

CARDS_DIR = shipped_dir("datasets")
FORMATS = ("rlds", "saytap-csv", "deepmimic", "lerobot")
CONTACT_WIDTH = 4  # one 0/1 value per leg, FL FR HL HR; above 0.5 is a foot on the floor


class JointMapping(StrictModel):
    """One joint of the data, in data order: the robot's joint name, its canonical name and its conversion."""

    name: str
    canonical: str
    offset: float = 0.0  # added to the recorded value before ``direction``: angle = direction * (value + offset)
    direction: int = 1  # 1 or -1

    @field_validator("direction")
    @classmethod
    def _is_sign(cls, value: int) -> int:
        if value not in (1, -1):
            raise ValueError(f"expected 1 or -1, got {value}")
        return value

    @field_validator("canonical")
    @classmethod
    def _is_canonical(cls, value: str) -> str:
        if value not in CANONICAL_JOINTS:
            raise ValueError(f"expected a canonical joint <FL|FR|HL|HR>_<HAA|HFE|KFE>, got {value!r}")
        return value


class RldsKeys(StrictModel):
    """Where an RLDS episode keeps its frame vector, its label and its source file (``/``-separated feature paths)."""

    dataset_name: str
    frame_vector: str
    label: str | None = None
    source_file: str | None = None


class LeRobotKeys(StrictModel):
    """Which per-frame features of a LeRobot dataset make the frame vector, concatenated in this order."""

    features: list[str] = Field(min_length=1)


class DatasetCard(StrictModel):
    """A motion source: what it is, its licence, and how one frame vector maps to canonical store columns."""

    name: str
    title: str
    id_prefix: str = Field(pattern=r"^[a-z0-9][a-z0-9-]*$")
    robot: Annotated[str, AfterValidator(check_robot_name)]  # the source robot's name (a robot YAML's `name`)
    licence: str
    attribution: str
    homepage: str = ""
    formats: list[Literal[FORMATS]] = Field(min_length=1)
    location: str | None = None
    fps: float | None = Field(default=None, gt=0)
    frame_width: int = Field(gt=0)
    frame: dict[str, Annotated[tuple[int, int], FROM_LIST]]
    joints: list[JointMapping]
    quaternion_order: Literal["wxyz", "xyzw"] = "wxyz"
    base_quat_offset: Annotated[tuple[float, float, float, float], FROM_LIST] | None = None
    rlds: RldsKeys | None = None
    lerobot: LeRobotKeys | None = None

    @model_validator(mode="after")
    def _consistent(self) -> "DatasetCard":
        widths = {**{name: len(axes) for name, axes in VECTOR_FIELDS.items()}, **{n: len(self.joints) for n in JOINT_FIELDS},
                  "contact": CONTACT_WIDTH}
        for field, (start, stop) in self.frame.items():
            if field not in widths:
                raise ValueError(f"frame.{field}: unknown field; expected one of {', '.join(widths)}")
            if not 0 <= start < stop <= self.frame_width:
                raise ValueError(f"frame.{field}: [{start}, {stop}) is not inside a frame of {self.frame_width} values")
            if stop - start != widths[field]:
                raise ValueError(f"frame.{field}: spans {stop - start} values, expected {widths[field]}")
        canonical = [joint.canonical for joint in self.joints]
        if len(set(canonical)) != len(canonical):
            raise ValueError("joints: a canonical joint is listed twice")
        if "rlds" in self.formats and self.rlds is None:
            raise ValueError("rlds: required when formats lists rlds")
        if "lerobot" in self.formats and self.lerobot is None:
            raise ValueError("lerobot: required when formats lists lerobot")
        if "joint_pos" not in self.frame:
            raise ValueError("frame.joint_pos: required")
        return self

    @property
    def joint_names(self) -> list[str]:
        return [joint.name for joint in self.joints]

    @property
    def canonical_joints(self) -> list[str]:
        return [joint.canonical for joint in self.joints]


def card_path(name: str) -> Path:
    return CARDS_DIR / f"{name}.yaml"


def list_cards() -> list[str]:
    return shipped_names(CARDS_DIR)


def load_card(name_or_path: str) -> DatasetCard:
    """A card by name (``utokyo_saytap``) or by path to a YAML file."""
    path = shipped_or_path(name_or_path, CARDS_DIR, "dataset card")
    return load_yaml_model(path, DatasetCard)


def shipped_card(name: str) -> DatasetCard:
    """The shipped card called ``name``, for a name read from a file (a motion's ``source``): never taken as a path."""
    path = path_inside(CARDS_DIR, card_path(name), f"dataset card {name!r}", "its name", "shipped dataset cards folder")
    return load_yaml_model(path, DatasetCard)


def cards_for_format(fmt: str) -> list[DatasetCard]:
    return [card for card in map(load_card, list_cards()) if fmt in card.formats]
