"""DeepMimic-style JSON clips (motion_imitation, AMP for hardware): ``{"FrameDuration": s, "Frames": [[...]]}``."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np

from .card import DatasetCard
from ..errors import BadInputError
from ..motion import Motion, Provenance
from ..strict_numbers import json_matrix, json_number, parse_json
from .files import input_files, label_from_filename, read_text
from .frames import motion_from_frames

FORMAT = "deepmimic"
SUFFIXES = (".txt", ".json")


def count_episodes(location: str) -> int:
    return len(input_files(location, SUFFIXES))


MAX_CLIP_BYTES = 100_000_000  # clips are kilobytes to a few megabytes; a larger file is refused, bounding memory
JSON_KINDS = {dict: "an object", list: "a list", str: "text", bool: "a boolean", int: "a number", float: "a number", type(None): "null"}


def read_clip(path: Path) -> tuple[np.ndarray, float, dict]:
    """A clip's (frames, values) matrix, its frame rate, and its other top-level keys."""
    if path.is_file() and path.stat().st_size > MAX_CLIP_BYTES:
        raise BadInputError(str(path), f"{path.stat().st_size:,} bytes, expected a JSON clip of at most {MAX_CLIP_BYTES:,}")
    clip = parse_json(read_text(path), str(path))
    if not isinstance(clip, dict):
        raise BadInputError(str(path), "expected a JSON object with FrameDuration and Frames")
    for key in ("FrameDuration", "Frames"):
        if key not in clip:
            raise BadInputError(str(path), f"missing key {key!r}, expected FrameDuration and Frames")
    duration, frames = json_number(clip["FrameDuration"], str(path), "FrameDuration"), clip["Frames"]
    if not duration > 0:
        raise BadInputError(str(path), f"FrameDuration is {duration:g}, expected a positive number of seconds")
    if not isinstance(frames, list):
        raise BadInputError(str(path), f"Frames is {JSON_KINDS[type(frames)]}, expected a list of frames (lists of numbers)")
    if not frames:
        raise BadInputError(str(path), "Frames is empty, expected a list of frames")
    for index, frame in enumerate(frames):
        if not isinstance(frame, list):
            raise BadInputError(str(path), f"frame {index} is {JSON_KINDS[type(frame)]}, expected a list of numbers")
        if len(frame) != len(frames[0]):
            raise BadInputError(str(path), f"frame {index} has {len(frame)} values, expected {len(frames[0])} like frame 0")
    extra = {key: value for key, value in clip.items() if key != "Frames"}
    return json_matrix(frames, str(path), "frame"), 1.0 / duration, extra


def frame_width(location: str) -> int | None:
    """The number of values per frame of the first readable clip (to pick a dataset card); when no clip is
    readable, the first clip's error (what is wrong with the input, not that no card fits it)."""
    first_error = None
    for path in input_files(location, SUFFIXES):
        try:
            return read_clip(path)[0].shape[1]
        except BadInputError as exc:
            first_error = first_error or exc
    if first_error is not None:
        raise first_error
    return None


def iter_episodes(location: str, card: DatasetCard) -> Iterator[Motion | BadInputError]:
    """One raw motion per clip file, or the BadInputError that file produced."""
    for path in input_files(location, SUFFIXES):
        try:
            matrix, fps, extra = read_clip(path)
            yield motion_from_frames(
                card,
                matrix,
                fps=fps,
                label=label_from_filename(path),
                provenance=Provenance(source_file=str(path), source_episode="0", params={"clip": extra}),
                where=str(path),
                vector_name="frame",
            )
        except BadInputError as exc:
            yield exc
