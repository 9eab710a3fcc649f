"""Go1 -> Solo8 "trot forward slowly" (bundled sample, mask retargeting): one PPO run for a fixed wall-clock budget,
its policy evaluated after 1, 2, 5, 10 and 15 minutes against the open-loop baseline on the same reference, so a
recipe whose tracking gets worse as training goes on shows. Not part of CI.

Usage: ``python benchmarks/train_solo8.py [--minutes 15] [--snapshots 1 2 5 10 15] [--task faithful] [--method mask]
[--motion "trot forward slowly"] [--backend mujoco|warp] [--device cuda:0] [--envs N] [--out runs/bench-train-solo8]``.
Training runs on ``--backend`` (``warp``: MuJoCo Warp on ``--device``, with PPO on the same GPU); every snapshot is
evaluated in the C engine under the default evaluation protocol (9 rollouts, perturbed starts and gains), so figures
of both backends compare. Prints a Markdown table and writes ``<out>/benchmark.json``.
"""

from __future__ import annotations

import argparse
import json
import platform
import shutil
import tempfile
from pathlib import Path

from robomimic_xfer.evaluate import evaluate_open_loop, load_protocol
from robomimic_xfer.evaluate.harness import evaluation_with_rollouts
from robomimic_xfer.evaluate.policies import load_torchscript
from robomimic_xfer.evaluate.report import format_metric
from robomimic_xfer.loaders.ingest import ingest
from robomimic_xfer.retarget.pipeline import retarget_many
from robomimic_xfer.run_dir import RunDir
from robomimic_xfer.sim.backends import BACKENDS, Simulation, check_backend
from robomimic_xfer.sim.task import load_task
from robomimic_xfer.store import MotionStore
from robomimic_xfer.train.runner import TrainRequest, train, with_budget

COLUMNS = ("joint_rmse_rad", "contact_match", "nonfoot_contact_fraction", "dtw_joint_rad", "orientation_error_rad", "forward_mps", "falls")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--minutes", type=float, default=15.0)
    parser.add_argument("--snapshots", type=float, nargs="+", default=[1, 2, 5, 10, 15], help="minutes at which to evaluate")
    parser.add_argument("--task", default=None, help="a shipped task's name or a task YAML (default: faithful)")
    parser.add_argument("--method", default="mask")
    parser.add_argument("--motion", default="trot forward slowly", help="the raw motion's label in the bundled sample")
    parser.add_argument("--backend", default="mujoco", choices=sorted(BACKENDS))
    parser.add_argument("--device", default=None, help="with --backend warp: the Warp device (default the first CUDA GPU)")
    parser.add_argument("--envs", type=int, default=None, help="parallel copies (default: the task's)")
    parser.add_argument("--out", type=Path, default=Path("runs/bench-train-solo8"))
    args = parser.parse_args()
    check_backend(args.backend, args.device)
    store = MotionStore(Path(tempfile.mkdtemp()) / "store")
    ingest(None, store)
    raw = store.catalog(stage="raw")
    (motion,) = retarget_many(store, "solo8", args.method, [raw[raw["label"] == args.motion]["motion_id"].iloc[0]])
    task, budget_s = with_budget(load_task(args.task), None, args.minutes, args.envs)
    task = Simulation(args.backend, args.device).applied_to(task)
    protocol, cpu = load_protocol(), Simulation()
    rows = {"open loop": evaluate_open_loop(store, "solo8", motion.motion_id, protocol, task, simulation=cpu).metrics}
    snapshots = tuple(minutes for minutes in args.snapshots if minutes <= args.minutes)
    shutil.rmtree(args.out, ignore_errors=True)
    train(TrainRequest("solo8", [motion.motion_id], task, args.out, budget_s=budget_s, record=False, snapshot_minutes=snapshots), store)
    for minutes in snapshots:
        policy, _ = load_torchscript(RunDir(args.out).snapshot_path(minutes))
        result, _ = evaluation_with_rollouts(store, "solo8", motion.motion_id, protocol, task, policy, args.out, simulation=cpu)
        rows[f"trained {minutes:g} min"] = result.metrics
    lines = RunDir(args.out).metrics()
    result = {"motion_id": motion.motion_id, "task": args.task or "faithful", "machine": platform.platform(),
              "backend": args.backend, "device": args.device, "envs": task.ppo.envs,
              "iterations": len(lines), "env_steps": lines[-1]["env_steps"], "train_wall_s": lines[-1]["elapsed_s"], "rows": rows}
    (args.out / "benchmark.json").write_text(json.dumps(result, indent=2))
    print(f"{args.motion} ({motion.motion_id}), task {result['task']}, {args.backend} backend, {task.ppo.envs} copies: {len(lines)} iterations, "
          f"{result['env_steps']:,} policy steps in {result['train_wall_s'] / 60:.1f} min")
    print("| policy | " + " | ".join(COLUMNS) + " |")
    print("|---" * (len(COLUMNS) + 1) + "|")
    for name, metrics in rows.items():
        print(f"| {name} | " + " | ".join(format_metric(key, metrics[key]) for key in COLUMNS) + " |")


if __name__ == "__main__":
    main()
