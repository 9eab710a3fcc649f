"""End-to-end training throughput: policy steps per wall-clock minute of ``xfer train`` at each physics rate,
side by side in one run.

For each robot (default Solo8 and ANYmal C, the "trot forward slowly" mask reference of the bundled sample) and
thread count (1 and 2), ``xfer train`` runs as its own process for ``--minutes`` at each rate of ``--rates`` (the
task's ``control.physics_hz``; default 1000, the models' own, and 500), the rates alternating within each of
``--rounds`` rounds so the machine's drift falls on both alike. Two figures per run: policy steps per minute of
training (the iterations' collection and update time, from ``metrics.jsonl``) and per minute of the whole process
(start-up, the settle before the first episode and the final export included), and the collection's share of
the iterations. Every other task key is the task's (``--task``, default faithful).

``--baseline-checkout DIR`` compares code as well: every rate also trains from another checkout of the toolkit (a
``git worktree`` of an earlier commit, run with this environment), alternating with this one, and the ratios are
against the baseline's first rate.

Usage: ``python benchmarks/train_throughput.py [--robots solo8,anymal_c] [--threads 1 2] [--rates 1000 500]
[--minutes 1] [--rounds 2] [--task faithful] [--baseline-checkout DIR]``. Prints a Markdown table and writes
``runs/bench-throughput/benchmark.json``.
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
from robomimic_xfer.store import MotionStore

CHECKOUT = Path(__file__).resolve().parents[1]


def rate_task(folder: Path, base: str, hz: float, threads: int) -> Path:
    """A task YAML that is ``base`` (a shipped task's name, which each checkout reads from its own tasks, or a YAML
    path) at physics rate ``hz`` on ``threads`` threads."""
    path = folder / f"task-{hz:g}hz-{threads}t.yaml"
    extends = Path(base).resolve() if Path(base).is_file() else base
    path.write_text(f"extends: {extends}\ncontrol:\n  physics_hz: {hz}\nthreads: {threads}\n")
    return path


def train_once(checkout: Path, store: MotionStore, robot: str, motion_id: str, task: Path, minutes: float, run: Path) -> dict:
    """One ``xfer train`` process of the toolkit in ``checkout``; its policy steps per minute of training and of
    the whole process."""
    started = time.perf_counter()
    command = [sys.executable, "-m", "robomimic_xfer", "train", "--robot", robot, "--motion", motion_id, "--task", str(task),
               "--minutes", str(minutes), "--no-record", "--store", str(store.root), "--run-dir", str(run), "--force"]
    done = subprocess.run(command, capture_output=True, text=True, cwd=checkout)  # the checkout's package comes first
    if done.returncode:
        raise SystemExit(f"xfer train failed ({checkout}, {robot}, {task}):\n{done.stderr[-2000:]}")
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
    parser.add_argument("--baseline-checkout", type=Path, help="another checkout of the toolkit to train from as well, first")
    parser.add_argument("--out", type=Path, default=Path("runs/bench-throughput"))
    args = parser.parse_args()
    checkouts = {"this checkout": CHECKOUT}
    if args.baseline_checkout:
        if not (args.baseline_checkout / "robomimic_xfer" / "__main__.py").is_file():
            raise SystemExit(f"--baseline-checkout {args.baseline_checkout}: not a checkout of robomimic-xfer (no robomimic_xfer/__main__.py)")
        checkouts = {f"baseline {args.baseline_checkout}": args.baseline_checkout.resolve(), **checkouts}
    settings = [(code, hz) for code in checkouts for hz in args.rates]  # the first is the baseline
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
            runs: dict[tuple[str, float], list[dict]] = {setting: [] for setting in settings}
            for _ in range(args.rounds):
                for code, hz in settings:
                    task = rate_task(work, args.task, hz, threads)
                    runs[code, hz].append(train_once(checkouts[code], store, robot, motion.motion_id, task, args.minutes, work / "run"))
            base = statistics.median(run["training_per_min"] for run in runs[settings[0]])
            for code, hz in settings:
                training = [run["training_per_min"] for run in runs[code, hz]]
                rows.append({"robot": robot, "threads": threads, "code": code, "physics_hz": hz, "runs": runs[code, hz],
                             "ratio": statistics.median(training) / base})
    print("| robot | threads | code | physics (Hz) | policy steps / training min | / process min | collection share | against the first |")
    print("|---|---|---|---|---|---|---|---|")
    for row in rows:
        runs = row["runs"]
        print(f"| {row['robot']} | {row['threads']} | {row['code']} | {row['physics_hz']:g} | {joined(runs, 'training_per_min')} "
              f"| {joined(runs, 'process_per_min')} | {joined(runs, 'collect_share', 100)} % | {row['ratio']:.2f}x |")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "benchmark.json").write_text(json.dumps({"machine": platform.platform(), "args": {k: str(v) for k, v in vars(args).items()},
                                                         "rows": rows}, indent=2) + "\n")


if __name__ == "__main__":
    main()
