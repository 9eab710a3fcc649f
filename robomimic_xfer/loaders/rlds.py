"""RLDS datasets (Open X-Embodiment) through tensorflow-datasets, local or ``gs://``.

Shards are read one at a time so that a corrupt shard is named and, with ``--skip-bad``, the others still load.
Each episode's steps are decoded as one batch, never step by step. TensorFlow is imported here only.
"""

from __future__ import annotations

import os
from collections.abc import Iterator

import numpy as np

from ..dataset_card import DatasetCard
from ..errors import BadInputError
from ..motion import Motion, Provenance
from .frames import motion_from_frames

FORMAT = "rlds"
MAX_STEPS_PER_EPISODE = 10_000_000


def _tfds():
    os.environ.setdefault("TF_CPP_MIN_LOG_LEVEL", "3")
    os.environ.setdefault("TF_ENABLE_ONEDNN_OPTS", "0")  # silences a start-up notice; we only decode records
    import tensorflow as tf
    import tensorflow_datasets as tfds

    tf.get_logger().setLevel("ERROR")
    return tf, tfds


def open_builder(location: str):
    """``tfds.builder_from_directory(location)``, with a clear error when it is not an RLDS directory."""
    _, tfds = _tfds()
    if not location.startswith("gs://") and not os.path.isdir(location):
        raise BadInputError(location, "no such RLDS directory (expected a folder holding dataset_info.json and features.json)")
    try:
        return tfds.builder_from_directory(location)
    except Exception as exc:  # tfds raises many kinds; all mean "not a readable dataset here"
        raise BadInputError(location, f"not a readable RLDS dataset directory ({type(exc).__name__}: {exc})") from exc


def count_episodes(location: str) -> int:
    builder = open_builder(location)
    return sum(split.num_examples for split in builder.info.splits.values())


def _lookup(tree, key: str):
    node = tree
    for part in key.split("/"):
        node = node[part]
    return node


def _check_keys(builder, card: DatasetCard, location: str) -> None:
    features = builder.info.features
    keys = [card.rlds.frame_vector, card.rlds.label, card.rlds.source_file]
    for key in filter(None, keys):
        try:
            _lookup(features, key)
        except KeyError:
            top = ", ".join(sorted(features.keys()))
            raise BadInputError(location, f"field {key!r} (card {card.name}) not in the dataset's features (top level: {top})") from None


def _skip_images(features) -> dict:
    """Decoders that leave every image feature undecoded (locomotion data carries dummy images)."""
    decoders = {}
    for name, feature in features.items():
        inner = getattr(feature, "feature", feature)
        if hasattr(inner, "items"):
            nested = _skip_images(inner)
            if nested:
                decoders[name] = nested
        elif type(inner).__name__ == "Image":
            decoders[name] = _tfds()[1].decode.SkipDecoding()
    return decoders


def _text(value) -> str:
    value = value.numpy() if hasattr(value, "numpy") else value
    if isinstance(value, np.ndarray):
        value = value.reshape(-1)[0] if value.size else b""
    return value.decode() if isinstance(value, bytes) else str(value)


def iter_episodes(location: str, card: DatasetCard) -> Iterator[Motion | BadInputError]:
    """One raw motion per episode, in split and shard order, or the BadInputError an episode or shard produced."""
    tf, tfds = _tfds()
    builder = open_builder(location)
    _check_keys(builder, card, location)
    features = builder.info.features
    decoders = _skip_images(features)
    steps_key = card.rlds.frame_vector.split("/")[0]
    for split_name, split in builder.info.splits.items():
        index = 0
        for instruction in split.file_instructions:
            shard = os.fspath(instruction.filename)
            records = tf.data.TFRecordDataset(shard)
            try:
                for serialized in records:
                    where = f"{shard}, episode {index} of split {split_name}"
                    index += 1
                    episode = features.deserialize_example(serialized, decoders=decoders)
                    yield _episode_motion(episode, steps_key, card, shard, where, split_name, index - 1)
            except tf.errors.OpError as exc:
                yield BadInputError(shard, f"corrupt or truncated tfrecord shard after {index} episodes ({exc.message.splitlines()[0]})")


def _episode_motion(episode, steps_key: str, card: DatasetCard, shard: str, where: str, split: str, index: int):
    try:
        batch = next(iter(episode[steps_key].batch(MAX_STEPS_PER_EPISODE)), None)
        if batch is None:
            raise BadInputError(where, "empty episode: 0 steps, expected at least 1")
        tree = {steps_key: batch, **{k: v for k, v in episode.items() if k != steps_key}}
        label = _text(_lookup(tree, card.rlds.label)) if card.rlds.label else ""
        params = {"rlds_file_path": _text(_lookup(tree, card.rlds.source_file))} if card.rlds.source_file else {}
        return motion_from_frames(
            card,
            _lookup(tree, card.rlds.frame_vector).numpy(),
            fps=card.fps or 50.0,
            label=label or f"episode {index}",
            provenance=Provenance(source_file=shard, source_episode=f"{split}/{index}", params=params),
            where=where,
            vector_name=card.rlds.frame_vector,
        )
    except BadInputError as exc:
        return exc
