"""The LeRobot dataset layout (Hugging Face ``LeRobotDataset``), read in versions 2.x and 3.0 and written in both.

Only numeric per-frame features are handled (no images or videos). The layouts, as LeRobot defines them::

    v2.x: meta/info.json, meta/episodes.jsonl, meta/tasks.jsonl, meta/stats.json or episodes_stats.jsonl,
          data/chunk-{episode_chunk:03d}/episode_{episode_index:06d}.parquet   (one file per episode)
    v3.0: meta/info.json, meta/episodes/chunk-000/file-000.parquet, meta/tasks.parquet, meta/stats.json,
          data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet           (many episodes per file)

Every frame row carries ``timestamp``, ``frame_index``, ``episode_index``, ``index`` and ``task_index``.
A dataset is written into a hidden folder beside its target and renamed into place when complete.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import uuid
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from .atomic import naming_the_file
from .errors import BadInputError, XferError
from .inside import path_inside
from .strict_numbers import json_number, json_whole_number, numeric_array, parse_json

INFO = "meta/info.json"
READABLE_VERSIONS = ("v2.0", "v2.1", "v3.0")
WRITABLE_VERSIONS = ("v3.0", "v2.1")  # the first is the default
CHUNK_SIZE = 1000  # files per chunk folder, LeRobot's default
FILE_ROWS = 1_000_000  # v3.0: a data file is closed once it holds this many frames
INDEX_FEATURES = {
    "timestamp": {"dtype": "float32", "shape": [1], "names": None},
    "frame_index": {"dtype": "int64", "shape": [1], "names": None},
    "episode_index": {"dtype": "int64", "shape": [1], "names": None},
    "index": {"dtype": "int64", "shape": [1], "names": None},
    "task_index": {"dtype": "int64", "shape": [1], "names": None},
}


@dataclass(frozen=True)
class Feature:
    """A per-frame feature: numpy dtype name and its values per frame, with optional names for them."""

    dtype: str
    width: int
    names: list[str] | None = None

    def info(self) -> dict:
        return {"dtype": self.dtype, "shape": [self.width], "names": self.names}


@dataclass(frozen=True)
class Episode:
    """One episode: its task string and (frames, width) arrays per feature."""

    task: str
    columns: dict[str, np.ndarray]

    @property
    def length(self) -> int:
        return len(next(iter(self.columns.values())))


# --- reading ---


def is_dataset(path: Path) -> bool:
    return (path / INFO).is_file()


def read_info(root: Path) -> dict:
    """``meta/info.json``, checked for a version this module reads, for features and data_path, and for an fps
    that is a number (``strict_numbers``; its range is the loader's)."""
    path = root / INFO
    if not path.is_file():
        raise BadInputError(str(root), f"not a LeRobot dataset: no {INFO}")
    try:
        info = parse_json(path.read_text(), str(path))
    except UnicodeDecodeError as exc:
        raise BadInputError(str(path), f"not valid JSON ({exc})") from exc
    if not isinstance(info, dict):
        raise BadInputError(str(path), "expected a JSON object")
    version = info.get("codebase_version")
    if version not in READABLE_VERSIONS:
        raise BadInputError(str(path), f"codebase_version {version!r}, expected one of {', '.join(READABLE_VERSIONS)}")
    for key, kind in (("features", dict), ("data_path", str)):
        if not isinstance(info.get(key), kind):
            raise BadInputError(str(path), f"{key!r} missing or of the wrong type")
    json_number(info.get("fps"), str(path), "fps")
    return info


def feature_width(root: Path, info: dict, name: str) -> int:
    """Values per frame of the feature ``name`` of ``info`` (read from ``root``): the product of its ``shape``, a
    list of whole numbers of at least 1 (none or empty: one value)."""
    feature = info["features"][name]
    shape = (feature.get("shape") or [1]) if isinstance(feature, dict) else None
    if not isinstance(shape, list):
        raise BadInputError(str(root / INFO), f"features.{name} has no shape list, expected e.g. {{\"shape\": [30]}}")
    sizes = [json_whole_number(size, str(root / INFO), f"features.{name}.shape") for size in shape]
    if min(sizes) < 1:
        raise BadInputError(str(root / INFO), f"features.{name}.shape is {shape}, expected sizes of at least 1")
    return math.prod(sizes)


def _episodes_table(root: Path, info: dict) -> pd.DataFrame:
    """One row per episode, sorted by ``episode_index``: ``tasks``, ``length`` and (v3.0) where its rows are."""
    if info["codebase_version"] == "v3.0":
        files = sorted((root / "meta" / "episodes").glob("*/*.parquet"))
        if not files:
            raise BadInputError(str(root / "meta" / "episodes"), "no episode metadata (chunk-*/file-*.parquet)")
        table = pd.concat([_parquet(path, str(path)).to_pandas() for path in files], ignore_index=True)
    else:
        path = root / "meta" / "episodes.jsonl"
        if not path.is_file():
            raise BadInputError(str(root), "no meta/episodes.jsonl")
        table = pd.DataFrame([parse_json(line, f"{path}, line {number}")
                              for number, line in enumerate(path.read_text().splitlines(), start=1) if line.strip()])
    needed = ("episode_index", "tasks", "length") + (("data/chunk_index", "data/file_index") if info["codebase_version"] == "v3.0" else ())
    missing = [key for key in needed if key not in table]
    if missing:
        raise BadInputError(str(root / "meta"), f"episode metadata lacks {', '.join(missing)}")
    for key in (key for key in needed if key != "tasks"):
        numeric_array(table[key].to_numpy(), str(root / "meta"), f"episode metadata {key}", whole=True)
    return table.sort_values("episode_index", kind="stable").reset_index(drop=True)


def count_episodes(root: Path) -> int:
    return len(_episodes_table(root, read_info(root)))


def _data_file(root: Path, info: dict, row: pd.Series) -> Path:
    """The episode's data file from ``data_path``; one outside the dataset folder is refused."""
    chunk_size = json_whole_number(info.get("chunks_size") or CHUNK_SIZE, str(root / INFO), "chunks_size")
    index = int(row["episode_index"])
    try:
        if info["codebase_version"] == "v3.0":
            relative = info["data_path"].format(chunk_index=int(row["data/chunk_index"]), file_index=int(row["data/file_index"]))
        else:
            relative = info["data_path"].format(episode_chunk=index // chunk_size, episode_index=index)
    except (KeyError, IndexError, ValueError) as exc:
        raise BadInputError(str(root / INFO), f"data_path {info['data_path']!r} cannot be filled in ({exc!r})") from None
    return path_inside(root, root / relative, str(root / INFO), f"data_path {info['data_path']!r}", "dataset folder")


def _column(table: pa.Table, name: str, width: int, where: str) -> np.ndarray:
    """(rows, width) values of one feature column; a row of another width is a ragged-episode error."""
    column = table.column(name).combine_chunks()
    if pa.types.is_list(column.type) or pa.types.is_fixed_size_list(column.type) or pa.types.is_large_list(column.type):
        lengths = pc.list_value_length(column).to_numpy(zero_copy_only=False)
        wrong = np.flatnonzero(lengths != width)
        if wrong.size:
            raise BadInputError(where, f"frame {int(wrong[0])}: {name} has {int(lengths[wrong[0]])} values, expected {width} (ragged episode)")
        return pc.list_flatten(column).to_numpy(zero_copy_only=False).reshape(len(column), width)
    if width != 1:
        raise BadInputError(where, f"{name} holds one value per frame, expected {width}")
    return column.to_numpy(zero_copy_only=False).reshape(-1, 1)


def iter_episodes(root: Path, features: list[str]) -> Iterator[Episode | BadInputError]:
    """Each episode's task and ``features`` (in episode order), or the BadInputError that episode produced."""
    info = read_info(root)
    known = info["features"]
    absent = [name for name in features if name not in known]
    if absent:
        raise BadInputError(str(root / INFO), f"feature(s) {', '.join(absent)} not in the dataset (it has {', '.join(known)})")
    widths = {name: feature_width(root, info, name) for name in features}
    tasks = _task_names(root, info)
    cache: dict[Path, pa.Table] = {}
    for _, row in _episodes_table(root, info).iterrows():
        index = int(row["episode_index"])
        path = _data_file(root, info, row)
        where = f"{path}, episode {index}"
        try:
            if path not in cache:
                if not path.is_file():
                    raise BadInputError(where, "data file missing")
                cache = {path: _parquet(path, where)}  # episodes of a file are consecutive: keep one file in memory
            table = cache[path]
            absent = [name for name in ("episode_index", "frame_index", "task_index", *features) if name not in table.column_names]
            if absent:
                raise BadInputError(where, f"data file lacks column(s) {', '.join(absent)}")
            table = table.filter(pc.equal(table.column("episode_index"), index))
            frame_index = table.column("frame_index").to_numpy()
            order = np.argsort(frame_index, kind="stable")
            if not np.array_equal(frame_index[order], np.arange(len(order))) or len(order) != int(row["length"]):
                raise BadInputError(where, f"{len(order)} frames with frame_index {_span(frame_index)}, expected "
                                    f"{int(row['length'])} frames 0..{int(row['length']) - 1} (ragged episode)")
            columns = {name: _column(table, name, widths[name], where)[order] for name in features}
            episode_tasks = list(row["tasks"]) if row["tasks"] is not None else []
            task = episode_tasks[0] if episode_tasks else tasks.get(int(table.column("task_index")[0].as_py()), "")
            yield Episode(task=str(task), columns=columns)
        except BadInputError as exc:
            yield exc


def _span(values: np.ndarray) -> str:
    return f"{int(values.min())}..{int(values.max())}" if len(values) else "none"


def _task_names(root: Path, info: dict) -> dict[int, str]:
    if info["codebase_version"] == "v3.0":
        path = root / "meta" / "tasks.parquet"
        if not path.is_file():
            return {}
        frame = _parquet(path, str(path)).to_pandas()
        return {int(index): str(task) for task, index in zip(frame.index, frame["task_index"])}
    path = root / "meta" / "tasks.jsonl"
    lines = path.read_text().splitlines() if path.is_file() else []
    names = {}
    for number, line in enumerate(lines, start=1):
        if line.strip():
            entry = parse_json(line, f"{path}, line {number}")
            names[int(entry["task_index"])] = str(entry["task"])
    return names


def _parquet(path: Path, where: str) -> pa.Table:
    """The Parquet file ``path``; one that is not Parquet (or is torn) is an error naming ``where``."""
    try:
        return pq.read_table(path)
    except (pa.ArrowException, OSError) as exc:
        raise BadInputError(where, f"not a readable Parquet file ({exc})") from exc


# --- writing ---


def check_new_folder(root: Path, version: str = WRITABLE_VERSIONS[0]) -> None:
    """Refuse, before any work, a target that holds something or a version this module does not write."""
    if version not in WRITABLE_VERSIONS:
        raise XferError(f"LeRobot version {version!r}: expected one of {', '.join(WRITABLE_VERSIONS)}")
    if root.exists() and (not root.is_dir() or any(root.iterdir())):
        raise XferError(f"{root}: exists and is not an empty folder; pick a new output folder")


def write_dataset(root: Path, *, fps: float, robot_type: str, features: dict[str, Feature], episodes: Iterable[Episode],
                  version: str = WRITABLE_VERSIONS[0], extra_files: dict[str, str] | None = None) -> int:
    """Write ``episodes`` as a LeRobot dataset at ``root`` (a missing or empty folder); returns the episode count.

    ``extra_files`` maps paths inside the dataset to text (a README, a dataset card). The dataset is built in a
    hidden folder beside ``root`` and renamed into place, so ``root`` is either complete or untouched.
    """
    check_new_folder(root, version)
    episodes = list(episodes)
    if not episodes:
        raise XferError(f"{root}: nothing to write (no episodes)")
    for number, episode in enumerate(episodes):
        if set(episode.columns) != set(features):
            raise XferError(f"episode {number}: features {sorted(episode.columns)}, expected {sorted(features)}")
    root.parent.mkdir(parents=True, exist_ok=True)
    staging = root.parent / f".{root.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp"
    try:
        staging.mkdir()
        tasks = list(dict.fromkeys(episode.task for episode in episodes))
        frames = [_frame_table(episode, features, number, start, fps, tasks.index(episode.task))
                  for number, (episode, start) in enumerate(zip(episodes, np.cumsum([0] + [e.length for e in episodes])))]
        (_write_v3 if version == "v3.0" else _write_v2)(staging, frames, episodes, tasks, features)
        info = {
            "codebase_version": version, "robot_type": robot_type, "total_episodes": len(episodes),
            "total_frames": int(sum(e.length for e in episodes)), "total_tasks": len(tasks), "chunks_size": CHUNK_SIZE,
            "fps": int(fps) if float(fps).is_integer() else float(fps), "splits": {"train": f"0:{len(episodes)}"},
            "data_path": _DATA_PATHS[version], "video_path": None,
            "features": {**{name: feature.info() for name, feature in features.items()}, **INDEX_FEATURES},
        }
        if version == "v3.0":
            info |= {"data_files_size_in_mb": 100, "video_files_size_in_mb": 200}
        else:
            info |= {"total_chunks": (len(episodes) - 1) // CHUNK_SIZE + 1, "total_videos": 0}
        _write_text(staging / INFO, json.dumps(info, indent=4))
        _write_text(staging / "meta" / "stats.json", json.dumps(_stats(pa.concat_tables(frames), features)))
        for relative, text in (extra_files or {}).items():
            _write_text(staging / relative, text)
        if root.exists():
            root.rmdir()
        staging.rename(root)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return len(episodes)


_DATA_PATHS = {
    "v3.0": "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet",
    "v2.1": "data/chunk-{episode_chunk:03d}/episode_{episode_index:06d}.parquet",
}


def _write_text(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with naming_the_file(path):
        path.write_text(text + ("" if text.endswith("\n") else "\n"))


def _write_table(table: pa.Table, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with naming_the_file(path):
        pq.write_table(table, path)


def _frame_table(episode: Episode, features: dict[str, Feature], number: int, start: int, fps: float, task_index: int) -> pa.Table:
    n = episode.length
    columns = {}
    for name, feature in features.items():
        values = np.asarray(episode.columns[name]).reshape(n, feature.width).astype(feature.dtype)
        columns[name] = pa.FixedSizeListArray.from_arrays(pa.array(values.reshape(-1)), feature.width)
    columns |= {
        "timestamp": pa.array((np.arange(n) / fps).astype(np.float32)),
        "frame_index": pa.array(np.arange(n, dtype=np.int64)),
        "episode_index": pa.array(np.full(n, number, dtype=np.int64)),
        "index": pa.array(np.arange(start, start + n, dtype=np.int64)),
        "task_index": pa.array(np.full(n, task_index, dtype=np.int64)),
    }
    return pa.table(columns)


def _stats(table: pa.Table, features: dict[str, Feature]) -> dict:
    """LeRobot's per-feature statistics over ``table``'s frames: min, max, mean, std and count."""
    stats = {}
    for name in [*features, "timestamp", "frame_index", "episode_index", "index", "task_index"]:
        width = features[name].width if name in features else 1
        values = _column(table, name, width, name).astype(np.float64)
        stats[name] = {"min": values.min(0).tolist(), "max": values.max(0).tolist(), "mean": values.mean(0).tolist(),
                       "std": values.std(0).tolist(), "count": [len(values)]}
    return stats


def _write_v3(root: Path, frames: list[pa.Table], episodes: list[Episode], tasks: list[str], features: dict[str, Feature]) -> None:
    rows, file_index, file_rows, pending = [], 0, 0, []

    def flush() -> None:
        path = root / _DATA_PATHS["v3.0"].format(chunk_index=file_index // CHUNK_SIZE, file_index=file_index % CHUNK_SIZE)
        _write_table(pa.concat_tables(pending), path)

    start = 0
    for number, (episode, table) in enumerate(zip(episodes, frames)):
        if pending and file_rows + len(table) > FILE_ROWS:
            flush()
            file_index, file_rows, pending = file_index + 1, 0, []
        pending.append(table)
        file_rows += len(table)
        row = {
            "episode_index": number, "tasks": [episode.task], "length": episode.length,
            "data/chunk_index": file_index // CHUNK_SIZE, "data/file_index": file_index % CHUNK_SIZE,
            "dataset_from_index": start, "dataset_to_index": start + episode.length,
            "meta/episodes/chunk_index": 0, "meta/episodes/file_index": 0,
        }
        for name, values in _stats(table, features).items():
            row |= {f"stats/{name}/{stat}": value for stat, value in values.items()}
        rows.append(row)
        start += episode.length
    flush()
    meta = root / "meta"
    _write_table(pa.Table.from_pylist(rows), meta / "episodes" / "chunk-000" / "file-000.parquet")
    with naming_the_file(meta / "tasks.parquet"):
        pd.DataFrame({"task_index": range(len(tasks))}, index=pd.Index(tasks, name="task")).to_parquet(meta / "tasks.parquet")


def _write_v2(root: Path, frames: list[pa.Table], episodes: list[Episode], tasks: list[str], features: dict[str, Feature]) -> None:
    episode_lines, stats_lines = [], []
    for number, (episode, table) in enumerate(zip(episodes, frames)):
        path = root / _DATA_PATHS["v2.1"].format(episode_chunk=number // CHUNK_SIZE, episode_index=number)
        _write_table(table, path)
        episode_lines.append(json.dumps({"episode_index": number, "tasks": [episode.task], "length": episode.length}))
        stats_lines.append(json.dumps({"episode_index": number, "stats": _stats(table, features)}))
    _write_text(root / "meta" / "episodes.jsonl", "\n".join(episode_lines))
    _write_text(root / "meta" / "episodes_stats.jsonl", "\n".join(stats_lines))
    _write_text(root / "meta" / "tasks.jsonl", "\n".join(json.dumps({"task_index": i, "task": t}) for i, t in enumerate(tasks)))
