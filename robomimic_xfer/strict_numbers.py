"""The one rule for numbers in raw input (a JSON value, a CSV cell, a data column), which every loader reads
through these functions: a boolean is never a number, text is one only where a CSV cell holds a decimal number,
and an integer beyond a float's range is an error, not a crash. JSON documents are read through ``parse_json``,
which also refuses a key given twice in one object (Python's reader keeps the last silently)."""

from __future__ import annotations

import json
import re

import numpy as np

from .errors import BadInputError

# a CSV cell: a decimal number, or nan / inf (left to the finite check, which names the step and column)
NUMBER_TEXT = re.compile(r"\s*[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|nan|inf|infinity)\s*", re.ASCII | re.IGNORECASE)
KIND_NAMES = {"b": "boolean", "U": "text", "S": "text", "O": "non-numeric"}  # numpy dtype kinds, for messages


def _shown(value) -> str:
    text = json.dumps(value, default=repr)
    return text if len(text) <= 40 else text[:37] + "..."


def _unique_keys(pairs: list[tuple[str, object]]) -> dict:
    seen = {}
    for key, value in pairs:
        if key in seen:
            raise ValueError(f"key {key!r} given twice in one object, expected each key once")
        seen[key] = value
    return seen


def parse_json(text: str, where: str):
    """The JSON document ``text`` (read from ``where``); broken JSON, a key given twice in one object, an integer
    of more digits than Python converts or nesting deep enough to exhaust the stack is an error naming ``where``."""
    try:
        return json.loads(text, object_pairs_hook=_unique_keys)
    except json.JSONDecodeError as exc:
        raise BadInputError(where, f"not valid JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})") from exc
    except ValueError as exc:  # a key given twice, or an integer of more digits than Python converts
        raise BadInputError(where, f"not readable JSON ({exc})") from exc
    except RecursionError as exc:
        raise BadInputError(where, "JSON nested too deeply") from exc


def json_number(value, where: str, what: str) -> float:
    """A JSON number as a float; a boolean, text, null or an integer beyond a float's range is an error naming ``what``."""
    if type(value) not in (int, float):
        raise BadInputError(where, f"{what} is {_shown(value)}, expected a number")
    try:
        return float(value)
    except OverflowError:
        raise BadInputError(where, f"{what} is an integer beyond a number's range (about 1.8e308)") from None


def json_whole_number(value, where: str, what: str) -> int:
    """A JSON integer; a boolean, a fraction, text or null is an error naming ``what``."""
    if type(value) is not int:
        raise BadInputError(where, f"{what} is {_shown(value)}, expected a whole number")
    return value


def json_matrix(rows: list[list], where: str, what: str) -> np.ndarray:
    """Equally long lists of JSON numbers as a (rows, values) float array; the first value that is not a number is
    named as ``<what> <row>, value <index>``."""
    for row_index, row in enumerate(rows):
        for index, value in enumerate(row):
            if type(value) is not float:
                json_number(value, where, f"{what} {row_index}, value {index}")
    return np.array(rows, dtype=np.float64)


def text_numbers(line: str, where: str, row: int) -> list[float]:
    """One CSV line's comma-separated cells as floats; a cell that is not a decimal number (``NUMBER_TEXT``: no
    digit separators such as ``0_1``, no digits of other scripts) is an error naming the row and column."""
    cells = line.split(",")
    if line.isascii() and "_" not in line:  # then float() reads exactly the cells NUMBER_TEXT matches, faster
        try:
            return [float(cell) for cell in cells]
        except ValueError:
            pass
    column, cell = next((column, cell) for column, cell in enumerate(cells, start=1) if not NUMBER_TEXT.fullmatch(cell))
    raise BadInputError(where, f"row {row}, column {column}: {cell.strip()!r}, expected a number")


def numeric_array(values: np.ndarray, where: str, what: str, whole: bool = False) -> np.ndarray:
    """``values`` (a data column) when they are integers, or floats unless ``whole``; booleans, text or other
    objects are an error naming ``what``."""
    values = np.asarray(values)
    if values.dtype.kind not in ("iu" if whole else "iuf"):
        kind = KIND_NAMES.get(values.dtype.kind, values.dtype.name)
        raise BadInputError(where, f"{what} holds {kind} values, expected {'whole numbers' if whole else 'numbers'}")
    return values
