"""Open-loop playback of a joint trajectory on a robot in MuJoCo: the paper's replay, and the open-loop baseline.

The robot first stands in the trajectory's first pose (``hold_s``, PD aimed at the setpoint that holds that pose
against gravity), then every control period (1 / fps, 20 ms for 50 Hz data) the PD targets are set to the
trajectory's joint angles and velocities and physics runs at 1 kHz, on the batched simulation (``sim/batch.py``).
Base pose, base velocity, foot contacts and non-foot floor contacts are recorded once per frame, at the end of its
control period.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..canonical import LEGS
from ..robots.fall import fallen
from ..robots.mjcf import SimModel
from ..sim.batch import BatchSim


@dataclass(frozen=True)
class Playback:
    """Per-frame results of an open-loop playback (arrays of length frames)."""

    base_pos: np.ndarray  # (n, 3) world, m; x, y relative to the position after the hold
    base_quat: np.ndarray  # (n, 4) w, x, y, z
    base_lin_vel: np.ndarray  # (n, 3) base frame, m/s
    base_ang_vel: np.ndarray  # (n, 3) base frame, rad/s (what a gyro on the base measures)
    joint_pos: np.ndarray  # (n, dof) canonical order, rad
    feet_pos: np.ndarray  # (n, 4, 3) world positions of the foot frames, m, canonical leg order
    contacts: np.ndarray  # (n, 4) bool, canonical leg order
    nonfoot: np.ndarray  # (n,) bool: a non-foot part touched the floor during the frame
    standing_height: float

    @property
    def fell(self) -> bool:
        return bool(fallen(self.base_pos[:, 2], self.base_quat, self.standing_height).any())


def play_open_loop(sim: SimModel, joint_pos: np.ndarray, joint_vel: np.ndarray, fps: float, hold_s: float = 2.0) -> Playback:
    """Track ``joint_pos``/``joint_vel`` ((frames, dof), canonical order) with the robot's PD, open loop.

    One copy of the batched simulation (``sim/batch.py``) from the environment's settled start, its solver warm
    start carried from one control period to the next, so it steps exactly as one uninterrupted ``mj_step`` loop.
    Each physics step's floor contacts are those of the state it starts from (as ``mj_step`` finds them).
    """
    batch = BatchSim(sim, threads=1)
    try:
        return _play(sim, batch, joint_pos, joint_vel, fps, hold_s)
    finally:
        batch.close()


def _play(sim: SimModel, batch: BatchSim, joint_pos: np.ndarray, joint_vel: np.ndarray, fps: float, hold_s: float) -> Playback:
    import mujoco

    model = sim.model
    substeps = max(1, int(round(1.0 / (fps * model.opt.timestep))))
    state = batch.settled_state(joint_pos[0], hold_s)
    warmstart = batch.final_warmstart()  # zeros when the hold took no step
    origin = state[batch.qpos][:2].copy()
    frames = len(joint_pos)
    out = {
        "base_pos": np.empty((frames, 3)),
        "base_quat": np.empty((frames, 4)),
        "base_lin_vel": np.empty((frames, 3)),
        "base_ang_vel": np.empty((frames, 3)),
        "joint_pos": np.empty((frames, sim.morphology.dof)),
        "feet_pos": np.empty((frames, 4, 3)),
        "contacts": np.zeros((frames, 4), dtype=bool),
        "nonfoot": np.zeros(frames, dtype=bool),
    }
    rotation = np.empty(9)
    foot_bodies = [sim.foot_bodies[leg] for leg in LEGS]
    for frame in range(frames):
        ctrl = sim.pd_ctrl(joint_pos[frame], joint_vel[frame])[None]
        trajectory = batch.step(state[None], ctrl, substeps, warmstart)[0]
        warmstart = batch.final_warmstart()
        foot_steps = np.zeros(4)
        for start in (state, *trajectory[:-1]):
            data = batch.probe(start)
            feet, others = sim.ground_contacts(data)
            foot_steps += feet
            out["nonfoot"][frame] |= others > 0
        out["contacts"][frame] = foot_steps * 2 >= substeps  # in contact for at least half the period
        out["feet_pos"][frame] = data.xpos[foot_bodies] - (*origin, 0.0)  # where the last step started, as mj_step leaves them
        state = trajectory[-1]
        qpos, qvel = state[batch.qpos], state[batch.qvel]
        out["base_pos"][frame] = qpos[:3] - (*origin, 0.0)
        out["base_quat"][frame] = qpos[3:7]
        mujoco.mju_quat2Mat(rotation, qpos[3:7])
        out["base_lin_vel"][frame] = rotation.reshape(3, 3).T @ qvel[:3]
        out["base_ang_vel"][frame] = qvel[3:6]  # a free joint's angular velocity is in its body's frame
        out["joint_pos"][frame] = qpos[sim.qpos_index]
    return Playback(standing_height=sim.morphology.standing_base_height, **out)
