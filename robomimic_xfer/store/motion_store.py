"""The Parquet motion store: hive-partitioned frame tables plus a catalog, written atomically.

Layout (see docs/store.md)::

    <root>/info.json                                   store format and schema version
    <root>/catalog.parquet                             one row per motion
    <root>/motions/stage=<stage>/robot=<robot>/<motion_id>.parquet

Writers serialise on ``<root>/catalog.lock``; readers never lock: every file is replaced by an atomic rename.
A motion file is written before its catalog row, so a writer killed in between leaves only an unlisted file that
the next write of the same motion replaces.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
from filelock import FileLock

from ..atomic import write_parquet_atomic, write_text_atomic
from ..canonical import FIELDS, field_columns
from ..errors import XferError
from ..inside import path_inside
from ..motion import SCHEMA_VERSION, Motion, Provenance
from .catalog import exception_line, name_problem, read_catalog, write_catalog

DEFAULT_STORE = "xfer-store"
STORE_ENV = "XFER_STORE"
STORE_FORMAT = "robomimic-xfer motion store"
LOCK_TIMEOUT_S = 600
FRAME_TYPES = {  # every column a frame file may have, with its type (docs/store.md)
    "motion_id": pa.dictionary(pa.int32(), pa.string()), "frame": pa.int32(), "time": pa.float64(),
    **{column: pa.bool_() if name == "contact" else pa.float64() for name in FIELDS for column in field_columns(name)},
}
REQUIRED_FRAME_COLUMNS = ("motion_id", "frame", "time")


def resolve_store_path(path: str | os.PathLike | None = None) -> Path:
    """``path`` if given, else ``$XFER_STORE``, else ``./xfer-store``."""
    return Path(path or os.environ.get(STORE_ENV) or DEFAULT_STORE)


def file_metadata() -> dict[bytes, bytes]:
    from .. import __version__

    return {b"xfer.schema_version": str(SCHEMA_VERSION).encode(), b"xfer.toolkit_version": __version__.encode()}


def frame_columns_problem(schema: pa.Schema) -> str | None:
    """What is wrong with a frame file's columns (one missing, unknown or of another type than ``FRAME_TYPES``'s);
    None if nothing."""
    missing = [name for name in REQUIRED_FRAME_COLUMNS if name not in schema.names]
    if missing:
        return f"no column {missing[0]}"
    for field in schema:
        expected = FRAME_TYPES.get(field.name)
        if expected is None:
            return f"unknown column {field.name}"
        if field.type != expected:
            return f"column {field.name} is {field.type}, expected {expected}"
    return None


class MotionStore:
    """Read and write motions under one root folder."""

    def __init__(self, root: str | os.PathLike | None = None):
        self.root = resolve_store_path(root)
        if self.root.exists() and not self.root.is_dir():
            raise XferError(f"--store {self.root}: a file, not a store folder")
        self.catalog_path = self.root / "catalog.parquet"
        self._lock = FileLock(str(self.root / "catalog.lock"), timeout=LOCK_TIMEOUT_S)
        self._check_info()

    @classmethod
    def existing(cls, root: str | os.PathLike | None = None) -> "MotionStore":
        """The store at ``root``, which must already be one (every verb but ``xfer ingest``, which makes stores)."""
        store = cls(root)
        if not (store.root / "info.json").is_file() and not store.catalog_path.is_file():
            what = "does not exist" if not store.root.exists() else "is not a motion store (no info.json or catalog.parquet)"
            raise XferError(f"--store {store.root} {what}: `xfer ingest --store {store.root}` makes one")
        return store

    def _check_info(self) -> None:
        info_path = self.root / "info.json"
        if not info_path.exists():
            return
        try:
            info = json.loads(info_path.read_text())
            version = int(info["schema_version"])
        except (ValueError, KeyError, TypeError) as exc:
            raise XferError(f"{info_path}: not a robomimic-xfer store info file ({exc})") from exc
        if version > SCHEMA_VERSION:
            raise XferError(
                f"{info_path}: store schema version {version} is newer than this toolkit's {SCHEMA_VERSION}; upgrade robomimic-xfer"
            )

    def catalog(self, *, robot: str | None = None, stage: str | None = None, source: str | None = None) -> pd.DataFrame:
        """Catalog rows, optionally filtered by robot, stage and source dataset."""
        rows = read_catalog(self.catalog_path)
        for column, wanted in (("robot", robot), ("stage", stage), ("source", source)):
            if wanted is not None:
                rows = rows[rows[column] == wanted]
        return rows.reset_index(drop=True)

    def motion_path(self, stage: str, robot: str, motion_id: str) -> Path:
        """Where a motion's file goes; names that could leave the store's ``motions/`` folder are refused."""
        problem = name_problem({"stage": stage, "robot": robot, "motion_id": motion_id})
        if problem:
            raise XferError(f"{problem}; nothing stored")
        return self.root / "motions" / f"stage={stage}" / f"robot={robot}" / f"{motion_id}.parquet"

    def add(self, motion: Motion) -> bool:
        """Store ``motion``; return False (and touch nothing) if the store already holds it."""
        return self.add_many([motion])[0]

    def add_many(self, motions: list[Motion]) -> list[bool]:
        """Store each motion not yet stored, committing the catalog after each; True where a motion was added."""
        self.root.mkdir(parents=True, exist_ok=True)
        added = []
        with self._lock:
            rows = read_catalog(self.catalog_path)
            for motion in motions:
                existing = rows[rows["motion_id"] == motion.motion_id]
                if len(existing) and existing["content_hash"].iloc[0] != motion.content_hash:
                    raise XferError(f"motion id {motion.motion_id} is already stored with different content")
                added.append(existing.empty)
                if existing.empty:
                    rows = self._commit(motion, rows)
        return added

    def ensure_info(self) -> None:
        """Write ``info.json`` (format and schema version) if the store has none yet."""
        if not (self.root / "info.json").exists():
            info = {"format": STORE_FORMAT, "schema_version": SCHEMA_VERSION}
            write_text_atomic(json.dumps(info, indent=2) + "\n", self.root / "info.json")

    def _commit(self, motion: Motion, rows: pd.DataFrame) -> pd.DataFrame:
        """Write the motion file, then the catalog with its row: the order that keeps a crash harmless."""
        self.ensure_info()
        path = self.motion_path(motion.stage, motion.robot, motion.motion_id)
        write_parquet_atomic(self._frames_table(motion), path)
        row = pd.DataFrame([motion.catalog_row() | {"path": path.relative_to(self.root).as_posix()}])
        rows = row if rows.empty else pd.concat([rows, row], ignore_index=True)
        write_catalog(rows, self.catalog_path, file_metadata())
        return rows

    def _frames_table(self, motion: Motion) -> pa.Table:
        ids = pa.DictionaryArray.from_arrays(pa.array(np.zeros(motion.num_frames, np.int32)), pa.array([motion.motion_id]))
        columns = {"motion_id": ids} | {name: pa.array(motion.frames[name].to_numpy()) for name in motion.frames.columns}
        metadata = file_metadata() | {b"xfer.motion": json.dumps(motion.catalog_row()).encode()}
        return pa.table(columns).replace_schema_metadata(metadata)

    def row(self, motion_id: str) -> pd.Series:
        """The catalog row of ``motion_id``, or of the one motion whose id starts with it (``saytap-solo8-mask-trot``);
        the error lists candidates when there are none or several."""
        rows = read_catalog(self.catalog_path)
        match = rows[rows["motion_id"] == motion_id]
        if match.empty:
            match = rows[rows["motion_id"].str.startswith(motion_id)]
        if len(match) > 1:
            raise XferError(f"motion {motion_id!r} is ambiguous in store {self.root}: {', '.join(match['motion_id'])}")
        if match.empty:
            hint = ", ".join(rows["motion_id"].head(5)) or "the store is empty: run `xfer ingest`"
            raise XferError(f"no motion {motion_id!r} in store {self.root} (some stored ids: {hint})")
        return match.iloc[0]

    def frame_file(self, row: pd.Series) -> Path:
        """The frame file a catalog row lists; a path leading outside the store is refused."""
        return path_inside(self.root, self.root / row["path"], f"{self.catalog_path}, motion {row['motion_id']}",
                           f"path {row['path']!r}", "store")

    def load(self, motion_id: str) -> Motion:
        """Read one motion back from the store; a frame file that is not one (not Parquet, a column of another type)
        is an error naming it."""
        row = self.row(motion_id)
        path = self.frame_file(row)
        try:
            table = pq.read_table(path)
            problem = frame_columns_problem(table.schema)
        except (pa.ArrowException, OSError, ValueError) as exc:
            problem = exception_line(exc)
        if problem:
            raise XferError(f"{path}: not a readable frame file of motion {row['motion_id']} ({problem}); "
                            f"`xfer store check --store {self.root}` lists what is wrong")
        frames = table.drop_columns(["motion_id"]).to_pandas()
        return Motion(
            motion_id=row["motion_id"],
            source=row["source"],
            licence=row["licence"],
            robot=row["robot"],
            stage=row["stage"],
            fps=float(row["fps"]),
            joint_names=list(row["joint_names"]),
            canonical_joints=list(row["canonical_joints"]),
            label=row["label"],
            provenance=Provenance(
                source_file=row["source_file"],
                source_episode=row["source_episode"],
                parent_id=row["parent_id"],
                params=json.loads(row["params"]),
            ),
            content_hash=row["content_hash"],
            frames=frames,
            quality=json.loads(row["quality"]),
            toolkit_version=row["toolkit_version"],
            schema_version=int(row["schema_version"]),
            created_at=row["created_at"],
        )
