"""End-to-end training throughput: policy steps per wall-clock minute of ``xfer train`` at each physics rate,
side by side in one run.

For each robot (default Solo8 and ANYmal C, the "trot forward slowly" mask reference of the bundled sample) and
thread count (1 and 2), ``xfer train`` runs as its own process for ``--minutes`` at each rate of ``--rates`` (the
task's ``control.physics_hz``; default 1000, the models' own, and 500), the rates alternating within each of
``--rounds`` rounds so the machine's drift falls on both alike. Two figures per run: policy steps per minute of
training (the iterations' collection and update time, from ``metrics.jsonl``) and per minute of the whole process
(start-up, the settle before the first episode and the final export included), and the collection's share of
the iterations. Every other task key is the task's (``--task``, default faithful).

Usage: ``python benchmarks/train_throughput.py [--robots solo8,anymal_c] [--threads 1 2] [--rates 1000 500]
[--minutes 1] [--rounds 2] [--task faithful]``. Prints a Markdown table and writes ``runs/bench-throughput/benchmark.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from robomimic_xfer.loaders.ingest import ingest
from robomimic_xfer.retarget.pipeline import retarget_many
from robomimic_xfer.run_dir import RunDir
from robomimic_xfer.sim.task import task_path
from robomimic_xfer.store import MotionStore

XFER = str(Path(sys.executable).with_name("xfer"))


def rate_task(folder: Path, base: str, hz: float, threads: int) -> Path:
    """A task YAML that is ``base`` at physics rate ``hz`` on ``threads`` threads."""
    path = folder / f"task-{hz:g}hz-{threads}t.yaml"
    path.write_text(f"extends: {task_path(base)}\ncontrol:\n  physics_hz: {hz}\nthreads: {threads}\n")
    return path


def train_once(store: MotionStore, robot: str, motion_id: str, task: Path, minutes: float, run: Path) -> dict:
    """One ``xfer train`` process; its policy steps per minute of training and of the whole process."""
    started = time.perf_counter()
    done = subprocess.run([XFER, "train", "--robot", robot, "--motion", motion_id, "--task", str(task), "--minutes", str(minutes),
                           "--no-record", "--store", str(store.root), "--run-dir", str(run), "--force"], capture_output=True, text=True)
    if done.returncode:
        raise SystemExit(f"xfer train failed ({robot}, {task}):\n{done.stderr[-2000:]}")
    process_s = time.perf_counter() - started
    lines = RunDir(run).metrics()
    collect = sum(line["collect_s"] for line in lines)
    training_s = collect + sum(line["learn_s"] for line in lines)
    steps = lines[-1]["env_steps"]
    return {"steps": steps, "training_per_min": 60 * steps / training_s, "process_per_min": 60 * steps / process_s,
            "collect_share": collect / training_s}


def joined(runs: list[dict], key: str, scale: float = 1.0) -> str:
    return " / ".join(f"{run[key] * scale:,.0f}" for run in runs)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robots", default="solo8,anymal_c")
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--rates", type=float, nargs="+", default=[1000.0, 500.0], help="physics rates (Hz); the first is the baseline")
    parser.add_argument("--minutes", type=float, default=1.0, help="training time of each run")
    parser.add_argument("--rounds", type=int, default=2, help="runs of each rate, alternating")
    parser.add_argument("--task", default="faithful")
    parser.add_argument("--out", type=Path, default=Path("runs/bench-throughput"))
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp())
    store = MotionStore(work / "store")
    ingest(None, store)
    raw = store.catalog(stage="raw")
    source = raw[raw["label"] == "trot forward slowly"]["motion_id"].iloc[0]
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores; task {args.task}, {args.minutes:g} min a run, {args.rounds} round(s)")
    rows = []
    for robot in args.robots.split(","):
        (motion,) = retarget_many(store, robot, "mask", [source])
        for threads in args.threads:
            runs: dict[float, list[dict]] = {hz: [] for hz in args.rates}
            for _ in range(args.rounds):
                for hz in args.rates:
                    task = rate_task(work, args.task, hz, threads)
                    runs[hz].append(train_once(store, robot, motion.motion_id, task, args.minutes, work / "run"))
            base = statistics.median(run["training_per_min"] for run in runs[args.rates[0]])
            for hz in args.rates:
                training = [run["training_per_min"] for run in runs[hz]]
                rows.append({"robot": robot, "threads": threads, "physics_hz": hz, "runs": runs[hz],
                             "ratio": statistics.median(training) / base})
    print("| robot | threads | physics (Hz) | policy steps / training min | / process min | collection share | against the first rate |")
    print("|---|---|---|---|---|---|---|")
    for row in rows:
        runs = row["runs"]
        print(f"| {row['robot']} | {row['threads']} | {row['physics_hz']:g} | {joined(runs, 'training_per_min')} | {joined(runs, 'process_per_min')} "
              f"| {joined(runs, 'collect_share', 100)} % | {row['ratio']:.2f}x |")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "benchmark.json").write_text(json.dumps({"machine": platform.platform(), "args": {k: str(v) for k, v in vars(args).items()},
                                                         "rows": rows}, indent=2) + "\n")


if __name__ == "__main__":
    main()
