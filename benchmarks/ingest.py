"""Ingest throughput against tensorflow-datasets' raw read of the same RLDS data, measured side by side.

For each dataset (the bundled sample, and a SayTap-sized RLDS of 20 episodes x ~1,150 steps built by tiling the
sample's real steps), it alternates, ``--repeats`` times: a raw tfds read (``builder.as_dataset``, every field
decoded, steps batched, to numpy); the ingest's own read without storing (card fields parsed, validated, converted);
and a full ``ingest`` into a fresh store. It reports medians and their ratios.
It also times the whole ``xfer ingest`` command (process start and TensorFlow import included) on the SayTap-sized set.

Usage: ``python benchmarks/ingest.py [--repeats 5]``. Figures go in docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from robomimic_xfer.loaders.card import load_card
from robomimic_xfer.loaders.ingest import SAMPLE_LOCATION, ingest
from robomimic_xfer.loaders import rlds
from robomimic_xfer.store import MotionStore

ROOT = Path(__file__).resolve().parents[1]
FEATURES = ROOT.parent / "shared" / "data" / "saytap_oxe_metadata" / "1.0.0" / "features.json"


def raw_read(location: Path) -> int:
    """tfds' own read of every episode, every field decoded, steps batched as the ingest batches them, to numpy."""
    _, tfds = rlds._tfds()
    builder = tfds.builder_from_directory(str(location))
    steps = 0
    for episode in builder.as_dataset(split="train"):
        for batch in episode["steps"].batch(4096).as_numpy_iterator():
            steps += len(batch["observation"]["state"])
    return steps


def parse_only(location: Path) -> int:
    """The ingest's own read (card fields parsed, validated, converted to motions) without storing anything."""
    return sum(motion.num_frames for motion in rlds.iter_episodes(str(location), load_card("utokyo_saytap")))


def saytap_sized(workdir: Path, episodes: int = 20, steps: int = 1150) -> Path:
    """An RLDS set the size of SayTap, its steps tiled from the sample's real episodes."""
    spec = importlib.util.spec_from_file_location("build_sample", ROOT / "datasets" / "build_saytap_sample.py")
    builder = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(builder)
    motions = list(ingest(None, MotionStore(workdir / "seed-store")).added)
    store = MotionStore(workdir / "seed-store")
    sources = [store.load(motion_id) for motion_id in motions]
    excerpts = workdir / "tiled"
    excerpts.mkdir()
    names = {}
    for index in range(episodes):
        motion = sources[index % len(sources)]
        state = np.hstack(
            [
                motion.field("base_lin_vel"),
                motion.field("base_ang_vel"),
                motion.field("joint_pos") - np.array([0.0, 0.8, -1.7] * 4),
                motion.field("joint_vel"),
            ]
        )
        tiled = np.resize(state, (steps + index, 30))  # lengths differ so every episode is distinct
        name = f"episode_{index:02d}.csv"
        np.savetxt(excerpts / name, tiled, delimiter=",", fmt="%.8e")
        names[name] = f"{motion.label} (tiled {index})"
    return builder.build(excerpts, FEATURES, workdir / "saytap_sized", names)


def timed(function, *args) -> float:
    start = time.perf_counter()
    function(*args)
    return time.perf_counter() - start


def compare(name: str, location: Path, workdir: Path, repeats: int) -> None:
    raw_read(location)  # warm caches and imports once for both
    raw, parsed, full = [], [], []
    for attempt in range(repeats):
        raw.append(timed(raw_read, location))
        parsed.append(timed(parse_only, location))
        store_dir = workdir / f"store-{name}-{attempt}"
        full.append(timed(lambda: ingest(str(location), MotionStore(store_dir))))
        shutil.rmtree(store_dir)
    steps = raw_read(location)
    raw_s, parsed_s, full_s = (statistics.median(times) for times in (raw, parsed, full))
    print(
        f"| {name} | {steps:,} | {raw_s:.3f} | {parsed_s:.3f} | {full_s:.3f} | {full_s / raw_s:.2f} "
        f"| {full_s / parsed_s:.2f} | {steps / full_s:,.0f} |",
        flush=True,
    )


def cli_wall_time(location: Path, workdir: Path) -> float:
    env = dict(os.environ, XFER_STORE=str(workdir / "cli-store"))
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "robomimic_xfer", "ingest", "--from", str(location)], env=env, check=True, capture_output=True)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    with tempfile.TemporaryDirectory() as tmp:
        workdir = Path(tmp)
        large = saytap_sized(workdir)
        print(
            "| dataset | steps | tfds raw read (s) | xfer read, no store (s) | xfer ingest (s) "
            "| ingest / raw read | ingest / xfer read | steps/s ingested |"
        )
        print("|---|---|---|---|---|---|---|---|")
        compare("bundled sample", SAMPLE_LOCATION, workdir, args.repeats)
        compare("SayTap-sized (20 episodes)", large, workdir, args.repeats)
        print(f"`xfer ingest` command on the SayTap-sized set, wall time with start-up: {cli_wall_time(large, workdir):.2f} s")


if __name__ == "__main__":
    main()
