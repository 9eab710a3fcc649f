"""Atomic file writes: write a hidden temporary file beside the target, fsync it, then rename it over the target.

Readers see either the old file or the new one, never a half-written one. Temporary names start with ``.`` and
end in ``.tmp``, so pyarrow datasets and ``*.parquet`` globs never pick them up, even after a crash.
"""

from __future__ import annotations

import os
import shutil
import uuid
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO, Iterator

import pyarrow as pa
import pyarrow.parquet as pq


@contextmanager
def naming_the_file(path: Path) -> Iterator[None]:
    """Re-raise an OSError that names no file (a write through a handle to a full disk, pyarrow's IO errors) as one
    naming ``path``, so that the message says which file could not be written."""
    try:
        yield
    except OSError as exc:
        if exc.filename is not None:
            raise
        raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from exc


@contextmanager
def atomic_path(path: Path) -> Iterator[Path]:
    """A temporary path beside ``path`` for a writer that wants a file name; on success it replaces ``path``
    (after an fsync), on error it is removed. An OSError that names no file is raised naming ``path``."""
    with naming_the_file(path):
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")
        try:
            yield tmp
            with open(tmp, "rb+") as handle:
                os.fsync(handle.fileno())
            os.replace(tmp, path)
        finally:
            tmp.unlink(missing_ok=True)
        _fsync_dir(path.parent)


@contextmanager
def atomic_open(path: Path) -> Iterator[BinaryIO]:
    """Open a temporary file for writing; on success it replaces ``path``, on error it is removed."""
    with atomic_path(path) as tmp, open(tmp, "wb") as handle:
        yield handle
        handle.flush()


def write_parquet_atomic(table: pa.Table, path: Path) -> None:
    """Write ``table`` to ``path`` as Parquet, atomically."""
    with atomic_open(path) as handle:
        pq.write_table(table, handle, compression="zstd")


def write_text_atomic(text: str, path: Path) -> None:
    """Write ``text`` (UTF-8) to ``path``, atomically."""
    with atomic_open(path) as handle:
        handle.write(text.encode())


def copy_folder_atomic(source: Path, target: Path) -> None:
    """Copy the folder ``source`` to ``target`` (replacing whatever is there): into a temporary folder beside it
    first, so that ``target`` is never a half-copied folder."""
    with naming_the_file(target):
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = target.with_name(f".{target.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")
        try:
            shutil.copytree(source, tmp)
            shutil.rmtree(target, ignore_errors=True)
            os.replace(tmp, target)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        _fsync_dir(target.parent)


def _fsync_dir(directory: Path) -> None:
    fd = os.open(directory, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
