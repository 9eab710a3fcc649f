"""Open-loop playback at coarser physics: what training at ``control.physics_hz`` changes in the model itself.

Every shipped robot x every motion of the bundled sample (retargeted by ``--method``, default mask), played open
loop under the default evaluation protocol (6 rollouts: perturbed starts and PD gains) with the physics stepped at
each rate of ``--rates``. Evaluation always plays at the models' own 1 kHz; this is the only place another rate is
played, to see how far a coarser model's contacts and tracking are from it: a rate whose playback departs from the
1 kHz one trains policies on different physics from the one they are judged on. Prints one row per robot, rate and
motion (contact match, joint RMSE, non-foot contact, forward speed) and each robot's largest change from 1 kHz.

Usage: ``python benchmarks/physics_rate.py [--robots all|NAME,...] [--rates 1000 500 333.333 250] [--method mask]``.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from robomimic_xfer.evaluate.metrics import compute_metrics
from robomimic_xfer.evaluate.protocol import load_protocol
from robomimic_xfer.evaluate.recording import record_rollouts
from robomimic_xfer.loaders.ingest import ingest
from robomimic_xfer.retarget.pipeline import retarget_many
from robomimic_xfer.robots import list_robots, load_sim_model
from robomimic_xfer.sim.reference import load_reference, reference_pca
from robomimic_xfer.sim.task import load_task
from robomimic_xfer.store import MotionStore

COLUMNS = (("contact_match", 100, "contact match (%)"), ("joint_rmse_rad", 1, "joint RMSE (rad)"),
           ("nonfoot_contact_fraction", 100, "non-foot (%)"), ("forward_mps", 1, "fwd (m/s)"))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robots", default="all")
    parser.add_argument("--rates", type=float, nargs="+", default=[1000.0, 500.0, 250.0], help="physics rates (Hz); 1000 first")
    parser.add_argument("--method", default="mask")
    args = parser.parse_args()
    robots = list_robots() if args.robots == "all" else args.robots.split(",")
    store = MotionStore(Path(tempfile.mkdtemp()) / "store")
    ingest(None, store)
    raw = store.catalog(stage="raw").sort_values("label")
    protocol, task = load_protocol(), load_task()
    print("| robot | motion | physics (Hz) | " + " | ".join(label for _, _, label in COLUMNS) + " |")
    print("|---|---|---|" + "---|" * len(COLUMNS))
    worst: dict[str, dict[float, dict[str, float]]] = {}
    for robot in robots:
        sim = load_sim_model(robot)
        motions = retarget_many(store, robot, args.method, list(raw["motion_id"]))
        pca = reference_pca(store, robot, task.pca.window, task.pca.components, sim.morphology.canonical_joints, task.control.policy_hz)
        for motion in motions:
            reference = load_reference(store, robot, motion.motion_id)
            baseline = None
            for hz in args.rates:
                metrics = compute_metrics(record_rollouts(sim, reference, task, protocol, physics_hz=hz), reference, sim.morphology, pca, protocol)
                baseline = baseline or metrics
                change = worst.setdefault(robot, {}).setdefault(hz, {key: 0.0 for key, _, _ in COLUMNS})
                for key, scale, _ in COLUMNS:
                    change[key] = max(change[key], abs(metrics[key] - baseline[key]) * scale)
                print(f"| {robot} | {motion.label} | {hz:g} | " + " | ".join(f"{metrics[key] * scale:.3g}" for key, scale, _ in COLUMNS) + " |",
                      flush=True)
    print("\nLargest change from the first rate over the motions:\n")
    print("| robot | physics (Hz) | " + " | ".join(label for _, _, label in COLUMNS) + " |")
    print("|---|---|" + "---|" * len(COLUMNS))
    for robot, rates in worst.items():
        for hz, change in rates.items():
            if hz != args.rates[0]:
                print(f"| {robot} | {hz:g} | " + " | ".join(f"{change[key]:.3g}" for key, _, _ in COLUMNS) + " |")


if __name__ == "__main__":
    main()
