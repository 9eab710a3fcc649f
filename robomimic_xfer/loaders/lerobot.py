"""LeRobot datasets (Hugging Face ``LeRobotDataset``, v2.x and v3.0), from a local folder.

The card's ``lerobot.features`` (numbers only) are concatenated, per frame, into the frame vector the card's
``frame`` slices; the episode's task string is the motion's label and the dataset's ``fps`` its frame rate, which
each episode's ``timestamp`` column must agree with. An exported dataset (``xfer export --format lerobot``)
carries its own card, ``meta/robomimic_xfer_card.yaml``.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np

from .. import lerobot_layout as layout
from .card import DatasetCard
from ..errors import BadInputError
from ..motion import Motion, Provenance
from ..strict_numbers import numeric_array
from .frames import check_fps, motion_from_frames

FORMAT = "lerobot"
CARD_FILE = "meta/robomimic_xfer_card.yaml"  # the card an exported dataset carries
TIMESTAMP = "timestamp"
TIMESTAMP_TOLERANCE = 0.01  # the timestamps' mean step may differ from 1 / fps by this fraction of it


def count_episodes(location: str) -> int:
    return layout.count_episodes(Path(location))


def iter_episodes(location: str, card: DatasetCard) -> Iterator[Motion | BadInputError]:
    """One raw motion per episode, in episode order, or the BadInputError that episode produced."""
    root = Path(location)
    features = card.lerobot.features
    fps = check_fps(float(layout.read_info(root)["fps"]), str(root / layout.INFO))
    for number, episode in enumerate(layout.iter_episodes(root, list(dict.fromkeys([*features, TIMESTAMP])))):
        if isinstance(episode, BadInputError):
            yield episode
            continue
        where = f"{root}, episode {number}"
        try:
            _check_timestamps(episode.columns[TIMESTAMP][:, 0], fps, where)
            yield motion_from_frames(
                card,
                np.hstack([numeric_array(episode.columns[name], where, name) for name in features]),
                fps=fps,
                label=episode.task or f"episode {number}",
                provenance=Provenance(source_file=str(root), source_episode=str(number)),
                where=where,
                vector_name="+".join(features),
            )
        except BadInputError as exc:
            yield exc


def _check_timestamps(timestamps: np.ndarray, fps: float, where: str) -> None:
    """Refuse an episode whose timestamps advance at another rate than ``fps`` says (it would play at the wrong speed)."""
    timestamps = numeric_array(timestamps, where, TIMESTAMP).astype(np.float64)
    if len(timestamps) < 2:
        return
    step = (timestamps[-1] - timestamps[0]) / (len(timestamps) - 1)
    if not abs(step * fps - 1.0) <= TIMESTAMP_TOLERANCE:
        raise BadInputError(where, f"timestamps advance {step:g} s a frame, but fps {fps:g} means {1.0 / fps:g} s; "
                            f"expected them to agree within {TIMESTAMP_TOLERANCE:.0%}")
