"""Leg order: the bundled SayTap library replayed on the Go1 with the dataset card's leg order and two wrong ones.

The card reads the twelve joints FL, FR, RL, RR. Unitree's SDK orders its motors FR, FL, RR, RL, so a reader that
took the SDK's order would swap left and right (``swapped``: the columns exchanged as they are); ``mirrored`` is the
true mirror image (the columns exchanged and the abduction angles negated), the motion a left-right confusion of the
robot itself would give. Each replay is the processing replay (``xfer process``'s gains and velocity targets, never
assisted: the gyro is the evidence), and is compared with the recorded base velocity and gyro as ``xfer process``
compares it (retarget/quality.py).
Deterministic: one run gives the table of docs/datasets.md ("Leg order").

Usage: ``python benchmarks/leg_order.py [--from DATASET]`` (default: the bundled sample)
"""

from __future__ import annotations

import argparse
import dataclasses
import tempfile
from pathlib import Path

from robomimic_xfer.canonical import MIRRORED_LEGS
from robomimic_xfer.loaders.ingest import ingest
from robomimic_xfer.retarget.process import process_motion
from robomimic_xfer.robots.mjcf import load_sim_model
from robomimic_xfer.store import MotionStore


def reordered(motion, negate_abduction: bool):
    """``motion`` with left and right legs exchanged (and, for a mirror image, the abduction angles negated)."""
    frames = motion.frames.copy()
    for column in [c for c in frames.columns if c.startswith("joint_")]:
        field, leg, role = column.rsplit("_", 2)
        frames[column] = motion.frames[f"{field}_{MIRRORED_LEGS[leg]}_{role}"] * (-1.0 if negate_abduction and role == "HAA" else 1.0)
    return dataclasses.replace(motion, frames=frames)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--from", dest="source", default=None, help="dataset to ingest (default: the bundled sample)")
    args = parser.parse_args()
    sim = load_sim_model("go1")
    with tempfile.TemporaryDirectory() as folder:
        store = MotionStore(Path(folder) / "store")
        ingest(args.source, store)
        print("| motion | leg order | roll-rate corr. | pitch-rate corr. | yaw-rate corr. | yaw rate rec. / sim. (rad/s) "
              "| lateral rec. / sim. (m/s), corr. | fell | flags |")
        print("|---|---|---|---|---|---|---|---|---|")
        for motion_id in store.catalog(stage="raw")["motion_id"]:
            raw = store.load(motion_id)
            for order, motion in (("card", raw), ("swapped", reordered(raw, False)), ("mirrored", reordered(raw, True))):
                q = process_motion(motion, sim, assist=False).quality  # the gyro is the evidence: no assist
                print(f"| {raw.label} | {order} | {q['roll_rate_correlation']:+.2f} | {q['pitch_rate_correlation']:+.2f} | "
                      f"{q['yaw_rate_correlation']:+.2f} | {q['recorded_yaw_rate']:+.3f} / {q['simulated_yaw_rate']:+.3f} | "
                      f"{q['recorded_lateral_mps']:+.3f} / {q['simulated_lateral_mps']:+.3f}, {q['lateral_correlation']:+.2f} | "
                      f"{'yes' if q['fell'] else '-'} | {', '.join(q['flags']) or '-'} |", flush=True)


if __name__ == "__main__":
    main()
