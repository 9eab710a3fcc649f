"""The catalog: one Parquet file listing every motion in the store, with its metadata and provenance."""

from __future__ import annotations

import re
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from ..atomic import write_parquet_atomic
from ..canonical import MOTION_ID_PATTERN, MOTION_ID_RULE, ROBOT_NAME_PATTERN, ROBOT_NAME_RULE
from ..errors import XferError

CATALOG_SCHEMA = pa.schema(
    [
        ("motion_id", pa.string()),
        ("source", pa.string()),
        ("licence", pa.string()),
        ("robot", pa.string()),
        ("stage", pa.string()),
        ("fps", pa.float64()),
        ("num_frames", pa.int64()),
        ("duration_s", pa.float64()),
        ("joint_names", pa.list_(pa.string())),
        ("canonical_joints", pa.list_(pa.string())),
        ("label", pa.string()),
        ("source_file", pa.string()),
        ("source_episode", pa.string()),
        ("parent_id", pa.string()),
        ("params", pa.string()),
        ("quality", pa.string()),
        ("toolkit_version", pa.string()),
        ("schema_version", pa.int32()),
        ("content_hash", pa.string()),
        ("created_at", pa.string()),
        ("path", pa.string()),
    ]
)


NAME_PATTERNS = {  # a motion's path is made of these: column -> (pattern, the pattern in words)
    "stage": (r"^[a-z]+$", "lower-case letters"),
    "robot": (ROBOT_NAME_PATTERN, ROBOT_NAME_RULE),
    "motion_id": (MOTION_ID_PATTERN, MOTION_ID_RULE),
}


def name_problem(row: dict) -> str | None:
    """What is wrong with the names in ``row`` that a motion's path (and a robot's YAML) is made of; None if nothing."""
    for column, (pattern, rule) in NAME_PATTERNS.items():
        value = row.get(column)
        if not isinstance(value, str) or not re.fullmatch(pattern, value):
            return f"{column.replace('_', ' ')} {value!r}: not a valid name (expected {rule})"
    return None


def read_catalog(path: Path) -> pd.DataFrame:
    """The catalog as a DataFrame (empty, with every column, when the store has no motions yet); catalog rows as
    ``rows_problem`` wants them, else an error naming the file and what is wrong."""
    if not path.exists():
        return CATALOG_SCHEMA.empty_table().to_pandas()
    try:
        table = pq.read_table(path)
        problem = rows_problem(table)
    except (pa.ArrowException, OSError, ValueError) as exc:
        problem = exception_line(exc)
    if problem:
        raise XferError(f"{path}: not a readable motion catalog ({problem}); "
                        "the motion files are untouched: `xfer store repair` rebuilds it from them")
    return table.select(CATALOG_SCHEMA.names).to_pandas()


def rows_problem(table: pa.Table) -> str | None:
    """What is wrong with catalog rows (None: nothing): a column missing, of another type than ``CATALOG_SCHEMA``'s or
    with empty values, or a name that could make a path."""
    for field in CATALOG_SCHEMA:
        if field.name not in table.column_names:
            return f"no column {field.name}"
        found = table.schema.field(field.name).type
        if found != field.type:
            return f"column {field.name} is {found}, expected {field.type}"
        if table.column(field.name).null_count:
            return f"column {field.name} has empty values"
    for row in table.select(list(NAME_PATTERNS)).to_pylist():
        if problem := name_problem(row):
            return f"motion {row['motion_id']!r}: {problem}"
    return None


def row_problem(row: dict) -> str | None:
    """What is wrong with one catalog row (a frame file's own), as ``rows_problem`` says; None if nothing."""
    try:
        return rows_problem(pa.Table.from_pylist([row], schema=CATALOG_SCHEMA))
    except (pa.ArrowException, ValueError, TypeError) as exc:
        return exception_line(exc)


def exception_line(exc: Exception) -> str:
    """``Type: first line of the message``, for an error that quotes why a file could not be read."""
    return f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"


def write_catalog(rows: pd.DataFrame, path: Path, metadata: dict[bytes, bytes]) -> None:
    """Replace the catalog with ``rows``, atomically."""
    table = pa.Table.from_pandas(rows, schema=CATALOG_SCHEMA, preserve_index=False)
    write_parquet_atomic(table.replace_schema_metadata(metadata), path)
