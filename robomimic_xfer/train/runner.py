"""``xfer train``: PPO (rsl-rl-lib) on a retargeted motion, into a run directory.

A run directory holds ``config.json`` (robot, motion, task and PPO settings, seed, toolkit version, machine),
``metrics.jsonl`` (one line per iteration: reward terms, tracking, termination causes, episode lengths, losses,
timings), ``checkpoints/model_<it>.pt``, ``pca.json`` when the PCA reward is on, ``snapshots/policy_<M>min.pt``
when asked for, and ``policy.pt`` (TorchScript, deterministic actor) when training ends.
"""

from __future__ import annotations

import contextlib
import io
import json
import platform
import time
from dataclasses import dataclass
from pathlib import Path

import torch

from .. import __version__
from ..errors import XferError
from ..quiet_tensorflow import quiet_tensorflow
from ..robots import load_sim_model
from ..sim.env import ImitationEnv
from ..sim.pca import MotionPCA, fit_motion_pca, motion_features
from ..sim.reference import Reference, reference_from_motion
from ..sim.task import TaskConfig
from ..store import MotionStore
from .vec_env import RslImitationEnv


@dataclass
class TrainRequest:
    robot: str
    motion_id: str
    task: TaskConfig
    run_dir: Path
    seed: int = 0
    resume: Path | None = None
    budget_s: float | None = None  # stop after this much wall time, whatever the iteration count
    record: bool = True  # log the metrics live to a Rerun recording, ``run_dir/training.rrd``
    snapshot_minutes: tuple[float, ...] = ()  # also export the policy after these many minutes of training


def snapshot_path(run_dir: Path, minutes: float) -> Path:
    """Where a run keeps the policy exported after ``minutes`` of training (``TrainRequest.snapshot_minutes``)."""
    return run_dir / "snapshots" / f"policy_{minutes:g}min.pt"


UNBOUNDED_ITERATIONS = 10**9  # the iteration limit of a run bounded by wall time alone


def with_budget(task: TaskConfig, iterations: int | None, minutes: float | None, envs: int | None = None) -> tuple[TaskConfig, float | None]:
    """The task with its PPO limits set, and the wall-time budget (s): ``minutes`` alone trains for that long,
    ``iterations`` alone for that many iterations, both stop at whichever comes first, neither keeps the task's."""
    if iterations is None and minutes is not None:
        iterations = UNBOUNDED_ITERATIONS
    update = {key: value for key, value in {"iterations": iterations, "envs": envs}.items() if value is not None}
    return task.model_copy(update={"ppo": task.ppo.model_copy(update=update)}), None if minutes is None else 60.0 * minutes


def rsl_config(task: TaskConfig) -> dict:
    ppo = task.ppo
    return {
        "num_steps_per_env": ppo.steps_per_env,
        "save_interval": ppo.save_interval,
        "obs_groups": {"actor": ["policy"], "critic": ["policy", "privileged"]},
        "algorithm": {
            "class_name": "PPO", "learning_rate": ppo.learning_rate, "num_learning_epochs": ppo.epochs,
            "num_mini_batches": ppo.mini_batches, "gamma": ppo.gamma, "lam": ppo.lam, "clip_param": ppo.clip,
            "entropy_coef": ppo.entropy_coef, "desired_kl": ppo.desired_kl, "schedule": "adaptive",
        },
        "actor": {
            "class_name": "MLPModel", "hidden_dims": list(ppo.hidden_dims), "activation": ppo.activation,
            "obs_normalization": ppo.obs_normalization,
            "distribution_cfg": {"class_name": "GaussianDistribution", "init_std": ppo.init_std},
        },
        "critic": {
            "class_name": "MLPModel", "hidden_dims": list(ppo.hidden_dims), "activation": ppo.activation,
            "obs_normalization": ppo.obs_normalization,
        },
    }


def reference_pca(store: MotionStore, robot: str, task: TaskConfig, canonical_joints: list[str]) -> MotionPCA:
    """The PCA of every retargeted reference of ``robot`` in the store."""
    rows = store.catalog(stage="retargeted", robot=robot)
    trajectories = []
    for motion_id in rows["motion_id"]:
        ref = reference_from_motion(store.load(motion_id), canonical_joints)
        trajectories.append(motion_features(ref.base_quat, ref.joint_pos, ref.base_lin_vel, ref.base_ang_vel))
    return fit_motion_pca(trajectories, task.pca.window, task.pca.components)


def load_reference(store: MotionStore, robot: str, motion_id: str) -> Reference:
    motion = store.load(motion_id)
    sim = load_sim_model(robot)
    if motion.stage != "retargeted" or motion.robot != sim.morphology.robot:
        raise XferError(f"motion {motion_id} is {motion.stage} for {motion.robot}; expected a motion retargeted for {sim.morphology.robot}")
    return reference_from_motion(motion, sim.morphology.canonical_joints)


def train(request: TrainRequest, store: MotionStore, progress=None) -> Path:
    """Train, checkpointing into ``request.run_dir``; returns the exported policy's path."""
    quiet_tensorflow()
    from rsl_rl.runners import OnPolicyRunner

    task = request.task
    sim = load_sim_model(request.robot)
    reference = load_reference(store, request.robot, request.motion_id)
    checkpoint = _check_resume(request, sim.morphology.robot)
    pca = reference_pca(store, sim.morphology.robot, task, sim.morphology.canonical_joints) if task.pca.enabled else None
    torch.manual_seed(request.seed)
    torch.set_num_threads(task.threads)  # more threads than cores makes PPO's updates many times slower
    env = RslImitationEnv(ImitationEnv(sim, reference, task, task.ppo.envs, request.seed, pca), cfg={"task": task.model_dump()})
    run_dir = request.run_dir
    (run_dir / "checkpoints").mkdir(parents=True, exist_ok=True)
    config = {
        "robot": sim.morphology.robot, "robot_yaml": str(sim.morphology.spec.path), "motion_id": request.motion_id,
        "seed": request.seed, "task": task.model_dump(), "toolkit_version": __version__,
        "machine": {"platform": platform.platform(), "processor": platform.machine(), "threads": task.threads},
        "observation_size": env.env.observations()[0].shape[1], "action_size": env.num_actions,
    }
    (run_dir / "config.json").write_text(json.dumps(config, indent=2))
    if pca is not None:
        (run_dir / "pca.json").write_text(json.dumps(pca.to_dict()))
    with contextlib.redirect_stdout(io.StringIO()):  # rsl-rl prints the models
        runner = OnPolicyRunner(env, rsl_config(task), log_dir=None, device="cpu")
    start_iteration = 0
    if checkpoint is not None:
        saved = torch.load(checkpoint, weights_only=True)
        runner.alg.load(saved, None, True)
        start_iteration = int(saved["iter"]) + 1
    metrics_path = run_dir / "metrics.jsonl"
    recording = _training_recording(request, metrics_path)
    started = time.perf_counter()
    total = task.ppo.iterations
    observations = env.get_observations()
    pending_snapshots = sorted(request.snapshot_minutes)
    runner.alg.train_mode()
    for iteration in range(start_iteration, start_iteration + total):
        tick = time.perf_counter()
        with torch.inference_mode():
            for _ in range(task.ppo.steps_per_env):
                actions = runner.alg.act(observations)
                observations, rewards, dones, extras = env.step(actions)
                runner.alg.process_env_step(observations, rewards, dones, extras)
            runner.alg.compute_returns(observations)
        collected = time.perf_counter()
        losses = runner.alg.update()
        done = iteration - start_iteration + 1
        line = {
            "iteration": iteration, "collect_s": collected - tick, "learn_s": time.perf_counter() - collected,
            "env_steps": (iteration + 1) * task.ppo.steps_per_env * task.ppo.envs, "elapsed_s": time.perf_counter() - started,
            **{f"loss/{k}": float(v) for k, v in losses.items()}, **env.take_stats(),
        }
        with metrics_path.open("a") as handle:
            handle.write(json.dumps(line) + "\n")
        recording.log(line)
        runner.current_learning_iteration = iteration
        if done % task.ppo.save_interval == 0 or done == total:
            runner.save(str(run_dir / "checkpoints" / f"model_{iteration}.pt"), infos={"robot": sim.morphology.robot, "motion_id": request.motion_id})
        for minutes in pending_snapshots[:]:
            if line["elapsed_s"] >= 60.0 * minutes:
                path = snapshot_path(run_dir, minutes)
                runner.export_policy_to_jit(str(path.parent), path.name)
                pending_snapshots.remove(minutes)
        if progress is not None:
            progress(done, total, line)
        if request.budget_s is not None and line["elapsed_s"] >= request.budget_s:
            if done % task.ppo.save_interval:
                runner.save(str(run_dir / "checkpoints" / f"model_{iteration}.pt"), infos={"robot": sim.morphology.robot, "motion_id": request.motion_id})
            break
    runner.export_policy_to_jit(str(run_dir), "policy.pt")
    recording.close()
    env.env.batch.close()
    return run_dir / "policy.pt"


def _training_recording(request: TrainRequest, metrics_path: Path):
    """The live Rerun recording of the run (a no-op one when off), holding the resumed run's history first."""
    from ..viz.training_log import TRAINING_RECORDING, TrainingRecording

    if not request.record:
        return TrainingRecording(None)
    previous = [json.loads(line) for line in metrics_path.read_text().splitlines() if line.strip()] if metrics_path.is_file() else []
    return TrainingRecording(request.run_dir / TRAINING_RECORDING, previous)


def _check_resume(request: TrainRequest, robot: str) -> Path | None:
    """The checkpoint to resume from, after checking it was trained for this robot and motion."""
    if request.resume is None:
        return None
    path = request.resume
    if path.is_dir():
        checkpoints = sorted(path.glob("checkpoints/model_*.pt"), key=lambda p: int(p.stem.split("_")[1]))
        if not checkpoints:
            raise XferError(f"--resume {path}: no checkpoints/model_<iteration>.pt in it")
        path = checkpoints[-1]
    if not path.is_file():
        raise XferError(f"--resume {path}: no such checkpoint")
    infos = torch.load(path, weights_only=True).get("infos") or {}
    if infos.get("robot") != robot:
        raise XferError(f"--resume {path}: trained for robot {infos.get('robot')!r}, not {robot!r}")
    return path
