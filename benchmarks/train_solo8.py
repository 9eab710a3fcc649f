"""Go1 -> Solo8 "trot forward slowly" (bundled sample, mask retargeting): PPO for a fixed wall-clock budget against
the open-loop baseline on the same reference. Not part of CI.

Usage: ``python benchmarks/train_solo8.py [--minutes 15] [--method mask] [--out runs/bench-train-solo8]``.
Prints the open-loop and trained figures (every metric of docs/metrics.md under the default evaluation protocol:
6 rollouts, perturbed starts and gains) and writes them to ``<out>/benchmark.json``.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from robomimic_xfer.evaluate import evaluate_open_loop, evaluate_run, load_protocol  # noqa: E402
from robomimic_xfer.evaluate.report import format_metric  # noqa: E402
from robomimic_xfer.ingest import ingest  # noqa: E402
from robomimic_xfer.retarget.pipeline import retarget_many  # noqa: E402
from robomimic_xfer.sim.task import load_task  # noqa: E402
from robomimic_xfer.store import MotionStore  # noqa: E402
from robomimic_xfer.train.runner import TrainRequest, train  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--minutes", type=float, default=15.0)
    parser.add_argument("--method", default="mask")
    parser.add_argument("--out", type=Path, default=Path("runs/bench-train-solo8"))
    parser.add_argument("--task", type=Path, default=None, help="task YAML (default: the shipped default task)")
    args = parser.parse_args()
    store = MotionStore(Path(tempfile.mkdtemp()) / "store")
    ingest(None, store)
    raw = store.catalog(stage="raw")
    raw_id = raw[raw["label"] == "trot forward slowly"]["motion_id"].iloc[0]
    (motion,) = retarget_many(store, "solo8", args.method, [raw_id])
    task = load_task(args.task)
    task = task.model_copy(update={"ppo": task.ppo.model_copy(update={"iterations": 1_000_000, "save_interval": 200})})
    protocol = load_protocol()
    open_loop = evaluate_open_loop(store, "solo8", motion.motion_id, protocol, task)["metrics"]
    start = time.perf_counter()
    last = {}

    def report(done, total, line):
        last.update(line)
        if done % 50 == 0:
            print(f"iteration {done}: {line['elapsed_s']:.0f} s, contact match {line['track/contact_match']:.2f}, "
                  f"non-foot {line['track/nonfoot_contact']:.3f}, joint RMSE {line['track/joint_rmse_rad']:.3f}", flush=True)

    train(TrainRequest("solo8", motion.motion_id, task, args.out, budget_s=60 * args.minutes), store, report)
    wall = time.perf_counter() - start
    trained = evaluate_run(args.out, store, protocol)["metrics"]
    result = {"motion_id": motion.motion_id, "train_wall_s": wall, "iterations": last.get("iteration", -1) + 1,
              "env_steps": last.get("env_steps"), "open_loop": open_loop, "trained": trained}
    (args.out / "benchmark.json").write_text(json.dumps(result, indent=2))
    print(f"trained {result['iterations']} iterations, {result['env_steps']:,} policy steps in {wall / 60:.1f} min")
    print("| metric | open loop | trained |")
    print("|---|---|---|")
    for key in open_loop:
        print(f"| {key} | {format_metric(key, open_loop[key])} | {format_metric(key, trained[key])} |")


if __name__ == "__main__":
    main()
