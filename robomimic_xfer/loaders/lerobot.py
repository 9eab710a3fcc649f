"""LeRobot datasets (Hugging Face ``LeRobotDataset``, v2.x and v3.0), from a local folder.

The card's ``lerobot.features`` are concatenated, per frame, into the frame vector the card's ``frame`` slices;
the episode's task string is the motion's label and the dataset's ``fps`` its frame rate. An exported dataset
(``xfer export --format lerobot``) carries its own card, ``meta/robomimic_xfer_card.yaml``.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np

from .. import lerobot_layout as layout
from .card import DatasetCard
from ..errors import BadInputError
from ..motion import Motion, Provenance
from .frames import motion_from_frames

FORMAT = "lerobot"
CARD_FILE = "meta/robomimic_xfer_card.yaml"  # the card an exported dataset carries


def count_episodes(location: str) -> int:
    return layout.count_episodes(Path(location))


def iter_episodes(location: str, card: DatasetCard) -> Iterator[Motion | BadInputError]:
    """One raw motion per episode, in episode order, or the BadInputError that episode produced."""
    root = Path(location)
    features = card.lerobot.features
    fps = float(layout.read_info(root)["fps"])
    for number, episode in enumerate(layout.iter_episodes(root, features)):
        if isinstance(episode, BadInputError):
            yield episode
            continue
        where = f"{root}, episode {number}"
        try:
            yield motion_from_frames(
                card,
                np.hstack([episode.columns[name] for name in features]),
                fps=fps,
                label=episode.task or f"episode {number}",
                provenance=Provenance(source_file=str(root), source_episode=str(number)),
                where=where,
                vector_name="+".join(features),
            )
        except BadInputError as exc:
            yield exc
