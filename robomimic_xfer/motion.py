"""The one motion record type: a frame table in canonical columns plus its catalog metadata."""

from __future__ import annotations

import hashlib
import json
import re
from dataclasses import dataclass, field
from datetime import datetime, timezone

import numpy as np
import pandas as pd

from . import __version__
from .canonical import FIELDS, STAGES, field_columns
from .errors import BadInputError

SCHEMA_VERSION = 1


@dataclass(frozen=True)
class Provenance:
    """Where a motion came from: its source file and episode, or its parent motion and the parameters used."""

    source_file: str = ""
    source_episode: str = ""
    parent_id: str = ""
    params: dict = field(default_factory=dict)


@dataclass
class Motion:
    """A motion: ``frames`` (columns ``frame``, ``time`` and canonical data columns, SI units) and metadata."""

    motion_id: str
    source: str
    licence: str
    robot: str
    stage: str
    fps: float
    joint_names: list[str]
    canonical_joints: list[str]
    label: str
    provenance: Provenance
    content_hash: str
    frames: pd.DataFrame
    quality: dict = field(default_factory=dict)
    toolkit_version: str = __version__
    schema_version: int = SCHEMA_VERSION
    created_at: str = ""

    @property
    def num_frames(self) -> int:
        return len(self.frames)

    def field(self, name: str) -> np.ndarray:
        """The (frames, n) array of one canonical field, e.g. ``joint_pos`` in this motion's joint order."""
        return self.frames[field_columns(name, self.canonical_joints)].to_numpy()

    def catalog_row(self) -> dict:
        """This motion's row in the store catalog (see docs/store.md)."""
        return {
            "motion_id": self.motion_id,
            "source": self.source,
            "licence": self.licence,
            "robot": self.robot,
            "stage": self.stage,
            "fps": float(self.fps),
            "num_frames": self.num_frames,
            "duration_s": self.num_frames / float(self.fps),
            "joint_names": list(self.joint_names),
            "canonical_joints": list(self.canonical_joints),
            "label": self.label,
            "source_file": self.provenance.source_file,
            "source_episode": self.provenance.source_episode,
            "parent_id": self.provenance.parent_id,
            "params": json.dumps(self.provenance.params, sort_keys=True),
            "quality": json.dumps(self.quality, sort_keys=True),
            "toolkit_version": self.toolkit_version,
            "schema_version": self.schema_version,
            "content_hash": self.content_hash,
            "created_at": self.created_at,
        }


def slugify(text: str) -> str:
    """``"Trot forward slowly!"`` -> ``"trot-forward-slowly"`` (at most 48 characters)."""
    slug = re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")
    return slug[:48].rstrip("-") or "motion"


def content_hash(robot: str, stage: str, fps: float, joint_names: list[str], data: dict[str, np.ndarray]) -> str:
    """SHA-256 over everything that defines a motion's content (not where it was read from)."""
    digest = hashlib.sha256()
    digest.update(json.dumps([robot, stage, float(fps), list(joint_names)]).encode())
    for column in sorted(data):
        digest.update(column.encode())
        digest.update(np.ascontiguousarray(data[column], dtype=np.float64).tobytes())
    return digest.hexdigest()


def check_finite(where: str, columns: dict[str, np.ndarray]) -> None:
    """Raise BadInputError naming the first step and column that holds NaN or an infinity."""
    for column, values in columns.items():
        bad = ~np.isfinite(values)
        if bad.any():
            step = int(np.argmax(bad))
            raise BadInputError(where, f"step {step}, {column}: {float(values[step])}, expected a finite number")


def build_motion(
    *,
    data: dict[str, np.ndarray],
    robot: str,
    stage: str,
    fps: float,
    joint_names: list[str],
    canonical_joints: list[str],
    source: str,
    licence: str,
    label: str,
    provenance: Provenance,
    id_prefix: str,
    where: str,
    quality: dict | None = None,
) -> Motion:
    """Validate per-frame columns and make a Motion with its content hash and id.

    ``data`` maps canonical column names (``joint_pos_FL_HFE``, ``contact_FL``...) to arrays of one length.
    ``where`` names the input (file, episode) in any error raised.
    """
    if stage not in STAGES:
        raise ValueError(f"stage {stage!r} is not one of {STAGES}")
    if not np.isfinite(fps) or fps <= 0:
        raise BadInputError(where, f"frame rate {fps!r}, expected a positive number of frames per second")
    if len(joint_names) != len(canonical_joints):
        raise ValueError("joint_names and canonical_joints differ in length")
    known = {column for name in FIELDS for column in field_columns(name, canonical_joints)}
    unknown = sorted(set(data) - known)
    if unknown:
        raise ValueError(f"{where}: unknown motion columns {unknown}")
    lengths = {len(values) for values in data.values()}
    if not data or lengths == {0}:
        raise BadInputError(where, "empty episode: 0 steps, expected at least 1")
    if len(lengths) != 1:
        raise BadInputError(where, f"columns of different lengths {sorted(lengths)}, expected one length")
    check_finite(where, {c: v for c, v in data.items() if not c.startswith("contact_")})
    ordered = [c for name in FIELDS for c in field_columns(name, canonical_joints) if c in data]
    digest = content_hash(robot, stage, fps, joint_names, data)
    num = lengths.pop()
    columns = {"frame": np.arange(num, dtype=np.int32), "time": np.arange(num) / float(fps)}
    for column in ordered:
        columns[column] = data[column].astype(bool if column.startswith("contact_") else np.float64)
    frames = pd.DataFrame(columns)
    return Motion(
        motion_id=f"{id_prefix}-{slugify(label)}-{digest[:8]}",
        source=source,
        licence=licence,
        robot=robot,
        stage=stage,
        fps=float(fps),
        joint_names=list(joint_names),
        canonical_joints=list(canonical_joints),
        label=label,
        provenance=provenance,
        content_hash=digest,
        frames=frames,
        quality=quality or {},
        created_at=datetime.now(timezone.utc).isoformat(timespec="seconds"),
    )


def derive_motion(
    parent: Motion,
    *,
    data: dict[str, np.ndarray],
    stage: str,
    robot: str,
    joint_names: list[str],
    canonical_joints: list[str],
    params: dict,
    tag: str,
    quality: dict | None = None,
) -> Motion:
    """A motion computed from ``parent``: same source, licence, label, fps and source episode; its provenance names
    the parent and ``params``; its id is ``<parent's prefix>-<tag>-<label slug>-<hash8>``."""
    return build_motion(
        data=data,
        robot=robot,
        stage=stage,
        fps=parent.fps,
        joint_names=joint_names,
        canonical_joints=canonical_joints,
        source=parent.source,
        licence=parent.licence,
        label=parent.label,
        provenance=Provenance(parent.provenance.source_file, parent.provenance.source_episode, parent.motion_id, params),
        id_prefix=f"{parent.motion_id.split('-', 1)[0]}-{tag}",
        where=f"{tag} motion from {parent.motion_id}",
        quality=quality,
    )
