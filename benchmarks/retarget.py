"""Retargeting throughput, frames per second of each method, measured side by side in one process.

The source is the bundled sample's "trot forward slowly", processed, tiled to ``--frames`` frames (default 1,000).
Timed: the method itself (``mask_retarget`` or ``ik_retarget``, forward and inverse kinematics included), the
reference checks, and the open-loop playback on the target that the quality summary runs. Repeats alternate
methods; medians are reported. Goal: ik retargets a 1,000-frame motion in under 1 s on one core.

Usage: ``python benchmarks/retarget.py [--frames 1000] [--repeats 5] [--robot solo8]``
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from robomimic_xfer.loaders.ingest import ingest
from robomimic_xfer.retarget.ik import ik_retarget
from robomimic_xfer.retarget.kinematics import LegKinematics
from robomimic_xfer.retarget.mask import mask_retarget
from robomimic_xfer.retarget.pipeline import open_loop_summary, processed_motion, retarget_motion
from robomimic_xfer.retarget.quality import reference_summary
from robomimic_xfer.robots import load_morphology
from robomimic_xfer.store import MotionStore


def tiled_source(frames: int):
    store = MotionStore(Path(tempfile.mkdtemp()) / "store")
    ingest(None, store)
    raw = store.catalog(stage="raw")
    processed = processed_motion(store, raw[raw["label"] == "trot forward slowly"]["motion_id"].iloc[0])
    tiled = processed.frames.iloc[np.resize(np.arange(len(processed.frames)), frames)].reset_index(drop=True)
    tiled["frame"] = np.arange(frames, dtype=np.int32)
    tiled["time"] = np.arange(frames) / processed.fps
    processed.frames = pd.DataFrame(tiled)
    return processed


def median_time(function, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--frames", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--robot", default="solo8")
    args = parser.parse_args()
    source = tiled_source(args.frames)
    go1, target = load_morphology("go1"), load_morphology(args.robot)
    result = retarget_motion(source, args.robot, "ik")  # warm caches (models, kinematics)
    kinematics = LegKinematics(target)
    steps = {
        "mask (method only)": lambda: mask_retarget(source, go1, target),
        "ik (method only)": lambda: ik_retarget(source, go1, target),
        "reference checks": lambda: reference_summary(target, kinematics, result.frames, result.fps),
        "open-loop playback on the target": lambda: open_loop_summary(result, args.robot),
    }
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}; "
          f"go1 -> {args.robot}, {args.frames} frames, median of {args.repeats}")
    print("| step | seconds | frames/s |")
    print("|---|---|---|")
    for name, function in steps.items():
        seconds = median_time(function, args.repeats)
        print(f"| {name} | {seconds:.3f} | {args.frames / seconds:,.0f} |", flush=True)


if __name__ == "__main__":
    main()
