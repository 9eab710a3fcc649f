"""The cost of a policy step over several robots (``xfer train --robots``) against each robot's alone, same run.

Each robot of ``--robots`` steps its ``--envs`` copies alone (a fleet of one, as every single-robot run is), then
the fleet steps the same ``--envs`` copies split between the robots (``sim/fleet.py``); each through the training
loop's ``VecEnv`` (observations, rewards, resets, the logged statistics) on small random corrections, every
setting once a round for ``--rounds`` rounds, alternating, so the machine's drift hits all alike. All in the
canonical layout (the fleet's), the bundled sample's trot retargeted by mask. The question it answers: does a
fleet step cost more than the mean of its robots' steps (what its copies would cost, each robot apart)? Not part of CI.

Usage: ``python benchmarks/fleet_cost.py [--robots solo8,go1] [--envs 32] [--steps 100] [--rounds 3]``
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

from fine_tune import retargeted
from robomimic_xfer.loaders.ingest import ingest
from robomimic_xfer.robots import load_sim_model
from robomimic_xfer.sim.env import ImitationEnv
from robomimic_xfer.sim.fleet import FleetEnv, split_copies
from robomimic_xfer.sim.reference import load_reference
from robomimic_xfer.sim.task import load_task, with_overrides
from robomimic_xfer.store import MotionStore
from robomimic_xfer.train.vec_env import RslImitationEnv


def steps_per_second(members: list[ImitationEnv], steps: int) -> float:
    """Policy steps (all copies together) a second of the fleet of ``members``, which it closes."""
    fleet = FleetEnv(members)
    env = RslImitationEnv(fleet, cfg={})
    generator = torch.Generator().manual_seed(0)
    try:
        env.step(torch.zeros(env.num_envs, env.num_actions))  # the first step allocates
        start = time.perf_counter()
        for _ in range(steps):
            env.step(0.3 * torch.randn(env.num_envs, env.num_actions, generator=generator))
        return steps * env.num_envs / (time.perf_counter() - start)
    finally:
        fleet.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robots", default="solo8,go1")
    parser.add_argument("--envs", type=int, default=32)
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    robots = args.robots.split(",")
    store = MotionStore(Path(tempfile.mkdtemp()) / "store")
    ingest(None, store)
    task = with_overrides(load_task(), {"observation.layout": "canonical"}, "canonical")
    rate = task.control.policy_hz
    parts = {robot: (load_sim_model(robot), load_reference(store, robot, retargeted(store, robot, "mask", "trot forward slowly"), rate))
             for robot in robots}

    def members(shares: dict[str, int]) -> list[ImitationEnv]:
        return [ImitationEnv(*parts[robot], task, envs, seed) for seed, (robot, envs) in enumerate(shares.items())]

    settings = {robot: {robot: args.envs} for robot in robots} | {"fleet": dict(zip(robots, split_copies(args.envs, len(robots))))}
    rates: dict[str, list[float]] = {name: [] for name in settings}
    for _ in range(args.rounds):
        for name, shares in settings.items():
            rates[name].append(steps_per_second(members(shares), args.steps))
    median = {name: float(np.median(values)) for name, values in rates.items()}
    alone = float(np.mean([1.0 / median[robot] for robot in robots]))  # s per policy step, the robots' mean
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, {task.threads} threads; {args.envs} copies, {args.steps} policy steps, "
          f"median of {args.rounds} alternating rounds; canonical layout")
    print("| setting | copies | policy steps/s | cost per step against the robots' mean alone |")
    print("|---|---|---|---|")
    for name, shares in settings.items():
        copies = ", ".join(f"{robot} {envs}" for robot, envs in shares.items())
        print(f"| {name} | {copies} | {median[name]:,.0f} | {(1.0 / median[name]) / alone:.2f} |")


if __name__ == "__main__":
    main()
