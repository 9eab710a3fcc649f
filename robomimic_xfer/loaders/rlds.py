"""RLDS datasets (Open X-Embodiment) through tensorflow-datasets, local or ``gs://``.

The builder (``tfds.builder_from_directory``) gives the splits, shards and serialized feature spec; each episode
record is parsed for just the dataset card's fields, all steps at once. Shards are read one at a time so that a
corrupt shard is named and, with ``--skip-bad``, the others still load. TensorFlow is imported here only.
"""

from __future__ import annotations

import os
from collections.abc import Iterator

import numpy as np

from .card import DatasetCard
from ..errors import BadInputError
from ..inside import path_inside
from ..quiet_tensorflow import quiet_tensorflow
from ..motion import Motion, Provenance
from .frames import motion_from_frames

FORMAT = "rlds"


def _tfds():
    quiet_tensorflow()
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


def _parse_spec(builder, card: DatasetCard, location: str) -> dict:
    """``tf.io`` parsing specs for just the card's keys, from the dataset's own serialized feature info."""
    tf, _ = _tfds()
    info = builder.info.features.get_serialized_info()
    spec = {}
    for key in filter(None, (card.rlds.frame_vector, card.rlds.label, card.rlds.source_file)):
        try:
            tensor = _lookup(info, key)
        except (KeyError, TypeError):
            top = ", ".join(sorted(info))
            raise BadInputError(location, f"field {key!r} (card {card.name}) not in the dataset's features (top level: {top})") from None
        dtype = tensor.tf_dtype
        sequence = bool(tensor.shape) and tensor.shape[0] is None
        spec[key] = (tf.io.VarLenFeature(dtype) if sequence else tf.io.FixedLenFeature(tensor.shape, dtype), tensor.shape)
    return spec


def _parser(spec: dict):
    tf, _ = _tfds()
    features = {key: feature for key, (feature, _) in spec.items()}

    def parse(serialized):
        parsed = tf.io.parse_single_example(serialized, features)
        return {key: tf.sparse.to_dense(v) if isinstance(v, tf.sparse.SparseTensor) else v for key, v in parsed.items()}

    return parse


def _text(value) -> str:
    value = np.asarray(value).reshape(-1)
    if not value.size:
        return ""
    return value[0].decode() if isinstance(value[0], bytes) else str(value[0])


def iter_episodes(location: str, card: DatasetCard) -> Iterator[Motion | BadInputError]:
    """One raw motion per episode, in split and shard order, or the BadInputError an episode or shard produced.

    Only the card's fields are parsed, each episode's steps at once: never step by step, images never decoded.
    """
    tf, _ = _tfds()
    builder = open_builder(location)
    spec = _parse_spec(builder, card, location)
    parse = _parser(spec)
    for split_name, split in builder.info.splits.items():
        index = 0
        for instruction in split.file_instructions:
            shard = path_inside(location, os.fspath(instruction.filename), os.path.join(location, "dataset_info.json"),
                                f"a shard of split {split_name!r}", "RLDS dataset folder")
            try:
                for episode in tf.data.TFRecordDataset(shard).map(parse).as_numpy_iterator():
                    where = f"{shard}, episode {index} of split {split_name}"
                    yield _episode_motion(episode, spec, card, shard, where, f"{split_name}/{index}")
                    index += 1
            except tf.errors.OpError as exc:
                yield BadInputError(shard, f"corrupt or truncated tfrecord shard after {index} episodes ({exc.message.splitlines()[0]})")


def _episode_motion(episode: dict, spec: dict, card: DatasetCard, shard: str, where: str, episode_key: str):
    keys = card.rlds
    frame_shape = spec[keys.frame_vector][1]
    try:
        return motion_from_frames(
            card,
            episode[keys.frame_vector].reshape(-1, *frame_shape[1:]),
            fps=card.fps or 50.0,
            label=(_text(episode[keys.label]) if keys.label else "") or f"episode {episode_key}",
            provenance=Provenance(
                source_file=shard,
                source_episode=episode_key,
                params={"rlds_file_path": _text(episode[keys.source_file])} if keys.source_file else {},
            ),
            where=where,
            vector_name=keys.frame_vector,
        )
    except BadInputError as exc:
        return exc
