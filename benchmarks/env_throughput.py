"""Imitation-environment throughput against raw MuJoCo stepping of the same model and contacts, side by side.

For 1 and 2 threads: raw physics steps/s (1 thread: a plain ``mj_step`` loop; 2 threads: ``mujoco.rollout`` of the
same copies, nothing else), and the environment's policy steps/s times its 20 physics substeps (rollout, torque
and contact read-back, rewards, observations, resets). Goal: the environment reaches at least 0.8 of raw.
``--tasks faithful,robust`` also measures the environment under domain randomisation (per-copy models, latency,
pushes, observation noise), side by side in the same run.

Usage: ``python benchmarks/env_throughput.py [--robot solo8] [--envs 32] [--steps 100] [--tasks faithful]``
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time
from pathlib import Path

import mujoco
import numpy as np

from robomimic_xfer.loaders.ingest import ingest
from robomimic_xfer.retarget.pipeline import retarget_many
from robomimic_xfer.robots import load_sim_model
from robomimic_xfer.sim.batch import BatchSim
from robomimic_xfer.sim.env import ImitationEnv
from robomimic_xfer.sim.reference import load_reference
from robomimic_xfer.sim.task import load_task
from robomimic_xfer.store import MotionStore


def raw_steps_per_second(env: ImitationEnv, threads: int, steps: int) -> float:
    """Physics steps/s of the same copies from the same states under the same controls, nothing else."""
    model, states = env.sim.model, env.states.copy()
    ctrl = np.tile(env.sim.pd_ctrl(env.library.joint_pos[0, 0]), (env.num_envs, 1))
    start = time.perf_counter()
    if threads == 1:
        data = mujoco.MjData(model)
        for state, control in zip(states, ctrl):
            mujoco.mj_setState(model, data, state, env.batch.spec)
            data.ctrl[:] = control
            for _ in range(steps * env.substeps):
                mujoco.mj_step(model, data)
    else:
        batch = BatchSim(env.sim, threads)
        for _ in range(steps):
            states = batch.step(states, ctrl, env.substeps)[:, -1].copy()
        batch.close()
    return env.num_envs * steps * env.substeps / (time.perf_counter() - start)


def env_steps_per_second(env: ImitationEnv, steps: int) -> float:
    actions = np.zeros((env.num_envs, env.num_actions))
    start = time.perf_counter()
    for _ in range(steps):
        env.step(actions)
        env.observations()
    return env.num_envs * steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robot", default="solo8")
    parser.add_argument("--envs", type=int, default=32)
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--tasks", default="faithful", help="comma list of tasks (names or YAML paths), each measured in turn")
    args = parser.parse_args()
    store = MotionStore(Path(tempfile.mkdtemp()) / "store")
    ingest(None, store)
    raw = store.catalog(stage="raw")
    (motion,) = retarget_many(store, args.robot, "mask", [raw[raw["label"] == "trot forward slowly"]["motion_id"].iloc[0]])
    sim, reference = load_sim_model(args.robot), load_reference(store, args.robot, motion.motion_id)
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores; {args.robot}, {args.envs} copies, {args.steps} policy steps")
    print("| task | threads | raw physics steps/s | env policy steps/s | env physics steps/s | env / raw |")
    print("|---|---|---|---|---|---|")
    for threads in (1, 2):
        for name in args.tasks.split(","):
            task = load_task(name).model_copy(update={"threads": threads})
            env = ImitationEnv(sim, reference, task, args.envs)
            raw_rate = raw_steps_per_second(env, threads, args.steps)
            policy_rate = env_steps_per_second(env, args.steps)
            physics = policy_rate * env.substeps
            print(f"| {name} | {threads} | {raw_rate:,.0f} | {policy_rate:,.0f} | {physics:,.0f} | {physics / raw_rate:.2f} |", flush=True)
            env.batch.close()


if __name__ == "__main__":
    main()
