"""Loaders: reading motion sources. Dataset cards (``card.py``) say what a source's values mean; one module per
source format, each with ``FORMAT``, ``count_episodes`` and ``iter_episodes``, reads them; ``ingest.py`` stores them.

``iter_episodes(location, card)`` yields a raw Motion per episode, or the BadInputError that episode produced, so
that the caller decides whether a bad episode stops the ingest (the default) or is skipped (``--skip-bad``).
"""

from __future__ import annotations

from pathlib import Path
from types import ModuleType

from .. import lerobot_layout
from ..errors import BadInputError, XferError
from . import deepmimic, lerobot, rlds, saytap_csv
from .card import DatasetCard, cards_for_format, load_card

LOADERS: dict[str, ModuleType] = {module.FORMAT: module for module in (rlds, lerobot, saytap_csv, deepmimic)}


def loader_for(fmt: str) -> ModuleType:
    if fmt not in LOADERS:
        raise XferError(f"unknown format {fmt!r}; expected one of {', '.join(LOADERS)}")
    return LOADERS[fmt]


def detect_format(location: str) -> str:
    """The format of ``location`` from its path: an RLDS or LeRobot folder, ``.csv`` files, or JSON clips."""
    if location.startswith("gs://"):
        return "rlds"
    path = Path(location)
    if not path.exists():
        raise BadInputError(location, "no such file or directory")
    if path.is_dir():
        if (path / "dataset_info.json").exists() or (path / "features.json").exists():
            return "rlds"
        if lerobot_layout.is_dataset(path):
            return "lerobot"
        suffixes = {p.suffix.lower() for p in path.iterdir() if p.is_file()}
    else:
        suffixes = {path.suffix.lower()}
    if ".csv" in suffixes:
        return "saytap-csv"
    if suffixes & set(deepmimic.SUFFIXES):
        return "deepmimic"
    raise BadInputError(location, f"cannot tell the format from the path; pass --format {', '.join(LOADERS)}")


def _frame_width(fmt: str, location: str) -> int | None:
    if fmt == "deepmimic":
        return deepmimic.frame_width(location)
    first = saytap_csv.input_files(location, saytap_csv.SUFFIXES)[0]
    line = next((line for line in first.read_text().splitlines() if line.strip()), "")
    return len(line.split(",")) if line else None


def _lerobot_width(card: DatasetCard, root: Path, info: dict) -> int | None:
    """Values per frame of the card's LeRobot features in this dataset (None: one of them is missing)."""
    if any(name not in info["features"] for name in card.lerobot.features):
        return None
    return sum(lerobot_layout.feature_width(root, info, name) for name in card.lerobot.features)


def pick_card(fmt: str, location: str) -> DatasetCard:
    """The dataset card for an input: the card an exported LeRobot dataset carries, else the only shipped card for
    its format, else by RLDS name or values per frame."""
    own_card = Path(location) / lerobot.CARD_FILE
    if fmt == "lerobot" and own_card.is_file():
        return load_card(str(own_card))
    candidates = cards_for_format(fmt)
    if len(candidates) == 1:
        return candidates[0]  # the loader reports any mismatch per episode, naming the file
    if fmt == "rlds":
        name = rlds.open_builder(location).info.name
        matches = [card for card in candidates if card.rlds.dataset_name == name]
        what = f"RLDS dataset {name!r}"
    elif fmt == "lerobot":
        info = lerobot_layout.read_info(Path(location))
        matches = [card for card in candidates if _lerobot_width(card, Path(location), info) == card.frame_width]
        what = f"LeRobot features {', '.join(info['features'])}"
    else:
        width = _frame_width(fmt, location)
        matches = [card for card in candidates if card.frame_width == width]
        what = f"{fmt} frames of {width} values"
    if len(matches) != 1:
        known = ", ".join(f"{card.name} ({card.frame_width} values)" for card in candidates) or "none"
        raise XferError(f"{location}: no single dataset card fits {what}; pass --dataset (cards for {fmt}: {known})")
    return matches[0]
