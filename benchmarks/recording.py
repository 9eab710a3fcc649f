"""What Rerun recording costs: training with and without the live ``training.rrd``, and writing a view.

Side by side in one run, alternating: ``xfer train``'s loop for ``--iterations`` with ``record`` on and off
(``--repeats`` pairs, ratio of medians), the cost of logging one iteration's line on its own, and ``record_motion`` (recording the Go1 -> Solo8 trot: one open-loop
rollout plus the URDFs, curves and markers) against the same open-loop rollout without recording.

Usage: ``python benchmarks/recording.py [--iterations 30] [--repeats 3]``
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import tempfile
import time
from pathlib import Path

from robomimic_xfer.evaluate.harness import evaluation_with_rollouts
from robomimic_xfer.evaluate.protocol import load_protocol
from robomimic_xfer.loaders.ingest import ingest
from robomimic_xfer.retarget.pipeline import retarget_many
from robomimic_xfer.sim.task import load_task
from robomimic_xfer.store import MotionStore
from robomimic_xfer.train.runner import TrainRequest, train
from robomimic_xfer.viz.recording import record_motion
from robomimic_xfer.viz.training_log import TrainingRecording


def timed(work) -> float:
    start = time.perf_counter()
    work()
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--iterations", type=int, default=30)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    folder = Path(tempfile.mkdtemp())
    store = MotionStore(folder / "store")
    ingest(None, store)
    raw = store.catalog(stage="raw")
    (motion,) = retarget_many(store, "solo8", "mask", [raw[raw["label"] == "trot forward slowly"]["motion_id"].iloc[0]])
    task = load_task()
    task = task.model_copy(update={"ppo": task.ppo.model_copy(update={"iterations": args.iterations})})
    times: dict[str, list[float]] = {"train, recording": [], "train, no recording": [], "view recording": [], "rollout only": []}
    protocol = load_protocol(seeds=[0], gain_scales=[1.0], joint_noise_rad=0.0)
    for repeat in range(args.repeats):
        for record in (True, False):
            run = folder / f"run-{repeat}-{record}"
            key = "train, recording" if record else "train, no recording"
            times[key].append(timed(lambda: train(TrainRequest("solo8", motion.motion_id, task, run, record=record), store)))
        path = folder / f"view-{repeat}.rrd"
        times["view recording"].append(timed(lambda: record_motion(store, motion.motion_id, path)))
        times["rollout only"].append(timed(lambda: evaluation_with_rollouts(store, "solo8", motion.motion_id, protocol, task)))
    lines = [json.loads(line) for line in (folder / "run-0-True" / "metrics.jsonl").read_text().splitlines()]
    recording = TrainingRecording(folder / "lines.rrd")
    per_line = timed(lambda: [recording.log(line) for _ in range(20) for line in lines]) / (20 * len(lines))
    recording.close()
    size = path.stat().st_size / 1e6
    training_size = (folder / "run-0-True" / "training.rrd").stat().st_size / 1e3
    median = {key: statistics.median(values) for key, values in times.items()}
    print(f"{platform.platform()}, {args.iterations} iterations x {args.repeats} repeats")
    print("| measured | median s | all runs s |")
    print("|---|---|---|")
    for key, values in times.items():
        print(f"| {key} | {median[key]:.2f} | {', '.join(f'{v:.2f}' for v in values)} |")
    print(f"training with / without recording: {median['train, recording'] / median['train, no recording']:.3f} "
          f"(training.rrd {training_size:.0f} kB for {args.iterations} iterations)")
    print(f"logging one iteration's metrics line: {1e3 * per_line:.2f} ms ({len(lines[0])} values), against "
          f"{1e3 * median['train, no recording'] / args.iterations:.0f} ms per iteration (setup included)")
    print(f"view recording: {median['view recording']:.1f} s, of which {median['view recording'] - median['rollout only']:.1f} s "
          f"writing the recording ({size:.1f} MB)")


if __name__ == "__main__":
    main()
