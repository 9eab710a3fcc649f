"""Play a reference under the evaluation protocol and record every rollout: the arrays the metrics read.

One ``ImitationEnv`` per gain scale, one copy per seed, physics at the models' own 1 kHz (``MODEL_PHYSICS_HZ``,
whatever rate the policy trained at, so every result is comparable), terminations, reference state initialisation and the
task's randomisation off, so every rollout plays the whole reference from the settled first pose on the nominal
model. A robustness sweep (``record_sweep``) plays one copy per (factor value, seed), each with that one factor
fixed. ``policy`` maps actor observations to actions; None is the open-loop baseline (zero correction: the PD tracks
the reference alone).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..robots.mjcf import MODEL_PHYSICS_HZ, SimModel
from ..sim.env import ImitationEnv
from ..sim.randomization import Randomization, nominal_factors
from ..sim.reference import Reference
from ..sim.task import TaskConfig
from .protocol import EvalProtocol

Policy = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Rollouts:
    """Rollouts (R) over the reference's frames (T policy steps; step i tracks reference frame i), with the
    physics substeps (S per step) where effort needs them."""

    fps: float
    physics_dt: float
    joint_pos: np.ndarray  # (R, T, dof) rad
    joint_vel: np.ndarray  # (R, T, dof) rad/s
    joint_target: np.ndarray  # (R, T, dof) rad, the PD targets of each step (reference plus correction)
    base_pos: np.ndarray  # (R, T, 3) m, world
    base_quat: np.ndarray  # (R, T, 4) w x y z
    base_vel: np.ndarray  # (R, T, 6) linear (base frame, m/s) and angular (rad/s) velocity
    contacts: np.ndarray  # (R, T, 4) bool, feet on the floor
    nonfoot: np.ndarray  # (R, T) bool, any non-foot part on the floor
    feet_pos: np.ndarray  # (R, T, 4, 3) m, world
    torque: np.ndarray  # (R, T * S, dof) N m, applied
    torque_joint_vel: np.ndarray  # (R, T * S, dof) rad/s, the joint velocities the torques act at
    states: np.ndarray  # (R, T, nstate) MuJoCo full-physics states (``BatchSim``), for anything else
    rewards: dict[str, np.ndarray]  # name -> (R, T): the total ("reward") and each term

    @property
    def frames(self) -> int:
        return self.joint_pos.shape[1]


def record_rollouts(sim: SimModel, reference: Reference, task: TaskConfig, protocol: EvalProtocol, policy: Policy | None = None,
                    physics_hz: float = MODEL_PHYSICS_HZ) -> Rollouts:
    """Every (gain scale, seed) rollout of ``policy`` on ``reference``, in that order. ``physics_hz``: the evaluation's
    physics rate (the models' own; another rate is for measuring what a coarser model changes, never for results)."""
    quiet = evaluation_task(task, protocol, physics_hz)
    groups = [_record_group(sim.with_gain_scale(scale), reference, quiet, protocol, protocol.seeds, policy) for scale in protocol.gain_scales]
    fields = {key: np.concatenate([group[key] for group in groups]) for key in groups[0] if key != "rewards"}
    rewards = {key: np.concatenate([group["rewards"][key] for group in groups]) for key in groups[0]["rewards"]}
    return Rollouts(fps=reference.fps, physics_dt=1.0 / quiet.control.physics_hz, rewards=rewards, **fields)


def record_sweep(sim: SimModel, reference: Reference, task: TaskConfig, protocol: EvalProtocol, policy: Policy | None = None) -> Rollouts:
    """One rollout per (``protocol.sweep_points`` entry, seed), in that order, at gain scale 1: every factor
    nominal but the point's, fixed at its value."""
    points = protocol.sweep_points
    seeds = [seed for _ in points for seed in protocol.seeds]
    factors = nominal_factors(len(seeds))
    for index, (name, value) in enumerate(points):
        factors[name][index * len(protocol.seeds) : (index + 1) * len(protocol.seeds)] = value
    quiet = evaluation_task(task, protocol)
    group = _record_group(sim, reference, quiet, protocol, seeds, policy, factors)
    rewards = group.pop("rewards")
    return Rollouts(fps=reference.fps, physics_dt=1.0 / quiet.control.physics_hz, rewards=rewards, **group)


def evaluation_task(task: TaskConfig, protocol: EvalProtocol, physics_hz: float = MODEL_PHYSICS_HZ) -> TaskConfig:
    """``task`` as evaluation plays it: physics at the models' own 1 kHz whatever rate the policy trained at, no
    terminations, no reference state initialisation, no randomisation."""
    return task.model_copy(update={
        "control": task.control.model_copy(update={"physics_hz": physics_hz}),
        "terminations": task.terminations.off(),
        "reference_state_init": False,
        "randomization": Randomization(),
        "threads": protocol.threads,
    })


def _record_group(sim: SimModel, reference: Reference, task: TaskConfig, protocol: EvalProtocol, seeds: list[int],
                  policy: Policy | None, factors: dict[str, np.ndarray] | None = None) -> dict:
    """One copy per entry of ``seeds`` (its starting joint noise), with ``factors`` fixed per copy if given."""
    copies = len(seeds)
    env = ImitationEnv(sim, reference, task, copies, seed=protocol.seeds[0], factors=factors)
    joint_slots = np.arange(env.batch.qpos.start, env.batch.qpos.stop)[sim.qpos_index]
    for copy, seed in enumerate(seeds):
        env.states[copy, joint_slots] += np.random.default_rng(seed).normal(0.0, protocol.joint_noise_rad, sim.morphology.dof)
    steps: dict[str, list] = {}
    rewards: dict[str, list] = {}
    try:
        for _ in range(env.max_episode_length):
            actions = np.zeros((copies, env.num_actions)) if policy is None else np.asarray(policy(env.observations()[0]))
            reward, _, _, info = env.step(actions)
            qpos = info.state[:, env.batch.qpos]
            for key, value in (
                ("joint_pos", qpos[:, sim.qpos_index]), ("joint_vel", info.state[:, env.batch.qvel][:, sim.dof_index]),
                ("joint_target", info.joint_target), ("base_pos", qpos[:, :3]), ("base_quat", qpos[:, 3:7]),
                ("base_vel", info.base_velocity), ("contacts", info.contacts), ("nonfoot", info.nonfoot),
                ("feet_pos", info.feet_pos), ("torque", info.torque), ("torque_joint_vel", info.substep_joint_vel),
                ("states", info.state),
            ):
                steps.setdefault(key, []).append(value)
            for name, value in {"reward": reward, **info.terms}.items():
                rewards.setdefault(name, []).append(value)
    finally:
        env.batch.close()
    recorded = {key: np.stack(values, axis=1) for key, values in steps.items()}
    for key in ("torque", "torque_joint_vel"):  # (R, T, S, dof) -> (R, T * S, dof)
        recorded[key] = recorded[key].reshape(copies, -1, sim.morphology.dof)
    recorded["rewards"] = {name: np.stack(values, axis=1) for name, values in rewards.items()}
    return recorded
