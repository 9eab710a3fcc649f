"""Fine-tuning against training from scratch at the same short budget (``xfer train --init-from``), on real data.

A source policy trains for ``--source-minutes`` on ``--source-robot``'s ``--source-motion`` (bundled SayTap sample,
``--method`` retargeting); then, on ``--robot``'s ``--motion``, one run trains from scratch and one starts from the
source's weights, each for ``--minutes``, the same seed; and the source policy itself plays the target
(zero-shot) where it fits it (the same observation and action sizes: the same robot, a robot with the same joints,
or any robot under ``--task`` with ``observation.layout: canonical``). All are evaluated under the default protocol
against the target's open-loop playback. The question it answers: given a policy already trained (another motion of
the same robot, or the same motion on another robot), what does a short budget buy on a new one? Not part of CI.

Usage: ``python benchmarks/fine_tune.py [--source-robot solo8] [--source-motion "trot forward slowly"]
[--robot solo8] [--motion "trot backward slowly"] [--source-minutes 3] [--minutes 2] [--method mask] [--seed 0]
[--task faithful|YAML] [--out runs/bench-fine-tune]``. Prints a Markdown table and writes ``<out>/benchmark.json``.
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
from robomimic_xfer.sim.task import load_task
from robomimic_xfer.store import MotionStore
from robomimic_xfer.train.runner import TrainRequest, train, with_budget

COLUMNS = ("contact_match", "joint_rmse_rad", "dtw_joint_rad", "nonfoot_contact_fraction", "forward_mps", "falls")


def retargeted(store: MotionStore, robot: str, method: str, label: str) -> str:
    raw = store.catalog(stage="raw")
    (motion,) = retarget_many(store, robot, method, [raw[raw["label"] == label]["motion_id"].iloc[0]])
    return motion.motion_id


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--source-robot", default="solo8")
    parser.add_argument("--source-motion", default="trot forward slowly", help="the raw motion's label in the bundled sample")
    parser.add_argument("--robot", default="solo8")
    parser.add_argument("--motion", default="trot backward slowly")
    parser.add_argument("--source-minutes", type=float, default=3.0)
    parser.add_argument("--minutes", type=float, default=2.0)
    parser.add_argument("--method", default="mask")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--task", default=None, help="a shipped task's name or a task YAML (default: faithful)")
    parser.add_argument("--out", type=Path, default=Path("runs/bench-fine-tune"))
    args = parser.parse_args()
    store = MotionStore(Path(tempfile.mkdtemp()) / "store")
    ingest(None, store)
    source_motion = retargeted(store, args.source_robot, args.method, args.source_motion)
    target_motion = retargeted(store, args.robot, args.method, args.motion)
    task = load_task(args.task)
    shutil.rmtree(args.out, ignore_errors=True)
    runs = {"source": args.out / "source", "from scratch": args.out / "scratch", "fine-tuned": args.out / "fine-tuned"}
    source_task, source_budget = with_budget(task, None, args.source_minutes)
    train(TrainRequest(args.source_robot, [source_motion], source_task, runs["source"], seed=args.seed, budget_s=source_budget,
                       record=False), store)
    target_task, budget = with_budget(task, None, args.minutes)
    for name, init_from in (("from scratch", None), ("fine-tuned", runs["source"])):
        train(TrainRequest(args.robot, [target_motion], target_task, runs[name], seed=args.seed, budget_s=budget,
                           init_from=init_from, record=False), store)
    protocol = load_protocol()
    rows = {"open loop": {"metrics": evaluate_open_loop(store, args.robot, target_motion, protocol, task).metrics, "steps": 0}}
    sizes = {name: tuple(RunDir(run).read_config()[key] for key in ("observation_size", "action_size")) for name, run in runs.items()}
    played = {"source, zero-shot": "source"} if sizes["source"] == sizes["from scratch"] else {}
    source_steps = RunDir(runs["source"]).metrics()[-1]["env_steps"]
    for name, run in (played | {"from scratch": "from scratch", "fine-tuned": "fine-tuned"}).items():
        policy, _ = load_torchscript(RunDir(runs[run]).policy_path)
        result, _ = evaluation_with_rollouts(store, args.robot, target_motion, protocol, task, policy, runs[run])
        rows[name] = {"metrics": result.metrics, "steps": 0 if run == "source" else RunDir(runs[run]).metrics()[-1]["env_steps"]}
    (args.out / "benchmark.json").write_text(json.dumps({"args": {k: str(v) for k, v in vars(args).items()}, "machine": platform.platform(),
                                                         "source_steps": source_steps, "rows": rows}, indent=2) + "\n")
    print(f"source: {args.source_robot} {args.source_motion!r}, {args.source_minutes:g} min ({source_steps:,} policy steps); "
          f"target: {args.robot} {args.motion!r}, {args.minutes:g} min a run, seed {args.seed}")
    print("| policy | policy steps | " + " | ".join(COLUMNS) + " |")
    print("|---" * (len(COLUMNS) + 2) + "|")
    for name, row in rows.items():
        print(f"| {name} | {row['steps']:,} | " + " | ".join(format_metric(key, row["metrics"][key]) for key in COLUMNS) + " |")


if __name__ == "__main__":
    main()
