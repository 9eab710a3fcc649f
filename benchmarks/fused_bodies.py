"""Physics step cost with and without the fused static bodies (``robots/fuse_static.py``), every shipped robot.

For each robot, the simulation model (links fixed to their parents fused into them, the feet kept) and the same
robot built without fusion (``build_spec``, as the toolkit built it before) step the same PD wobble on the floor
from the same standing state, alternating over ``--rounds`` so the machine's drift falls on both alike; the table
gives each model's bodies, its median microseconds per ``mj_step`` on one thread, the ratio, and how far the two
base positions drift apart over the run (the fused model keeps the physics: the inertias are summed, not changed).

Usage: ``python benchmarks/fused_bodies.py [--steps 2000] [--rounds 3] [ROBOT ...]``
"""

from __future__ import annotations

import argparse
import statistics
import time

import mujoco
import numpy as np

from robomimic_xfer.robots import list_robots, load_sim_model
from robomimic_xfer.robots.mjcf import build_spec


def wobble(sim, model, steps: int) -> tuple[float, np.ndarray]:
    """Seconds per step of ``steps`` PD steps around the standing pose, and the base positions (steps, 3)."""
    data = mujoco.MjData(model)
    sim.standing_state(data, height_margin=0.002)
    hold = data.ctrl.copy()
    bases = np.empty((steps, 3))
    started = time.perf_counter()
    for step in range(steps):
        if step % 20 == 0:
            data.ctrl[:] = hold + 0.2 * np.sin(0.05 * step + np.arange(model.nu))
        mujoco.mj_step(model, data)
        bases[step] = data.qpos[:3]
    return (time.perf_counter() - started) / steps, bases


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("robots", nargs="*", help="default: every shipped robot")
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    print("| robot | bodies (unfused / fused) | us per step, unfused | fused | fused / unfused | base drift (m) |")
    print("|---|---|---|---|---|---|")
    for robot in args.robots or list_robots():
        sim = load_sim_model(robot)
        unfused = build_spec(sim.morphology)[0].compile()
        times: dict[str, list[float]] = {"unfused": [], "fused": []}
        for _ in range(args.rounds):
            for name, model in (("unfused", unfused), ("fused", sim.model)):
                seconds, bases = wobble(sim, model, args.steps)
                times[name].append(seconds)
                if name == "unfused":
                    reference = bases
        drift = float(np.abs(bases - reference).max())
        before, after = (1e6 * statistics.median(times[name]) for name in ("unfused", "fused"))
        print(f"| {robot} | {unfused.nbody} / {sim.model.nbody} | {before:.1f} | {after:.1f} | {after / before:.2f} | {drift:.1e} |")


if __name__ == "__main__":
    main()
