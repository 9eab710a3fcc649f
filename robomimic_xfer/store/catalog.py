"""The catalog: one Parquet file listing every motion in the store, with its metadata and provenance."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from ..errors import XferError
from ..atomic import write_parquet_atomic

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


def read_catalog(path: Path) -> pd.DataFrame:
    """The catalog as a DataFrame (empty, with every column, when the store has no motions yet)."""
    if not path.exists():
        return CATALOG_SCHEMA.empty_table().to_pandas()
    try:
        return pq.read_table(path, schema=CATALOG_SCHEMA).to_pandas()
    except (pa.ArrowException, OSError, ValueError) as exc:
        raise XferError(f"{path}: not a readable motion catalog ({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}); "
                        "the motion files are untouched: `xfer store repair` rebuilds it from them") from exc


def write_catalog(rows: pd.DataFrame, path: Path, metadata: dict[bytes, bytes]) -> None:
    """Replace the catalog with ``rows``, atomically."""
    table = pa.Table.from_pandas(rows, schema=CATALOG_SCHEMA, preserve_index=False)
    write_parquet_atomic(table.replace_schema_metadata(metadata), path)
