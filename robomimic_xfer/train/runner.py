"""``xfer train``: PPO (rsl-rl-lib) on one retargeted motion or several (a generalist), of one robot or several
(one policy for them all, ``sim/fleet.py``), into a run directory.

The run directory's layout and rules are ``run_dir``'s; each ``metrics.jsonl`` line holds one iteration's reward
terms, tracking, termination causes, episode lengths, losses and timings.
"""

from __future__ import annotations

import contextlib
import io
import math
import platform
import signal
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

from .. import __version__
from ..errors import XferError
from ..evaluate.policies import policy_info
from ..quiet_tensorflow import quiet_tensorflow
from ..retarget.pipeline import retargeted_like
from ..robots import load_robot_spec, load_sim_model
from ..robots.mjcf import SimModel
from ..robots.variants import Variant
from ..run_dir import ResumePoint, RunDir, prepare_new_run, resume_point
from ..sim.backends import check_backend
from ..sim.env import ImitationEnv
from ..sim.fleet import FleetEnv, split_copies
from ..sim.library import MotionLibrary
from ..sim.morphology_randomization import robot_variants
from ..sim.reference import load_reference, reference_from_motion, reference_pca, resampled
from ..sim.task import TaskConfig
from ..store import MotionStore
from .export import export_policy, export_torchscript
from .actor_init import scale_actor_output
from .normalization import pass_descriptor_through
from .vec_env import RslImitationEnv


@dataclass
class TrainRequest:
    robot: str
    motion_ids: list[str]  # one motion (a specialist) or several (a generalist, one policy over all of them)
    task: TaskConfig
    run_dir: Path
    seed: int = 0
    resume: Path | None = None
    init_from: Path | None = None  # fine-tuning: start from this run's (or checkpoint's) weights, any robot and motions
    budget_s: float | None = None  # stop after this much wall time, whatever the iteration count
    record: bool = True  # log the metrics live to a Rerun recording, ``run_dir/training.rrd``
    snapshot_minutes: tuple[float, ...] = ()  # also export the policy after these many minutes of training
    checkpoint_minutes: float = 5.0  # also checkpoint whenever this much wall time passed since the last checkpoint
    force: bool = False  # a new run into a folder with content moves that content aside instead of refusing
    more_robots: dict[str, list[str]] = field(default_factory=dict)  # one policy for several robots: further robot -> its motions

    @property
    def robots(self) -> list[tuple[str, list[str]]]:
        """(robot, its motion ids) of every robot the run trains, ``robot`` first."""
        return [(self.robot, list(self.motion_ids)), *((robot, list(ids)) for robot, ids in self.more_robots.items())]

    @property
    def all_motion_ids(self) -> list[str]:
        return [motion_id for _, ids in self.robots for motion_id in ids]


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


def torch_device(task: TaskConfig) -> str:
    """Where PPO runs: the simulation's CUDA device when the task simulates on one (``--backend warp``), else the CPU.
    Checks the backend and device first (an ``XferError`` names what is missing)."""
    device = check_backend(task.backend, task.device)
    return device if device is not None and device.startswith("cuda") else "cpu"


def train(request: TrainRequest, store: MotionStore, progress=None) -> Path:
    """Train into ``request.run_dir``, checkpointing as it goes; returns the exported policy's path. Everything
    is checked (a resume's or fine-tuning's checkpoint included) before the run folder is touched; Ctrl-C or SIGTERM saves a checkpoint
    and the policy, then raises ``TrainingInterrupted``."""
    quiet_tensorflow()
    from rsl_rl.runners import OnPolicyRunner

    task = request.task
    sims = [load_sim_model(robot) for robot, _ in request.robots]
    names = [sim.morphology.robot for sim in sims]
    _check_fleet(request, names)
    rate = task.control.policy_hz
    libraries = [MotionLibrary.of([load_reference(store, robot, motion_id, rate) for motion_id in ids]) for robot, ids in request.robots]
    variants = _variants(request, store, rate)
    run = RunDir(request.run_dir)
    resume, saved = _resume_point(request, names)
    init, weights = _init_point(request)
    pca = (reference_pca(store, names[0], task.pca.window, task.pca.components, sims[0].morphology.canonical_joints, rate)
           if task.pca.enabled else None)
    device = torch_device(task)
    torch.manual_seed(request.seed)
    torch.set_num_threads(task.threads)  # more threads than cores makes PPO's updates many times slower
    fleet = _fleet(sims + [sim for _, _, sim, _ in variants], libraries + [library for *_, library in variants], task, request.seed, pca)
    env = RslImitationEnv(fleet, cfg={"task": task.model_dump()}, device=device)
    try:
        config = {
            "robot": names[0], "robot_yaml": str(sims[0].morphology.spec.path), "motion_ids": request.all_motion_ids,
            "robots": {name: {"robot_yaml": str(sim.morphology.spec.path), "motion_ids": ids, "envs": member.num_envs}
                       for name, sim, (_, ids), member in zip(names, sims, request.robots, fleet.members)},
            "variants": {variant.name: {"of": robot, "robot_yaml": str(variant.robot_yaml), "factors": variant.factors, "envs": member.num_envs}
                         for (variant, robot, _, _), member in zip(variants, fleet.members[len(names):])},
            "seed": request.seed, "task": task.model_dump(), "toolkit_version": __version__,
            "machine": {"platform": platform.platform(), "processor": platform.machine(), "threads": task.threads},
            "observation_size": fleet.observations()[0].shape[1], "action_size": env.num_actions,
            "resumed_from": None if resume is None else str(resume.checkpoint),
            "initialized_from": None if init is None else str(init.checkpoint),
        }
        with contextlib.redirect_stdout(io.StringIO()):  # rsl-rl prints the models
            runner = OnPolicyRunner(env, rsl_config(task), log_dir=None, device=device)
        scale_actor_output(runner.alg.actor, task.ppo.output_init_scale)  # before any checkpoint replaces the weights
        if init is not None:
            _load_checkpoint(runner, init, weights, config, "--init-from", FINE_TUNED_PARTS)
            _start_at_source_learning_rate(runner, weights)
        start_iteration = 0 if resume is None else _load_checkpoint(runner, resume, saved, config, "--resume") + 1
        pass_descriptor_through(runner, config["observation_size"], len(fleet.members[0].layout.descriptor))
        _prepare_run_dir(request, run, resume)
        run.write_config(config)
        if pca is not None:
            run.write_pca(pca.to_dict())
        recording = _training_recording(request, run)
        try:
            with _sigterm_as_interrupt():
                _learn(request, runner, env, run, recording, start_iteration, names, progress)
        finally:
            recording.close()
    finally:
        fleet.close()
    return run.policy_path


def _check_fleet(request: TrainRequest, names: list[str]) -> None:
    """A run over several robots (or a robot and its variants): distinct robots, the canonical layout, no PCA
    reward (it is fitted per robot)."""
    if len(names) == 1 and not request.task.morphology_randomization.variants:
        return
    twice = sorted({name for name in names if names.count(name) > 1})
    if twice:
        raise XferError(f"robot {', '.join(twice)} given twice; a run over several robots trains each once")
    if request.task.observation.layout != "canonical":
        raise XferError(f"one policy over robots {', '.join(names)} needs observation.layout canonical (docs/train.md), "
                        f"not {request.task.observation.layout!r}")
    if request.task.pca.enabled:
        raise XferError("the PCA motion reward is fitted to one robot's motions; a run over several robots trains without it")


def _variants(request: TrainRequest, store: MotionStore, rate: float) -> list[tuple[Variant, str, SimModel, MotionLibrary]]:
    """(variant, the robot it varies, its model, its library) for every morphology variant of every training robot
    (``morphology_randomization``), each motion retargeted to the variant as the robot's own was, at ``rate``."""
    variation, out = request.task.morphology_randomization, []
    for robot, ids in request.robots:
        for variant in robot_variants(robot, variation, request.seed):
            sim = load_sim_model(variant.robot_yaml)
            joints = sim.morphology.canonical_joints
            library = MotionLibrary.of([resampled(reference_from_motion(retargeted_like(store, motion_id, str(variant.robot_yaml)), joints), rate)
                                        for motion_id in ids])
            out.append((variant, load_robot_spec(robot).name, sim, library))
    return out


def _fleet(sims: list, libraries: list[MotionLibrary], task: TaskConfig, seed: int, pca) -> FleetEnv:
    """One ``ImitationEnv`` per robot, the task's copies split evenly between them, robot k's draws seeded
    ``seed + k`` (made again after the copies' n-th split anew, by a seed of its own drawn from (seed, k, n));
    the members made so far are closed if one fails."""
    def make_member(k: int, envs: int, split: int) -> ImitationEnv:
        own_seed = seed + k if split == 0 else int(np.random.SeedSequence((seed, k, split)).generate_state(1)[0])
        return ImitationEnv(sims[k], libraries[k], task, envs, own_seed, pca)

    members: list[ImitationEnv] = []
    try:
        for k, envs in enumerate(split_copies(task.ppo.envs, len(sims))):
            members.append(make_member(k, envs, 0))
        return FleetEnv(members, remake=make_member)
    except BaseException:
        for member in members:
            member.batch.close()
        raise


class TrainingInterrupted(XferError):
    """Ctrl-C or SIGTERM stopped training; the last finished iteration's checkpoint and policy are saved."""


def _learn(request: TrainRequest, runner, env: RslImitationEnv, run: RunDir, recording, start_iteration: int, robots: list[str],
           progress) -> None:
    """PPO iterations from ``start_iteration`` until the task's iterations or the wall-time budget run out."""
    task = request.task
    infos = {"robot": robots[0], "robots": robots, "motion_ids": request.all_motion_ids, "network": task.network}
    started = last_save = time.perf_counter()
    total = task.ppo.iterations
    steps_per_iteration = task.ppo.steps_per_env * task.ppo.envs  # policy steps, all copies together
    observations = env.get_observations()
    pending_snapshots = sorted(request.snapshot_minutes)
    saved_iteration = start_iteration - 1
    runner.alg.train_mode()

    def save(iteration: int) -> None:
        nonlocal saved_iteration, last_save
        run.save_checkpoint(iteration, lambda path: runner.save(path, infos=infos))
        saved_iteration, last_save = iteration, time.perf_counter()

    try:
        for iteration in range(start_iteration, start_iteration + total):
            tick = time.perf_counter()
            if iteration > start_iteration and iteration % task.motion_sampling.resplit_iterations == 0 and env.env.resplit():
                observations = env.get_observations()
            env.env.widen_randomization(iteration * steps_per_iteration)
            with torch.inference_mode():
                for _ in range(task.ppo.steps_per_env):
                    actions = runner.alg.act(observations)
                    observations, rewards, dones, extras = env.step(actions)
                    runner.alg.process_env_step(observations, rewards, dones, extras)
                runner.alg.compute_returns(observations)
            collected = time.perf_counter()
            losses = runner.alg.update()
            runner.current_learning_iteration = iteration
            done = iteration - start_iteration + 1
            line = {
                "iteration": iteration, "collect_s": collected - tick, "learn_s": time.perf_counter() - collected,
                "env_steps": (iteration + 1) * steps_per_iteration, "elapsed_s": time.perf_counter() - started,
                **{f"loss/{k}": float(v) for k, v in losses.items()}, "learning_rate": float(runner.alg.learning_rate),
                **env.take_stats(),
                **({"randomization/spread": env.env.randomization_spread} if task.randomization.curriculum_steps else {}),
            }
            if not all(math.isfinite(value) for key, value in line.items() if key.startswith("loss/")):
                raise XferError(f"iteration {iteration}: PPO losses are not finite ({', '.join(f'{k} {v}' for k, v in line.items() if k.startswith('loss/'))}); "
                                f"the last good checkpoint is {run.checkpoint_path(saved_iteration) if saved_iteration >= 0 else 'none'}")
            run.append_metrics(line)
            recording.log(line)
            out_of_budget = request.budget_s is not None and line["elapsed_s"] >= request.budget_s
            if (done % task.ppo.save_interval == 0 or done == total or out_of_budget
                    or time.perf_counter() - last_save >= 60.0 * request.checkpoint_minutes):
                save(iteration)
            for minutes in pending_snapshots[:]:
                if line["elapsed_s"] >= 60.0 * minutes:
                    export_torchscript(runner.alg.get_policy(), run.snapshot_path(minutes), policy_info(run))
                    pending_snapshots.remove(minutes)
            if progress is not None:
                progress(done, total, line)
            if out_of_budget:
                break
    except KeyboardInterrupt:
        finished = runner.current_learning_iteration if runner.current_learning_iteration >= start_iteration else None
        if finished is not None and finished != saved_iteration:
            save(finished)
        if saved_iteration >= 0:
            export_policy(runner.alg.get_policy(), run)
        where = f"checkpoint {run.checkpoint_path(saved_iteration)} saved" if saved_iteration >= 0 else "no iteration finished, nothing saved"
        raise TrainingInterrupted(f"training interrupted after iteration {saved_iteration}: {where}; "
                                  f"`xfer train --resume {run.path}` continues it") from None
    export_policy(runner.alg.get_policy(), run)


@contextlib.contextmanager
def _sigterm_as_interrupt():
    """While training, SIGTERM stops it as Ctrl-C does (so the run saves before the process ends)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _training_recording(request: TrainRequest, run: RunDir):
    """The live Rerun recording of the run (a no-op one when off), holding the resumed run's history first."""
    from ..viz.training_log import TrainingRecording

    return TrainingRecording(run.recording_path if request.record else None, run.metrics() if request.record else ())


def _resume_point(request: TrainRequest, robots: list[str]) -> tuple[ResumePoint | None, dict | None]:
    """The checkpoint to resume from and its content, after checking it is one of ``xfer train``'s, trained for
    these robots with this task's network; (None, None) for a new run."""
    if request.resume is None:
        return None, None
    point = resume_point(request.resume)
    saved = _read_checkpoint(point.checkpoint, "--resume")
    infos = saved.get("infos") or {}
    trained = infos.get("robots") or [infos.get("robot")]  # a checkpoint of before multi-robot runs names its one robot
    if trained != robots:
        raise XferError(f"--resume {point.checkpoint}: trained for robot {', '.join(map(str, trained))}, not {', '.join(robots)}")
    differ = _network_differences(point, saved, request.task)
    if differ:
        raise XferError(f"--resume {point.checkpoint}: its networks are not this task's ({'; '.join(differ)}); "
                        "resume with the task it was trained with, or start a new run")
    if point.run is not None and _same_folder(point.run.path, request.run_dir):
        latest = point.run.checkpoints()[-1]
        if latest[0] != point.iteration:
            raise XferError(f"--resume {point.checkpoint}: not the latest checkpoint of {point.run.path} ({latest[1].name} is); "
                            "resume from it into a new --run-dir to branch off")
        trained = point.run.read_config()["motion_ids"]
        if trained != request.all_motion_ids:
            raise XferError(f"--resume {point.run.path}: the run trains {', '.join(trained)}, not {', '.join(request.all_motion_ids)}; "
                            "resume into a new --run-dir to train on other motions")
    return point, saved


def _init_point(request: TrainRequest) -> tuple[ResumePoint | None, dict | None]:
    """The checkpoint a fine-tuning run starts from and its content, after checking it is one of ``xfer train``'s
    with this task's network shape; (None, None) for a run from scratch. Any robot and motions: what must fit is
    the networks' sizes, checked when they are loaded."""
    if request.init_from is None:
        return None, None
    if request.resume is not None:
        raise XferError("give --resume (continue a run: its optimiser, learning rate and iteration count) or --init-from "
                        "(a new run starting from a trained run's weights), not both")
    point = resume_point(request.init_from, "--init-from")
    saved = _read_checkpoint(point.checkpoint, "--init-from")
    differ = _network_differences(point, saved, request.task)
    if differ:
        raise XferError(f"--init-from {point.checkpoint}: its networks are not this task's ({'; '.join(differ)}); "
                        "fine-tune with a task of the same network keys")
    return point, saved


FINE_TUNED_PARTS = {"actor": True, "critic": True, "optimizer": False, "iteration": False}  # what --init-from loads


def _start_at_source_learning_rate(runner, saved: dict) -> None:
    """A fine-tuning run's fresh optimiser starts at the learning rate the source run's adaptive schedule had
    reached, not at ``ppo.learning_rate``: a trained policy's first update at the initial rate undoes much of its
    training (docs/experiments_robots.md, "Zero-shot on its two robots' budget, fine-tuning at the source's
    learning rate"). The schedule adapts it from there."""
    rate = saved["optimizer_state_dict"]["param_groups"][0]["lr"]
    runner.alg.learning_rate = rate
    for group in runner.alg.optimizer.param_groups:
        group["lr"] = rate


def _network_differences(point: ResumePoint, saved: dict, task: TaskConfig) -> list[str]:
    """The network keys (``TaskConfig.network``) where ``saved`` (``point``'s content) differs from ``task``, each naming both values."""
    infos = saved.get("infos") or {}
    # the network the checkpoint records; one written before checkpoints recorded it: its run's task
    network = infos.get("network") or (point.run.read_config()["task"].get("ppo", {}) if point.run is not None else {})
    return [f"ppo.{key}: the checkpoint's {network[key]!r}, this task's {value!r}"
            for key, value in task.network.items() if key in network and network[key] != value]


def _read_checkpoint(path: Path, option: str) -> dict:
    try:
        saved = torch.load(path, weights_only=True)
    except Exception as exc:  # torch raises pickle, zip and runtime errors alike for files it cannot read
        raise XferError(f"{option} {path}: not a checkpoint written by `xfer train` ({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''})") from exc
    if not isinstance(saved, dict) or "actor_state_dict" not in saved or "iter" not in saved:
        raise XferError(f"{option} {path}: not a checkpoint written by `xfer train` (no actor_state_dict / iter)")
    return saved


def _load_checkpoint(runner, point: ResumePoint, saved: dict, config: dict, option: str, parts: dict | None = None) -> int:
    """Load ``parts`` of ``saved`` (``point``'s content; None: everything, as a resume does) into ``runner``;
    returns its iteration. A checkpoint whose networks do not fit this task's observation and action sizes is
    refused here, naming both, before anything is written."""
    try:
        runner.alg.load(saved, parts, True)
    except (RuntimeError, KeyError, ValueError) as exc:
        trained = _trained_sizes(point, saved)
        raise XferError(f"{option} {point.checkpoint}: its networks do not fit this task ({trained}; this task's robot "
                        f"{', '.join(config['robots'])}: observation size {config['observation_size']}, action size {config['action_size']}): "
                        f"{str(exc).splitlines()[0]}") from exc
    return int(saved["iter"])


def _trained_sizes(point: ResumePoint, saved: dict) -> str:
    """What the checkpoint was trained on, in words: its robot, and its run's observation and action sizes."""
    infos = saved.get("infos") or {}
    robot = ", ".join(map(str, infos.get("robots") or [infos.get("robot")]))
    if point.run is None:
        return f"trained for robot {robot}"
    config = point.run.read_config()
    return f"trained for robot {robot}: observation size {config['observation_size']}, action size {config['action_size']}"


def _prepare_run_dir(request: TrainRequest, run: RunDir, resume: ResumePoint | None) -> None:
    """A new run: an empty folder (``force`` moves old content aside). Resuming in place: the metrics after the
    checkpoint are dropped (they are trained again). Branching into a new folder: it starts with the resumed run's
    metrics up to the checkpoint."""
    if resume is not None and resume.run is not None and _same_folder(resume.run.path, run.path):
        run.keep_metrics_until(resume.iteration)
        return
    prepare_new_run(run.path, request.force)
    if resume is not None and resume.run is not None:
        run.keep_metrics_until(resume.iteration, resume.run.metrics())


def _same_folder(a: Path, b: Path) -> bool:
    return a.resolve() == b.resolve()
