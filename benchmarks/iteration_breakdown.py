"""Where a training iteration's time goes, and the most any change outside the physics could gain.

For each robot (default Solo8 and ANYmal C, the "trot forward slowly" mask reference of the bundled sample) and each
physics rate of ``--rates``, ``xfer train``'s own loop (``train.runner.train``, in this process, no recording) runs
for ``--minutes`` on ``--threads`` threads while the two calls that touch MuJoCo are timed: the physics
(``BatchSim._rollout_step``, every copy's substeps in ``mujoco.rollout``) and the contact read-back
(``BatchSim.ground_contacts``). The rest of collection (rewards, observations, resets, the policy's inference and
rollout storage) and the PPO update come from ``metrics.jsonl``'s ``collect_s`` and ``learn_s``.

The last columns are the bound Amdahl's law puts on a speed-up: if everything but the physics cost nothing, an
iteration would take its physics time alone; against the first rate of ``--rates``, that bound is the most a
change elsewhere (the update, the numpy, inference) could gain at that physics rate.

Usage: ``python benchmarks/iteration_breakdown.py [--robots solo8,anymal_c] [--rates 1000 500] [--minutes 0.75]
[--threads 1] [--task faithful]``. Prints a Markdown table.
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time
from pathlib import Path

from robomimic_xfer.loaders.ingest import ingest
from robomimic_xfer.retarget.pipeline import retarget_many
from robomimic_xfer.run_dir import RunDir
from robomimic_xfer.sim.batch import BatchSim
from robomimic_xfer.sim.task import load_task
from robomimic_xfer.store import MotionStore
from robomimic_xfer.train.runner import TrainRequest, train, with_budget

TIMED = {"physics": "_rollout_step", "contacts": "ground_contacts"}  # BatchSim methods timed, by what they do


def timing_batch_sim(seconds: dict[str, float]) -> None:
    """Wrap the ``TIMED`` methods of ``BatchSim`` so every call adds its wall time to ``seconds``."""
    for name, method in TIMED.items():
        original = getattr(BatchSim, method)

        def timed(self, *args, _original=original, _name=name, **kwargs):
            started = time.perf_counter()
            try:
                return _original(self, *args, **kwargs)
            finally:
                seconds[_name] += time.perf_counter() - started

        setattr(BatchSim, method, timed)


def breakdown(store: MotionStore, robot: str, motion_id: str, task_name: str, hz: float, threads: int, minutes: float,
              seconds: dict[str, float]) -> dict:
    """One timed training run: policy steps, seconds of iterations, and the seconds of each part."""
    task = load_task(task_name)
    task = task.model_copy(update={"threads": threads, "control": task.control.model_copy(update={"physics_hz": hz})})
    task, budget_s = with_budget(task, None, minutes)
    for key in seconds:
        seconds[key] = 0.0
    run = Path(tempfile.mkdtemp()) / "run"
    train(TrainRequest(robot, [motion_id], task, run, budget_s=budget_s, record=False), store)
    lines = RunDir(run).metrics()
    collect, update = sum(line["collect_s"] for line in lines), sum(line["learn_s"] for line in lines)
    return {"steps": lines[-1]["env_steps"], "total": collect + update, "physics": seconds["physics"],
            "contacts": seconds["contacts"], "rest": collect - seconds["physics"] - seconds["contacts"], "update": update}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robots", default="solo8,anymal_c")
    parser.add_argument("--rates", type=float, nargs="+", default=[1000.0, 500.0], help="physics rates (Hz); the first is the baseline")
    parser.add_argument("--minutes", type=float, default=0.75, help="training time of each run")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--task", default="faithful")
    args = parser.parse_args()
    seconds = dict.fromkeys(TIMED, 0.0)
    timing_batch_sim(seconds)
    store = MotionStore(Path(tempfile.mkdtemp()) / "store")
    ingest(None, store)
    raw = store.catalog(stage="raw")
    source = raw[raw["label"] == "trot forward slowly"]["motion_id"].iloc[0]
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores; task {args.task}, {args.threads} thread(s), {args.minutes:g} min a run")
    print("| robot | physics (Hz) | policy steps / training min | physics | contact read-back | rest of collection | PPO update "
          "| us per policy step (physics / contacts / rest / update) | bound, all but physics free | bound against the first rate |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for robot in args.robots.split(","):
        (motion,) = retarget_many(store, robot, "mask", [source])
        baseline = None
        for hz in args.rates:
            part = breakdown(store, robot, motion.motion_id, args.task, hz, args.threads, args.minutes, seconds)
            rate = 60 * part["steps"] / part["total"]
            baseline = baseline or rate
            bound = part["total"] / part["physics"]
            shares = " | ".join(f"{part[key] / part['total']:.0%}" for key in ("physics", "contacts", "rest", "update"))
            per_step = " / ".join(f"{1e6 * part[key] / part['steps']:.0f}" for key in ("physics", "contacts", "rest", "update"))
            print(f"| {robot} | {hz:g} | {rate:,.0f} | {shares} | {per_step} | {bound:.2f}x | {bound * rate / baseline:.2f}x |")


if __name__ == "__main__":
    main()
