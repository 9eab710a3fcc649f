"""SayTap CSV: one episode per file, one row per 50 Hz step, the 30 state values, no header."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np

from .card import DatasetCard
from ..errors import BadInputError
from ..motion import Motion, Provenance
from ..strict_numbers import text_numbers
from .files import input_files, label_from_filename
from .frames import motion_from_frames

FORMAT = "saytap-csv"
SUFFIXES = (".csv",)


def count_episodes(location: str) -> int:
    return len(input_files(location, SUFFIXES))


BLOCK_ROWS = 65_536  # rows parsed into one numpy block at a time
MAX_FRAMES = 1_000_000  # 5.5 hours at 50 Hz: a longer episode is refused, which bounds the memory one file takes


def read_matrix(path: Path, width: int) -> np.ndarray:
    """The CSV as a (rows, width) float array, read line by line into blocks (never the whole text at once);
    every cell read strictly (``strict_numbers.text_numbers``); errors name the file, the row and the column
    count or the cell."""
    blocks, block, rows = [], [], 0
    try:
        with path.open(encoding="utf-8") as handle:
            for number, line in enumerate(handle, start=1):
                if not line.strip():
                    continue
                columns = line.count(",") + 1
                if columns != width:
                    raise BadInputError(str(path), f"row {number} has {columns} columns, expected {width}")
                rows += 1
                if rows > MAX_FRAMES:
                    raise BadInputError(str(path), f"more than {MAX_FRAMES:,} rows, expected an episode of at most that many steps")
                block.append(text_numbers(line, str(path), number))
                if len(block) == BLOCK_ROWS:
                    blocks.append(np.array(block, dtype=np.float64))
                    block = []
    except UnicodeDecodeError as exc:
        raise BadInputError(str(path), f"not a text file ({exc.reason})") from exc
    except OSError as exc:
        raise BadInputError(str(path), f"cannot be read ({exc.strerror or exc})") from exc
    if block:
        blocks.append(np.array(block, dtype=np.float64))
    if rows == 0:
        raise BadInputError(str(path), "empty episode: no rows, expected at least 1")
    return np.concatenate(blocks)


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
