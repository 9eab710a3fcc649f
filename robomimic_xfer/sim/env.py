"""The vectorised imitation environment (numpy): N copies of the target robot tracking reference motions.

The copies track a ``MotionLibrary`` (one motion for a specialist, several for a generalist): each episode plays one
motion, drawn by the task's motion sampler (``motion_sampling.py``), from its settled first pose or, with reference
state initialisation, from a random frame.

Every policy step (1 / ``control.policy_hz``, 20 ms at 50 Hz: references recorded at another rate are resampled to
it, ``reference.resampled``) the action sets PD targets (eq. 1): reference angles plus
``action_scale * tanh(action)`` (and velocities plus ``velocity_scale * tanh``), then physics runs
``control.physics_hz / control.policy_hz`` steps (20 at the shipped tasks' 1 kHz, which evaluation always plays at) under the robot's PD (eq. 2), in C threads or on a MuJoCo Warp device (``backends.py``). Observations (eq. 3): base quaternion, joint angles, joint velocities,
cos and sin of 2 pi i / T (T: the last frame of the episode's motion), then the joint targets and foot contacts of
the next ``observation.reference_frames`` reference frames, then the actor's memory of its last
``observation.history_steps`` steps (``history.py``). The critic also sees base height, base velocities, foot
contacts and the reference angles, and with domain randomisation each copy's drawn factors. Every joint block of
the observations and of the actions is laid out by ``observation.layout`` (``joint_layout.py``): the robot's own
joints, or the 12 canonical slots with the robot's morphology descriptor after the actor's observation.
Rewards: eqs. 4-6 (``rewards.py``), optionally plus the PCA motion reward (``pca.py``). Episodes end at the end of
the reference (a time-out) or on the task's terminations (``TERMINATIONS``: non-foot contact, orientation error,
joint error), each logged by cause; ended copies restart by themselves. With the task's ``randomization``
(``randomization.py``) each episode's copy also gets its own friction, payload, motor strength, PD gains, latency and
pushes, and the actor's proprioception noise; an evaluation sweep fixes those factors per copy instead.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..canonical import LEGS
from ..quaternion import quat_rotate_inverse
from ..robots.mjcf import SimModel
from .backends import make_batch
from .history import ObservationHistory
from .joint_layout import joint_layout
from .library import MotionLibrary
from .motion_sampling import MotionSampler
from .pca import MotionPCA, motion_features
from .randomization import Randomizer
from .reference import Reference
from .rewards import joint_error, orientation_error, reward_terms, total_reward
from .task import TaskConfig

TERMINATIONS = ("nonfoot_contact", "orientation", "joints")  # the causes an episode can end on, as logged
RESET_FOOT_MARGIN_M = 0.002  # a reference-state start puts the lowest foot this far above the floor


@dataclass(frozen=True)
class StepInfo:
    """What one policy step did, per copy (leading dimension: envs), before any copy was reset."""

    terms: dict[str, np.ndarray]  # reward term -> (envs,)
    joint_error: np.ndarray  # (envs,) rad, RMS over joints against the reference
    terminations: dict[str, np.ndarray]  # cause (``TERMINATIONS``) -> (envs,) bool
    contact_match: np.ndarray  # (envs,) bool: all four feet as the reference has them
    nonfoot: np.ndarray  # (envs,) bool: a non-foot part on the floor
    base_velocity: np.ndarray  # (envs, 6): linear (base frame, m/s) and angular (rad/s)
    state: np.ndarray  # (envs, nstate) full physics state
    contacts: np.ndarray  # (envs, 4) bool, feet on the floor
    feet_pos: np.ndarray  # (envs, 4, 3) world positions of the foot frames
    frame: np.ndarray  # (envs,) the reference frame each copy tracked
    motion: np.ndarray  # (envs,) the library motion each copy tracked
    episode_steps: np.ndarray  # (envs,) policy steps of each copy's episode so far
    joint_target: np.ndarray  # (envs, dof) rad, this step's PD targets
    torque: np.ndarray  # (envs, substeps, dof) N m, applied
    substep_joint_vel: np.ndarray  # (envs, substeps, dof) rad/s, the joint velocities the torques act at


class ImitationEnv:
    def __init__(self, sim: SimModel, references: Reference | MotionLibrary, task: TaskConfig, envs: int, seed: int = 0,
                 pca: MotionPCA | None = None, factors: dict[str, np.ndarray] | None = None):
        """``factors``: randomisation factors (``randomization.FACTORS``) fixed per copy for every episode, as an
        evaluation sweep uses them; None draws them from the task's ``randomization`` ranges each episode.
        Physics steps at the task's ``control.physics_hz`` (the model's own 1 kHz by default).
        The copies step on the task's simulation ``backend`` and ``device`` (``backends.BACKENDS``)."""
        self.library = references if isinstance(references, MotionLibrary) else MotionLibrary.of(references)
        sim = sim.with_physics_hz(task.control.physics_hz)
        self.sim, self.task, self.num_envs = sim, task, envs
        self.dof = sim.morphology.dof
        self.layout = joint_layout(task.observation.layout, sim.morphology)
        self.action_parts = 2 if task.control.velocity_scale > 0 else 1  # angle corrections, and velocity ones
        self.num_actions = self.layout.width * self.action_parts  # what the policy outputs (``targets`` takes the robot's)
        self.episode_lengths = self.library.lengths - 1  # (M,) policy steps of a whole motion
        self.max_episode_length = int(self.episode_lengths.max())
        self.fps = self.library.fps
        self.substeps = max(1, int(round(1.0 / (self.fps * sim.model.opt.timestep))))
        self.batch = make_batch(sim, envs, task.threads, task.backend, task.device)
        self.rng = np.random.default_rng(seed)
        sampling = task.motion_sampling
        self.sampler = MotionSampler(self.library.motions, sampling.kind, sampling.uniform_share, sampling.smoothing, self.rng)
        # a stream of its own, so randomisation leaves the motion draws and reset frames as they are without it
        self.randomizer = Randomizer(task.randomization, sim, envs, 1.0 / self.fps, np.random.default_rng((seed, 1)), factors)
        self.target_history = np.zeros((envs, self.randomizer.history_length(), 2, self.dof))  # (joint, velocity) targets, newest first
        self.pca = pca if task.pca.enabled else None
        limits = np.array([joint.torque_limit for joint in sim.morphology.joints])
        self.torque_limits = limits
        self.sigmas = dict(task.rewards.sigmas, max_torque=task.rewards.torque_sigma_per_limit * float(limits.max()))
        self.initial_states = np.stack([self.batch.settled_state(first, task.control.hold_s) for first in self.library.joint_pos[:, 0]])
        self.motion = np.zeros(envs, dtype=np.int64)  # the library motion each copy's episode plays
        self.states = self.initial_states[self.motion]
        self.index = np.zeros(envs, dtype=np.int64)
        self.start = np.zeros(envs, dtype=np.int64)  # the frame each copy's episode started at
        self.previous_action = np.zeros((envs, self.dof * self.action_parts))
        self.first = np.ones(envs, dtype=bool)
        self.history = ObservationHistory(envs, task.observation.history_steps, self.layout.width, self.num_actions)
        features = 4 + self.dof + 6  # quaternion, joint angles, base linear and angular velocity
        self.window = np.zeros((envs, task.pca.window, features)) if self.pca else None
        self.contacts = np.zeros((envs, 4), dtype=bool)
        self.foot_bodies = np.array([sim.foot_bodies[leg] for leg in LEGS])
        self.reset(np.arange(envs))

    # --- state ---
    def reset(self, envs: np.ndarray) -> None:
        """Restart ``envs`` on motions drawn by the sampler: at the motion's settled first pose, or (reference state
        initialisation) at a random frame of it."""
        if not len(envs):  # most policy steps restart no copy (an empty draw consumes no randomness)
            return
        self.motion[envs] = self.sampler.sample(len(envs))
        self.randomizer.draw(envs)
        self.states[envs] = self.initial_states[self.motion[envs]]
        self.index[envs] = 0
        if self.task.reference_state_init:
            frames = self.rng.integers(0, self.episode_lengths[self.motion[envs]])
            self.index[envs] = frames
            self.states[envs] = [self._reference_state(motion, frame) for motion, frame in zip(self.motion[envs], frames)]
        self.start[envs] = self.index[envs]
        self.previous_action[envs] = 0.0
        self.first[envs] = True

    def _reference_state(self, motion: int, frame: int) -> np.ndarray:
        """The reference's state at ``frame``, its base lowered or raised so the lowest foot touches the floor
        (a reference made for another robot's height would start the copy in the air or in the ground)."""
        import mujoco

        state = self.initial_states[motion].copy()
        ref, qpos, qvel = self.library, self.batch.qpos, self.batch.qvel
        position = state[qpos].copy()
        position[2] = ref.base_pos[motion, frame, 2]
        position[3:7] = ref.base_quat[motion, frame]
        position[self.sim.qpos_index] = ref.joint_pos[motion, frame]
        state[qpos] = position
        lowest = self.batch.probe(state).xpos[self.foot_bodies][:, 2].min() - self.sim.morphology.foot_radius
        position[2] += RESET_FOOT_MARGIN_M - lowest
        rotation = np.empty(9)
        mujoco.mju_quat2Mat(rotation, ref.base_quat[motion, frame])
        velocity = np.zeros(self.sim.model.nv)
        velocity[:3] = rotation.reshape(3, 3) @ ref.base_lin_vel[motion, frame]
        velocity[3:6] = ref.base_ang_vel[motion, frame]
        velocity[self.sim.dof_index] = ref.joint_vel[motion, frame]
        state[qpos], state[qvel] = position, velocity
        return state

    # --- observations ---
    def _joint_state(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return states[:, self.batch.qpos][:, self.sim.qpos_index], states[:, self.batch.qvel][:, self.sim.dof_index]

    def observations(self) -> tuple[np.ndarray, np.ndarray]:
        """(actor, privileged) observations: the critic sees both."""
        qpos = self.states[:, self.batch.qpos]
        joint_pos, joint_vel, quat = self.randomizer.observation_noise(*self._joint_state(self.states), qpos[:, 3:7])
        phase = 2 * np.pi * self.index / self.episode_lengths[self.motion]
        widen = self.layout.widen
        actor = np.hstack([quat, widen(joint_pos), widen(joint_vel), np.cos(phase)[:, None], np.sin(phase)[:, None], self._upcoming(),
                           self.history.observe(widen(joint_pos), self.first), np.tile(self.layout.descriptor, (self.num_envs, 1))])
        qvel = self.states[:, self.batch.qvel]
        privileged = np.hstack([qpos[:, 2:3], qvel[:, :6], self.contacts, widen(self.library.joint_pos[self.motion, self.index]),
                                self.randomizer.critic_features()])
        return actor, privileged

    def _upcoming(self) -> np.ndarray:
        """(envs, frames * (joint block + 4)): joint targets and foot contacts of the reference frames the next
        policy steps track, from the current one on (the last frame repeats past the end)."""
        last = self.library.lengths[self.motion] - 1
        frames = np.minimum(self.index[:, None] + np.arange(self.task.observation.reference_frames), last[:, None])
        ref, motion = self.library, self.motion[:, None]
        targets = self.layout.widen(ref.joint_pos[motion, frames])
        return np.hstack([targets.reshape(self.num_envs, -1), ref.contacts[motion, frames].reshape(self.num_envs, -1)])

    def terminations(self, nonfoot: np.ndarray, orientation: np.ndarray, joints_rms: np.ndarray) -> dict[str, np.ndarray]:
        """(envs,) bool per cause in ``TERMINATIONS``: which copies end their episode on it (False where it is off)."""
        limits = self.task.terminations
        never = np.zeros(self.num_envs, dtype=bool)
        return {
            "nonfoot_contact": nonfoot > 0 if limits.nonfoot_contact else never,
            "orientation": never if limits.orientation_error_rad is None else orientation > limits.orientation_error_rad,
            "joints": never if limits.joint_rmse_rad is None else joints_rms > limits.joint_rmse_rad,
        }

    # --- stepping ---
    def _correction(self, actions: np.ndarray) -> np.ndarray:
        """The bounded correction the robot receives (rad, and rad/s): what the action-difference term compares;
        ``actions`` are the robot's (``targets``)."""
        scales = np.full(actions.shape[-1], self.task.control.action_scale)
        scales[self.dof :] = self.task.control.velocity_scale
        return scales * np.tanh(actions)

    def targets(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """PD targets (eq. 1) of ``actions`` at the current reference frames; ``actions`` are the robot's joints'
        (envs, parts x dof), out of the layout's slots (``JointLayout.narrow_actions``)."""
        control = self.task.control
        joint_target = self.library.joint_pos[self.motion, self.index] + control.action_scale * np.tanh(actions[:, : self.dof])
        velocity_target = self.library.joint_vel[self.motion, self.index].copy()
        if control.velocity_scale > 0:
            velocity_target += control.velocity_scale * np.tanh(actions[:, self.dof :])
        return joint_target, velocity_target

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, StepInfo]:
        """Advance every copy one policy step on the policy's ``actions`` (envs, ``num_actions``); returns (rewards,
        terminated, time_outs, info)."""
        sim, randomizer = self.sim, self.randomizer
        actions = self.layout.narrow_actions(actions)
        joint_target, velocity_target = self.targets(actions)
        correction = self._correction(actions)
        kicks = randomizer.push(self.index - self.start)
        if kicks.any():
            self.states[:, self.batch.qvel.start : self.batch.qvel.start + 2] += kicks
        applied_joint, applied_velocity = self._applied_targets(joint_target, velocity_target)  # (envs, 1 or substeps, dof)
        ctrl = np.zeros(applied_joint.shape[:2] + (sim.model.nu,))
        ctrl[..., sim.actuator_index] = applied_joint + (sim.kd / sim.kp) * applied_velocity
        trajectory = self.batch.step(self.states, ctrl, self.substeps, models=randomizer.models, model_fields=randomizer.model_fields)
        before = np.concatenate([self.states[:, None], trajectory[:, :-1]], axis=1)
        q_before = before[..., self.batch.qpos][..., sim.qpos_index]
        qd_before = before[..., self.batch.qvel][..., sim.dof_index]
        scale = randomizer.pd_scale()[:, None, None]
        torque = (sim.kp * scale) * (applied_joint - q_before) + (sim.kd * scale) * (applied_velocity - qd_before)
        limits = randomizer.torque_limits(self.torque_limits)[:, None]
        torque = np.clip(torque, -limits, limits)  # what the actuators apply, every substep
        max_torque = np.abs(torque).max(axis=(1, 2))
        self.states = trajectory[:, -1].copy()
        self.contacts, nonfoot, feet = self.batch.ground_contacts(self.states)
        frame, motion = self.index, self.motion.copy()
        quat_ref, joint_ref, contacts_ref = (self.library.base_quat[motion, frame], self.library.joint_pos[motion, frame],
                                             self.library.contacts[motion, frame])
        joint_pos, joint_vel = self._joint_state(self.states)
        quat = self.states[:, self.batch.qpos][:, 3:7]
        base_velocity = self._base_velocity()
        terms = reward_terms(
            quat=quat, quat_ref=quat_ref, joint_pos=joint_pos, joint_pos_ref=joint_ref,
            contacts=self.contacts, contacts_ref=contacts_ref, action=correction,
            previous_action=self.previous_action, first_step=self.first, max_torque=max_torque, sigmas=self.sigmas,
            joint_error_kind=self.task.rewards.joint_error, foot_contact_kind=self.task.rewards.foot_contact_match,
        )
        rewards = total_reward(terms, self.task.rewards.weights)
        if self.pca is not None:
            terms["pca"] = self._pca_reward(quat, joint_pos, base_velocity)
            rewards = rewards + self.task.pca.weight * terms["pca"]
        joints_rms = joint_error(joint_pos, joint_ref, "rms")
        self.sampler.observe(motion, joints_rms)
        causes = self.terminations(nonfoot, orientation_error(quat, quat_ref), joints_rms)
        terminated = np.logical_or.reduce(list(causes.values()))
        self.index = self.index + 1
        time_outs = (self.index >= self.episode_lengths[motion]) & ~terminated
        info = StepInfo(
            terms=terms, joint_error=joints_rms, terminations=causes, contact_match=np.all(self.contacts == contacts_ref, axis=1),
            nonfoot=nonfoot > 0, base_velocity=base_velocity, state=self.states.copy(), contacts=self.contacts.copy(),
            feet_pos=feet, frame=frame, motion=motion, episode_steps=frame - self.start + 1, joint_target=joint_target, torque=torque,
            substep_joint_vel=qd_before,
        )
        self.previous_action = correction
        self.history.push(self.layout.widen_actions(correction))
        self.first[:] = False
        done = terminated | time_outs
        self.reset(np.flatnonzero(done))
        return rewards, terminated, time_outs, info

    def _applied_targets(self, joint_target: np.ndarray, velocity_target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The (joint, velocity) targets the PD acts on, (envs, 1, dof) held for the step or, with latency,
        (envs, substeps, dof): this step's targets delayed by each copy's latency (an episode's first step fills the
        history with its own targets)."""
        if not self.randomizer.latency:
            return joint_target[:, None], velocity_target[:, None]
        self.target_history = np.roll(self.target_history, 1, axis=1)
        self.target_history[:, 0] = np.stack([joint_target, velocity_target], axis=1)
        self.target_history[self.first] = self.target_history[self.first, :1]
        applied = self.randomizer.delayed(self.target_history, self.substeps)
        return applied[:, :, 0], applied[:, :, 1]

    def _base_velocity(self) -> np.ndarray:
        """(envs, 6): base linear (base frame) and angular velocity of every copy."""
        qpos, qvel = self.states[:, self.batch.qpos], self.states[:, self.batch.qvel]
        return np.hstack([quat_rotate_inverse(qpos[:, 3:7], qvel[:, :3]), qvel[:, 3:6]])

    def _pca_reward(self, quat: np.ndarray, joint_pos: np.ndarray, velocities: np.ndarray) -> np.ndarray:
        """Fill each copy's window with its state; on the window's last step, reward its similarity to the
        reference's window in PCA space (the reward is 0 on the other steps, and on windows begun before the episode)."""
        k = self.task.pca.window
        features = motion_features(quat, joint_pos, velocities[:, :3], velocities[:, 3:])
        slot = self.index % k
        self.window[np.arange(self.num_envs), slot] = features
        reward = np.zeros(self.num_envs)
        full = (slot == k - 1) & (self.index - self.start >= k - 1)  # the window holds this episode's steps only
        if full.any():
            ref = self.library
            starts = self.index[full] - (k - 1)
            at = (self.motion[full][:, None], starts[:, None] + np.arange(k))
            reference = motion_features(ref.base_quat[at].reshape(-1, 4), ref.joint_pos[at].reshape(-1, self.dof),
                                        ref.base_lin_vel[at].reshape(-1, 3), ref.base_ang_vel[at].reshape(-1, 3))
            reward[full] = self.pca.reward(self.window[full], reference.reshape(len(starts), k, -1), self.task.pca.sigma)
        return reward
