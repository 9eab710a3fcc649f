"""Imitation-environment throughput against raw MuJoCo stepping of the same model and contacts, side by side.

For 1 and 2 threads: raw physics steps/s (1 thread: a plain ``mj_step`` loop; 2 threads: ``mujoco.rollout`` of the
same copies, nothing else), and the environment's policy steps/s times its physics substeps (20 at 1 kHz) (rollout, torque
and contact read-back, rewards, observations, resets). Raw physics holds the first reference frame's targets (the
copies stand), while the environment's copies track the motion (more contacts, more solver work), so the last
column also gives the share of the environment's time inside its own physics calls: 1 minus what the environment
adds. Goal (issue 12): at least 0.9 of raw on 1 and on 2 threads.
``--tasks faithful,robust`` also measures the environment under domain randomisation (per-copy models, latency,
pushes, observation noise), side by side in the same run.

``--backend warp --envs N [N ...] [--device cuda:0]`` measures the MuJoCo Warp backend instead: for each N, the
environment's policy steps/s on the device against the C environment's on 2 threads with the same N copies, side by
side in the same run (and Warp's raw physics: ``mjw.step`` of the same worlds alone).

``--physics-hz HZ`` steps every task's physics at that rate (``control.physics_hz``) instead of its own.

Usage: ``python benchmarks/env_throughput.py [--robot solo8] [--envs 32] [--steps 100] [--tasks faithful]
[--physics-hz HZ] [--backend mujoco|warp] [--device DEVICE]``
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
from robomimic_xfer.sim.backends import BACKENDS, check_backend
from robomimic_xfer.sim.batch import BatchSim
from robomimic_xfer.sim.env import ImitationEnv
from robomimic_xfer.sim.reference import load_reference
from robomimic_xfer.sim.task import load_task, with_overrides
from robomimic_xfer.store import MotionStore


def at_physics_rate(task, hz: float | None):
    return task if hz is None else with_overrides(task, {"control.physics_hz": hz}, "--physics-hz")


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
    return env_rate_and_physics_share(env, steps)[0]


def env_rate_and_physics_share(env: ImitationEnv, steps: int) -> tuple[float, float]:
    """The environment's policy steps/s, and the share of its time spent in its own physics (``batch.step``: the
    same states and controls, so the same contacts and solver work): 1 minus what the environment adds."""
    actions = np.zeros((env.num_envs, env.num_actions))
    physics_s, physics = 0.0, env.batch.step

    def timed_physics(*args, **kwargs):
        nonlocal physics_s
        started = time.perf_counter()
        result = physics(*args, **kwargs)
        physics_s += time.perf_counter() - started
        return result

    env.batch.step = timed_physics
    start = time.perf_counter()
    for _ in range(steps):
        env.step(actions)
        env.observations()
    elapsed = time.perf_counter() - start
    env.batch.step = physics
    return env.num_envs * steps / elapsed, physics_s / elapsed


def warp_raw_steps_per_second(env: ImitationEnv, steps: int) -> float:
    """Physics steps/s of the Warp backend's worlds alone: ``mjw.step`` from the environment's states, nothing else."""
    import mujoco_warp as mjw
    import warp as wp

    batch = env.batch
    batch.step(env.states, np.tile(env.sim.pd_ctrl(env.library.joint_pos[0, 0]), (env.num_envs, 1)), 1)  # states and controls in
    batch.sync()
    start = time.perf_counter()
    with wp.ScopedDevice(batch.device):
        for _ in range(steps * env.substeps):
            mjw.step(batch.device_model, batch.device_data)
    batch.sync()
    return env.num_envs * steps * env.substeps / (time.perf_counter() - start)


def compare_warp(sim, reference, args) -> None:
    """The Warp backend against the C environment (2 threads), for each number of copies."""
    print("| copies | C env policy steps/s (2 threads) | warp env policy steps/s | warp / C | warp raw physics steps/s |")
    print("|---|---|---|---|---|")
    for envs in args.envs:
        task = at_physics_rate(load_task(args.tasks.split(",")[0]), args.physics_hz).model_copy(update={"threads": 2})
        cpu = ImitationEnv(sim, reference, task, envs)
        cpu_rate = env_steps_per_second(cpu, args.steps)
        cpu.batch.close()
        warp = ImitationEnv(sim, reference, task.model_copy(update={"backend": "warp", "device": args.device}), envs)
        env_steps_per_second(warp, 1)  # compiles Warp's kernels for this device (cached afterwards)
        warp_rate = env_steps_per_second(warp, args.steps)
        raw = warp_raw_steps_per_second(warp, args.steps)
        print(f"| {envs} | {cpu_rate:,.0f} | {warp_rate:,.0f} | {warp_rate / cpu_rate:.2f} | {raw:,.0f} |", flush=True)
        warp.batch.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robot", default="solo8")
    parser.add_argument("--envs", type=int, nargs="+", default=[32], help="copies (with --backend warp: one row per value)")
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--tasks", default="faithful", help="comma list of tasks (names or YAML paths), each measured in turn")
    parser.add_argument("--physics-hz", type=float, default=None, help="the tasks' physics rate (default: each task's own)")
    parser.add_argument("--backend", default="mujoco", choices=sorted(BACKENDS))
    parser.add_argument("--device", default=None, help="with --backend warp: the Warp device (default the first CUDA GPU)")
    args = parser.parse_args()
    device = check_backend(args.backend, args.device)
    store = MotionStore(Path(tempfile.mkdtemp()) / "store")
    ingest(None, store)
    raw = store.catalog(stage="raw")
    (motion,) = retarget_many(store, args.robot, "mask", [raw[raw["label"] == "trot forward slowly"]["motion_id"].iloc[0]])
    sim, reference = load_sim_model(args.robot), load_reference(store, args.robot, motion.motion_id)
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores; {args.robot}, {args.envs} copies, {args.steps} policy steps"
          + (f", physics at {args.physics_hz:g} Hz" if args.physics_hz else "")
          + (f", warp on {device}" if device else ""))
    if args.backend == "warp":
        compare_warp(sim, reference, args)
        return
    if len(args.envs) > 1:
        parser.error("several --envs values are for --backend warp")
    (envs,) = args.envs
    print("| task | threads | raw physics steps/s | env policy steps/s | env physics steps/s | env / raw | physics share of env |")
    print("|---|---|---|---|---|---|---|")
    for threads in (1, 2):
        for name in args.tasks.split(","):
            task = at_physics_rate(load_task(name), args.physics_hz).model_copy(update={"threads": threads})
            env = ImitationEnv(sim, reference, task, envs)
            raw_rate = raw_steps_per_second(env, threads, args.steps)
            policy_rate, share = env_rate_and_physics_share(env, args.steps)
            physics = policy_rate * env.substeps
            print(f"| {name} | {threads} | {raw_rate:,.0f} | {policy_rate:,.0f} | {physics:,.0f} | {physics / raw_rate:.2f} | {share:.2f} |",
                  flush=True)
            env.batch.close()


if __name__ == "__main__":
    main()
