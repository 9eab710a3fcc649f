"""One policy over several robots (``xfer train --robots``) against each robot's own policy at equal total budget,
and zero-shot on robots it never trained on, on real data.

Each robot of ``--robots`` trains its own policy (the default task, its own joint layout) for ``--minutes`` on the
bundled sample's ``--motion`` (retargeted by ``--method``); one policy then trains over all of them for
``--minutes`` times their count (the same total budget; the canonical layout, copies split evenly), the same seed.
Every policy is evaluated under the default protocol on each training robot against its open-loop playback; the
fleet's policy also plays each ``--held-out`` robot zero-shot, against that robot's open loop. With ``--variants N``
the fleet also trains N morphology variants of each robot (``morphology_randomization``: ``--segment-length``,
``--mass``, ``--pd-gains`` ranges), within the same budget. ``--robot-sampling`` names how the fleet splits its
copies between the robots (``motion_sampling.robots``; a comma list trains one fleet for each, in turn, the same
budget each). Not part of CI.

Usage: ``python benchmarks/fleet_training.py [--robots solo8,go1] [--held-out a1,anymal_c] [--motion "trot forward
slowly"] [--minutes 2] [--method mask] [--seed 0] [--variants 0] [--segment-length 0.85 1.15] [--mass 0.8 1.25]
[--pd-gains 0.8 1.25] [--robot-sampling uniform[,tracking_error]] [--resplit-iterations 50] [--out runs/bench-fleet]``. Prints a Markdown table and writes
``<out>/benchmark.json``.
"""

from __future__ import annotations

import argparse
import json
import platform
import shutil
import tempfile
from pathlib import Path

from fine_tune import COLUMNS, retargeted
from robomimic_xfer.evaluate import evaluate_open_loop, evaluate_run, load_protocol
from robomimic_xfer.evaluate.report import format_metric
from robomimic_xfer.loaders.ingest import ingest
from robomimic_xfer.run_dir import RunDir
from robomimic_xfer.sim.motion_sampling import MOTION_SAMPLERS
from robomimic_xfer.sim.task import load_task, with_overrides
from robomimic_xfer.store import MotionStore
from robomimic_xfer.train.runner import TrainRequest, train, with_budget


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robots", default="solo8,go1")
    parser.add_argument("--held-out", default="a1,anymal_c")
    parser.add_argument("--motion", default="trot forward slowly", help="the raw motion's label in the bundled sample")
    parser.add_argument("--minutes", type=float, default=2.0, help="each robot's own run; the fleet trains this times the robots")
    parser.add_argument("--method", default="mask")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--variants", type=int, default=0, help="morphology variants of each robot in the fleet")
    parser.add_argument("--segment-length", type=float, nargs=2, default=[0.85, 1.15])
    parser.add_argument("--mass", type=float, nargs=2, default=[0.8, 1.25])
    parser.add_argument("--pd-gains", type=float, nargs=2, default=[0.8, 1.25])
    parser.add_argument("--robot-sampling", default="uniform", help=f"comma list of {', '.join(MOTION_SAMPLERS)}: one fleet each")
    parser.add_argument("--resplit-iterations", type=int, default=50, help="with tracking_error: iterations between two splits")
    parser.add_argument("--out", type=Path, default=Path("runs/bench-fleet"))
    args = parser.parse_args()
    samplings = args.robot_sampling.split(",")
    if unknown := sorted(set(samplings) - set(MOTION_SAMPLERS)):
        parser.error(f"--robot-sampling {', '.join(unknown)}: expected {', '.join(MOTION_SAMPLERS)}")
    robots, held_out = args.robots.split(","), [robot for robot in args.held_out.split(",") if robot]
    store = MotionStore(Path(tempfile.mkdtemp()) / "store")
    ingest(None, store)
    motions = {robot: retargeted(store, robot, args.method, args.motion) for robot in robots + held_out}
    shutil.rmtree(args.out, ignore_errors=True)
    own_task, own_budget = with_budget(load_task(), None, args.minutes)
    for robot in robots:
        train(TrainRequest(robot, [motions[robot]], own_task, args.out / robot, seed=args.seed, budget_s=own_budget, record=False), store)
    variation = {} if not args.variants else {"morphology_randomization": {"variants": args.variants, "segment_length": args.segment_length,
                                                                            "mass": args.mass, "pd_gains": args.pd_gains}}
    fleets = {sampling: args.out / ("fleet" if len(samplings) == 1 else f"fleet-{sampling}") for sampling in samplings}
    for sampling, fleet in fleets.items():
        overrides = {"observation.layout": "canonical", "motion_sampling.robots": sampling,
                     "motion_sampling.resplit_iterations": args.resplit_iterations, **variation}
        fleet_task, fleet_budget = with_budget(with_overrides(load_task(), overrides, "fleet"), None, args.minutes * len(robots))
        train(TrainRequest(robots[0], [motions[robots[0]]], fleet_task, fleet, seed=args.seed, budget_s=fleet_budget, record=False,
                           more_robots={robot: [motions[robot]] for robot in robots[1:]}), store)
    protocol = load_protocol()
    rows = []

    def add(robot: str, name: str, metrics: dict, run: Path | None) -> None:
        steps = 0 if run is None or name.endswith("zero-shot") else RunDir(run).metrics()[-1]["env_steps"]
        rows.append({"robot": robot, "policy": name, "steps": steps, "metrics": metrics})

    for robot in robots + held_out:
        add(robot, "open loop", evaluate_open_loop(store, robot, motions[robot], protocol).metrics, None)
        if robot in robots:
            add(robot, "own policy", evaluate_run(args.out / robot, store, protocol).metrics, args.out / robot)
        for sampling, fleet in fleets.items():
            name = "fleet policy" + ("" if len(fleets) == 1 else f" ({sampling})") + ("" if robot in robots else ", zero-shot")
            add(robot, name, evaluate_run(fleet, store, protocol, motion_id=motions[robot], robot=robot).metrics, fleet)
    (args.out / "benchmark.json").write_text(json.dumps({"args": {k: str(v) for k, v in vars(args).items()}, "machine": platform.platform(),
                                                         "rows": rows}, indent=2) + "\n")
    print(f"robots {', '.join(robots)}: {args.minutes:g} min each alone, {args.minutes * len(robots):g} min the fleet; "
          f"held out: {', '.join(held_out) or 'none'}; {args.motion!r} by {args.method}, seed {args.seed}"
          + (f"; the fleet with {args.variants} variants of each robot" if args.variants else "")
          + f"; copies split by {', '.join(samplings)}" + (f" (every {args.resplit_iterations} iterations)" if "tracking_error" in samplings else ""))
    print("| robot | policy | policy steps | " + " | ".join(COLUMNS) + " |")
    print("|---" * (len(COLUMNS) + 3) + "|")
    for row in rows:
        print(f"| {row['robot']} | {row['policy']} | {row['steps']:,} | "
              + " | ".join(format_metric(key, row["metrics"][key]) for key in COLUMNS) + " |")
    if len(robots) > 1:  # a fleet of one robot logs no copies
        for sampling, fleet in fleets.items():
            last = RunDir(fleet).metrics()[-1]
            print(f"fleet ({sampling}), copies at the end: " + ", ".join(f"{robot} {last[f'copies/{robot}']:g}" for robot in robots))


if __name__ == "__main__":
    main()
