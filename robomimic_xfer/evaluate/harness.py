"""The evaluation harness: score a trained run, or the open-loop baseline, on its reference under the protocol.

Each evaluation gives one ``EvalResult`` (``result.py``): toolkit version, what was evaluated, the protocol and task,
the metrics (``metrics.py``), the robustness sweep's summary when the protocol has a sweep (``robustness.py``), the
engine that played it (``engines.py``: MuJoCo, or PyBullet for sim-to-sim) and, for a trained run, how long it
trained, on how many steps, on which machine.
"""

from __future__ import annotations

import json
import platform
from dataclasses import dataclass
from pathlib import Path

from .. import __version__
from ..errors import XferError
from ..robots import load_morphology, load_sim_model
from ..robots.mjcf import MODEL_PHYSICS_HZ
from ..run_dir import RunDir, trained_robots
from ..sim.backends import Simulation
from ..sim.pca import MotionPCA
from ..sim.reference import load_reference, reference_pca
from ..sim.task import TaskConfig, load_task
from ..store import MotionStore
from .engines import DEFAULT_ENGINE, engine_recorder
from .metrics import TRACKING, compute_metrics, worse_than
from .policies import load_run_policy
from .protocol import EvalProtocol
from .rollout_export import export_rollouts
from .recording import Policy, Rollouts, record_sweep
from .robustness import robustness_summary
from .result import EvalResult, TrainingSummary

@dataclass(frozen=True)
class RunSubject:
    """A run directory's policy on one motion: robot (name or YAML path), the motion it plays, the task, the
    exported policy (``config["motion_ids"]``: the motions it trained on)."""

    run_dir: Path
    config: dict
    robot: str
    motion_id: str
    task: TaskConfig
    policy: Policy


def evaluate_open_loop(store: MotionStore, robot: str, motion_id: str, protocol: EvalProtocol, task: TaskConfig | None = None,
                       rollouts_out: Path | None = None, engine: str = DEFAULT_ENGINE, simulation: Simulation | None = None) -> EvalResult:
    """The open-loop baseline: the PD tracks the retarget reference ``motion_id`` alone (zero correction).
    ``rollouts_out``: also write the rollouts there as a LeRobot dataset."""
    return evaluation_with_rollouts(store, robot, motion_id, protocol, task or load_task(), rollouts_out=rollouts_out, engine=engine,
                                    simulation=simulation)[0]


def evaluate_run(run_dir: Path, store: MotionStore, protocol: EvalProtocol, policy_format: str = "torchscript",
                 rollouts_out: Path | None = None, motion_id: str | None = None, engine: str = DEFAULT_ENGINE,
                 against_open_loop: bool = True, simulation: Simulation | None = None, robot: str | None = None) -> EvalResult:
    """The trained policy of ``run_dir`` (``xfer train``'s run directory; its exported file in ``policy_format``) on
    ``motion_id`` (any retargeted motion of the run's robot, trained on or not; default: the run's one motion; with
    ``robot``, a motion of that robot, zero-shot, where the policy fits it: ``run_subject``),
    against the open-loop baseline of the same reference (unless ``against_open_loop`` is False): ``open_loop`` holds
    the baseline's tracking metrics and ``worse_than_open_loop`` those on which the policy is worse (empty: it tracks
    at least as well everywhere). ``rollouts_out``: also write the policy's rollouts there as a LeRobot dataset."""
    subject = run_subject(run_dir, policy_format, motion_id and store.row(motion_id)["motion_id"], robot)
    result, _ = evaluation_with_rollouts(store, subject.robot, subject.motion_id, protocol, subject.task, subject.policy,
                                         run_dir, against_open_loop=against_open_loop, rollouts_out=rollouts_out, engine=engine,
                                         simulation=simulation)
    return result.model_copy(update={"policy_format": policy_format, "training": training_summary(run_dir, subject.config)})


def run_subject(run_dir: Path, policy_format: str = "torchscript", motion_id: str | None = None, robot: str | None = None) -> RunSubject:
    """``run_dir``'s policy on ``motion_id``; None picks the motion the run trained on for that robot, which a run
    over several motions lacks. ``robot`` (a name or a robot YAML; None: the run's own, for a run over several
    robots the one that trained on ``motion_id``) plays it on any robot the run trained on, or on another one,
    zero-shot, the motion named: a policy of the canonical observation layout (``sim/joint_layout.py``) fits every
    robot, one of the robot layout the robots with the same canonical joints as its own."""
    run = RunDir(run_dir)
    config = run.read_config()
    task = TaskConfig.model_validate(config["task"])
    trained = trained_robots(config)
    if robot is None and len(trained) > 1:
        robot = next((name for name, entry in trained.items() if motion_id in entry["motion_ids"]), None)
        if robot is None:
            raise XferError(f"{run_dir} trained one policy on robots {', '.join(trained)}: name the robot to play it on (--robot NAME|YAML)"
                            + ("" if motion_id is None else f"; {motion_id} is none of the motions it trained on"))
    other = None if robot is None or robot in trained else load_morphology(robot)
    name = other.robot if other is not None else robot or config["robot"]
    if name in trained:
        yaml_path, motions = trained[name]["robot_yaml"], trained[name]["motion_ids"]
        robot = yaml_path if Path(yaml_path).is_file() else name
    else:
        own = load_morphology(config["robot_yaml"] if Path(config["robot_yaml"]).is_file() else config["robot"])
        if task.observation.layout != "canonical" and other.canonical_joints != own.canonical_joints:
            raise XferError(f"{run_dir}: trained for robot {config['robot']} in observation.layout {task.observation.layout!r}, "
                            f"so its policy drives robots with its joints ({', '.join(own.canonical_joints)}) only, not {other.robot} "
                            f"({other.dof} joints); a policy for other robots is trained with observation.layout canonical (docs/train.md)")
        motions = []
    if motion_id is None and len(motions) != 1:
        raise XferError(f"{run_dir} on robot {name}: name the motion to play (--motion ID, a motion of {name}"
                        + (f"; the run trained on {len(motions)}: {', '.join(motions)})" if motions else ")"))
    return RunSubject(run_dir, config, robot, motion_id or motions[0], task, load_run_policy(run, policy_format))


def training_summary(run_dir: Path, config: dict) -> TrainingSummary:
    """Wall-clock training time (all sessions of a resumed run), iterations, environment steps, machine, physics rate."""
    run = RunDir(run_dir)
    lines = run.metrics()
    if not lines:
        raise XferError(f"{run.metrics_path}: no training iterations recorded")
    return TrainingSummary(
        wall_s=float(sum(line["collect_s"] + line["learn_s"] for line in lines)),
        iterations=int(lines[-1]["iteration"]) + 1,
        env_steps=int(lines[-1]["env_steps"]),
        machine=config.get("machine", {}),
        motion_ids=config.get("motion_ids", []),
        physics_hz=config.get("task", {}).get("control", {}).get("physics_hz", MODEL_PHYSICS_HZ),  # runs before the key: 1 kHz
    )


def evaluation_with_rollouts(store: MotionStore, robot: str, motion_id: str, protocol: EvalProtocol, task: TaskConfig,
                             policy: Policy | None = None, run_dir: Path | None = None,
                             against_open_loop: bool = False, rollouts_out: Path | None = None,
                             engine: str = DEFAULT_ENGINE, simulation: Simulation | None = None) -> tuple[EvalResult, Rollouts]:
    """The result (``training`` left None) and the recorded nominal rollouts of ``policy`` (None: open loop) on
    ``motion_id``, played by ``engine`` (MuJoCo on the task's simulation backend, or on ``simulation``'s where given);
    ``against_open_loop`` also plays the open-loop baseline on the same model,
    engine and reference and adds ``open_loop`` (its tracking metrics) and ``worse_than_open_loop``; a protocol with
    a sweep adds ``robustness`` (MuJoCo only); ``rollouts_out`` also writes the rollouts there as a LeRobot dataset."""
    record = engine_recorder(engine)
    if protocol.sweep and engine != DEFAULT_ENGINE:
        raise XferError(f"the protocol's robustness sweep runs in {DEFAULT_ENGINE} only, not {engine}: use a protocol without a sweep")
    if simulation is not None:
        if engine != DEFAULT_ENGINE:
            raise XferError(f"a simulation backend ({simulation.backend}) chooses how {DEFAULT_ENGINE} runs; engine {engine} has none")
        task = simulation.applied_to(task)
    sim = load_sim_model(robot)
    reference = load_reference(store, robot, motion_id, task.control.policy_hz)
    pca_file = None if run_dir is None else RunDir(run_dir).pca_path
    if pca_file is not None and pca_file.is_file():
        pca, pca_source = MotionPCA.from_dict(json.loads(pca_file.read_text())), "run"
    elif reference.frames < task.pca.window:  # too short for one PCA window: no pca_distance (and no PCA to fit)
        pca, pca_source = None, "store"
    else:
        pca, pca_source = reference_pca(store, sim.morphology.robot, task.pca.window, task.pca.components, sim.morphology.canonical_joints,
                                        task.control.policy_hz), "store"
    rollouts = record(sim, reference, task, protocol, policy)
    if rollouts_out is not None:
        export_rollouts(rollouts, store.load(motion_id), protocol, rollouts_out)
    metrics = compute_metrics(rollouts, reference, sim.morphology, pca, protocol)
    comparison = {}
    if against_open_loop:
        baseline = compute_metrics(record(sim, reference, task, protocol), reference, sim.morphology, pca, protocol)
        comparison = {"open_loop": {key: baseline[key] for key in TRACKING}, "worse_than_open_loop": worse_than(metrics, baseline)}
    if protocol.sweep:
        comparison["robustness"] = robustness_summary(record_sweep(sim, reference, task, protocol, policy), reference, sim.morphology, protocol)
    result = EvalResult(
        toolkit_version=__version__, subject="open-loop" if policy is None else "policy", robot=sim.morphology.robot,
        motion_id=motion_id, run_dir=None if run_dir is None else str(run_dir), protocol=protocol, task=task,
        pca_source=pca_source, evaluated_on={"platform": platform.platform(), "processor": platform.machine()},
        metrics=metrics, engine=engine, **comparison,
    )
    return result, rollouts
