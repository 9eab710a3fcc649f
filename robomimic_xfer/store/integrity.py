"""Store integrity: what is wrong with a store (``xfer store check``) and a catalog rebuilt from its motion files
(``xfer store repair``).

Every motion file carries its own catalog row in its Parquet metadata (``xfer.motion``), so the catalog can always
be rebuilt from the files. Repair never deletes data: the old catalog is renamed aside, rows whose file is gone are
dropped from the new catalog, complete files the catalog missed are listed again, and only the temporary files of
interrupted writes are removed.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from ..errors import XferError
from .catalog import CATALOG_SCHEMA, exception_line, read_catalog, row_problem, write_catalog
from .motion_store import MotionStore, file_metadata, frame_columns_problem

ROW_KEY = b"xfer.motion"


@dataclass
class StoreReport:
    """What ``check_store`` found; ``problems`` is empty for a sound store."""

    motions: int = 0  # catalog rows
    catalog_error: str | None = None
    escaping: dict[str, str] = field(default_factory=dict)  # catalog rows whose path leads outside the store: id -> path
    missing_files: list[str] = field(default_factory=list)  # catalog rows whose motion file is gone
    unlisted: list[str] = field(default_factory=list)  # complete motion files the catalog does not list
    unreadable: dict[str, str] = field(default_factory=dict)  # motion files unusable as they are: path -> why
    temporary: list[str] = field(default_factory=list)  # leftovers of interrupted writes

    @property
    def problems(self) -> list[str]:
        lines = [f"catalog: {self.catalog_error}"] if self.catalog_error else []
        lines += [f"listed with a path outside the store: {motion_id} ({path})" for motion_id, path in self.escaping.items()]
        lines += [f"listed, but its motion file is missing: {motion_id}" for motion_id in self.missing_files]
        lines += [f"motion file not in the catalog: {path}" for path in self.unlisted]
        lines += [f"unreadable motion file: {path} ({why})" for path, why in self.unreadable.items()]
        lines += [f"temporary file of an interrupted write: {path}" for path in self.temporary]
        return lines


def _stored_row(store: MotionStore, path: Path) -> dict | str:
    """The catalog row a motion file carries (its ``path`` added), or why it cannot be used: not Parquet, no row or
    not one the catalog could hold, a column missing or of another type."""
    try:
        schema = pq.read_schema(path)
        row = json.loads((schema.metadata or {})[ROW_KEY])
    except KeyError:
        return f"no {ROW_KEY.decode()} row in its metadata"
    except (pa.ArrowException, OSError, ValueError) as exc:
        return exception_line(exc)
    if not isinstance(row, dict):
        return f"its {ROW_KEY.decode()} metadata is not a row"
    row = row | {"path": _relative(store, path)}
    return row_problem(row) or frame_columns_problem(schema) or row


def _motion_files(store: MotionStore) -> list[Path]:
    return sorted((store.root / "motions").glob("stage=*/robot=*/*.parquet"))


def _temporary_files(store: MotionStore) -> list[Path]:
    return sorted(path for path in store.root.rglob(".*.tmp") if path.is_file())


def _relative(store: MotionStore, path: Path) -> str:
    return path.relative_to(store.root).as_posix()


def _survey(store: MotionStore) -> tuple[StoreReport, dict[str, dict]]:
    """What ``check_store`` reports, and the catalog row each readable motion file carries (by relative path):
    every file is read once."""
    report = StoreReport()
    try:
        catalog = read_catalog(store.catalog_path)
    except XferError as exc:
        report.catalog_error, catalog = str(exc), None
    rows = {}
    for path in _motion_files(store):
        row = _stored_row(store, path)
        if isinstance(row, str):
            report.unreadable[_relative(store, path)] = row
        else:
            rows[_relative(store, path)] = row
    listed = set() if catalog is None else set(catalog["path"])
    if catalog is not None:
        on_disk = set(rows) | set(report.unreadable)
        report.motions = len(catalog)
        for _, row in catalog.iterrows():
            try:
                store.frame_file(row)
            except XferError:
                report.escaping[row["motion_id"]] = row["path"]
                continue
            if row["path"] not in on_disk:
                report.missing_files.append(row["motion_id"])
    report.unlisted = [relative for relative in rows if relative not in listed]
    report.temporary = [_relative(store, path) for path in _temporary_files(store)]
    return report, rows


def check_store(store: MotionStore) -> StoreReport:
    """Compare the catalog with the motion files; read-only."""
    return _survey(store)[0]


@dataclass
class RepairReport:
    motions: int  # rows in the rebuilt catalog
    old_catalog: Path | None  # where the previous catalog was moved
    dropped: list[str]  # rows whose motion file was gone
    escaping: list[str]  # rows dropped because their path led outside the store
    added: list[str]  # motion files listed again
    unreadable: list[str]  # motion files left out (not readable, without their row, or of other columns)
    removed_temporary: list[str]


def repair_store(store: MotionStore) -> RepairReport:
    """Rebuild the catalog from the motion files (under the writers' lock)."""
    store.root.mkdir(parents=True, exist_ok=True)
    with store._lock:
        before, found = _survey(store)
        rows = [{name: row[name] for name in CATALOG_SCHEMA.names} for row in found.values()]
        old = None
        if store.catalog_path.exists():
            old = store.catalog_path.with_name(f"{store.catalog_path.name}.old-{time.strftime('%Y%m%d-%H%M%S')}")
            store.catalog_path.rename(old)
        frame = pd.DataFrame(rows, columns=CATALOG_SCHEMA.names) if rows else CATALOG_SCHEMA.empty_table().to_pandas()
        write_catalog(frame, store.catalog_path, file_metadata())
        store.ensure_info()
        for relative in before.temporary:
            (store.root / relative).unlink(missing_ok=True)
    return RepairReport(len(rows), old, before.missing_files, list(before.escaping), before.unlisted, list(before.unreadable),
                        before.temporary)
