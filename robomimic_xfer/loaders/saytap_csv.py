"""SayTap CSV: one episode per file, one row per 50 Hz step, the 30 state values, no header."""

from __future__ import annotations

import io
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from ..dataset_card import DatasetCard
from ..errors import BadInputError
from ..motion import Motion, Provenance
from .files import input_files, label_from_filename, read_text
from .frames import motion_from_frames

FORMAT = "saytap-csv"
SUFFIXES = (".csv",)


def count_episodes(location: str) -> int:
    return len(input_files(location, SUFFIXES))


def read_matrix(path: Path, width: int) -> np.ndarray:
    """The CSV as a (rows, width) float array; errors name the file, the row and the column count."""
    rows = []
    for number, line in enumerate(io.StringIO(read_text(path)), start=1):
        if not line.strip():
            continue
        cells = line.split(",")
        if len(cells) != width:
            raise BadInputError(str(path), f"row {number} has {len(cells)} columns, expected {width}")
        try:
            rows.append([float(cell) for cell in cells])
        except ValueError as exc:
            raise BadInputError(str(path), f"row {number}: {exc}, expected numbers") from exc
    if not rows:
        raise BadInputError(str(path), "empty episode: no rows, expected at least 1")
    return np.array(rows, dtype=np.float64)


def iter_episodes(location: str, card: DatasetCard) -> Iterator[Motion | BadInputError]:
    """One raw motion per CSV file, or the BadInputError that file produced."""
    for path in input_files(location, SUFFIXES):
        try:
            matrix = read_matrix(path, card.frame_width)
            yield motion_from_frames(
                card,
                matrix,
                fps=card.fps or 50.0,
                label=label_from_filename(path),
                provenance=Provenance(source_file=str(path), source_episode="0"),
                where=str(path),
                vector_name="row",
            )
        except BadInputError as exc:
            yield exc
