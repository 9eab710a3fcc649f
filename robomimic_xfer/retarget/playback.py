"""Open-loop playback of a joint trajectory on a robot in MuJoCo: the paper's replay, and the open-loop baseline.

The robot first stands in the trajectory's first pose (``hold_s``, PD aimed at the setpoint that holds that pose
against gravity), then every control period (1 / fps, 20 ms for 50 Hz data, in whole physics steps that keep each
frame at its recorded time: ``frame_substeps``) the PD targets are set to the trajectory's joint angles and
velocities and physics runs at 1 kHz, on the batched simulation (``sim/batch.py``).
Base pose, base velocity, foot contacts and non-foot floor contacts are recorded once per frame, at the end of its
control period.

A trajectory cut from a gait mid-stride (feet in the air in its first pose: the motion_imitation clips) cannot be
held: the robot falls over during the hold. Given the record's first state (``MovingStart``), such a replay starts
from that state instead, without a hold (reference state initialisation): base orientation (its heading turned to
the world's x), base and joint velocities as recorded, the lowest foot on the floor.

A gait that cannot stand open loop (a pace: its support is one side's two feet, laterally unstable without
feedback) falls during the replay. Given the record's gyro (``GyroAssist``), such a replay is assisted: once per
frame a torque on the base damps its angular velocity toward the recorded one (the damping of each axis is the
robot's composite rotational inertia about it over ``time_constant_s``), held through the frame. Nothing pushes
the base along: its velocity is still the gait's own, what the replay is judged by. ``Playback.assist_torque``
keeps each frame's torque, so a record says how much help its replay needed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..canonical import LEGS
from ..quaternion import quat_multiply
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
    start: str = "hold"  # how the replay started: HOLD, or MOVING (from the record's first state, the hold fell)
    assist_torque: np.ndarray | None = None  # (n, 3) base frame, N m: the assisted replay's torque (None: open loop)

    @property
    def fell(self) -> bool:
        return bool(fallen(self.base_pos[:, 2], self.base_quat, self.standing_height).any())


HOLD, MOVING = "hold", "moving"  # Playback.start: after the hold; from the record's first state (the hold fell)
START_FOOT_MARGIN_M = 0.002  # a moving start's lowest foot this far above the floor, as the settled start's


@dataclass(frozen=True)
class MovingStart:
    """A record's first state, where a replay starts when the first pose cannot be held (``play_open_loop``)."""

    base_quat: np.ndarray  # (4,) w, x, y, z, base to world (its heading is dropped)
    base_lin_vel: np.ndarray  # (3,) base frame, m/s
    base_ang_vel: np.ndarray  # (3,) base frame, rad/s
    joint_vel: np.ndarray  # (dof,) canonical order, rad/s


@dataclass(frozen=True)
class GyroAssist:
    """A record's gyro, which an assisted replay's base torque damps the simulated base's rates toward."""

    rates: np.ndarray  # (frames, 3) base frame, rad/s: the recorded base angular velocity
    time_constant_s: float  # s: the assist shrinks a rate error e-fold in this long (stable above half a frame period)

    def damping(self, sim: SimModel, state: np.ndarray, batch: BatchSim) -> np.ndarray:
        """(3,) N m s/rad: the composite rotational inertia of the whole robot about each base axis at ``state``
        (the free joint's rotational entries of the joint-space inertia) over ``time_constant_s``."""
        import mujoco

        data = mujoco.MjData(sim.model)
        mujoco.mj_setState(sim.model, data, state, batch.spec)
        mujoco.mj_forward(sim.model, data)
        inertia = np.empty((sim.model.nv, sim.model.nv))
        mujoco.mj_fullM(sim.model, data, inertia)
        return np.diag(inertia)[3:6] / self.time_constant_s


def play_open_loop(sim: SimModel, joint_pos: np.ndarray, joint_vel: np.ndarray, fps: float, hold_s: float = 2.0,
                   moving_start: MovingStart | None = None, assist: GyroAssist | None = None) -> Playback:
    """Track ``joint_pos``/``joint_vel`` ((frames, dof), canonical order) with the robot's PD, open loop.

    One copy of the batched simulation (``sim/batch.py``) from the environment's settled start, its solver warm
    start carried from one control period to the next, so it steps exactly as one uninterrupted ``mj_step`` loop.
    Each physics step's floor contacts are those of the state it starts from (as ``mj_step`` finds them).
    With ``moving_start``, a hold that ends fallen (``robots/fall.py``) is replaced by that state (``Playback.start``
    says which start the replay had). With ``assist``, the base is assisted from the first frame on (the hold is not).
    """
    batch = BatchSim(sim, threads=1)
    try:
        return _play(sim, batch, joint_pos, joint_vel, fps, hold_s, moving_start, assist)
    finally:
        batch.close()


def moving_state(sim: SimModel, batch: BatchSim, pose: np.ndarray, start: MovingStart) -> np.ndarray:
    """The simulation state of ``start`` in joint ``pose``: base tilted as recorded, heading along x, lowest foot
    ``START_FOOT_MARGIN_M`` above the floor, base and joint velocities as recorded."""
    import mujoco

    data = mujoco.MjData(sim.model)
    sim.standing_state(data, height_margin=START_FOOT_MARGIN_M, pose=pose)
    w, x, y, z = np.asarray(start.base_quat, dtype=np.float64) / np.linalg.norm(start.base_quat)
    heading = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    quat = quat_multiply(np.array([np.cos(heading / 2), 0.0, 0.0, -np.sin(heading / 2)]), np.array([w, x, y, z]))
    data.qpos[3:7] = quat
    mujoco.mj_kinematics(sim.model, data)
    lowest = min(data.xpos[body][2] for body in sim.foot_bodies.values()) - sim.morphology.foot_radius
    data.qpos[2] += START_FOOT_MARGIN_M - lowest
    rotation = np.empty(9)
    mujoco.mju_quat2Mat(rotation, quat)
    data.qvel[:3] = rotation.reshape(3, 3) @ start.base_lin_vel  # a free joint's linear velocity is in world axes
    data.qvel[3:6] = start.base_ang_vel  # its angular velocity in the body's
    data.qvel[sim.dof_index] = start.joint_vel
    mujoco.mj_forward(sim.model, data)
    return batch.state_of(data)


def frame_substeps(frames: int, fps: float, timestep: float) -> np.ndarray:
    """Physics steps per frame, so that frame k ends at the physics step nearest its recorded time (k + 1) / fps: 20
    each for 50 Hz at 1 kHz; 17 or 16 for 60 Hz (16.7 on average), never a frame of no step."""
    ends = np.maximum(np.round(np.arange(1, frames + 1) / (fps * timestep)).astype(np.int64), np.arange(1, frames + 1))
    return np.diff(ends, prepend=0)


def _play(sim: SimModel, batch: BatchSim, joint_pos: np.ndarray, joint_vel: np.ndarray, fps: float, hold_s: float,
          moving_start: MovingStart | None = None, assist: GyroAssist | None = None) -> Playback:
    import mujoco

    model = sim.model
    schedule = frame_substeps(len(joint_pos), fps, model.opt.timestep)
    state = batch.settled_state(joint_pos[0], hold_s)
    warmstart = batch.final_warmstart()  # zeros when the hold took no step
    started, held = HOLD, state[batch.qpos]
    if moving_start is not None and fallen(held[2], held[3:7], sim.morphology.standing_base_height):
        state, warmstart, started = moving_state(sim, batch, joint_pos[0], moving_start), None, MOVING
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
    if assist is not None:
        if len(assist.rates) != frames:
            raise ValueError(f"the assist has {len(assist.rates)} frames of gyro, the trajectory {frames}")
        damping, applied = assist.damping(sim, state, batch), np.zeros((1, model.nv))
        out["assist_torque"] = np.empty((frames, 3))
    rotation = np.empty(9)
    foot_bodies = [sim.foot_bodies[leg] for leg in LEGS]
    for frame, substeps in enumerate(schedule):
        ctrl = sim.pd_ctrl(joint_pos[frame], joint_vel[frame])[None]
        if assist is None:
            trajectory = batch.step(state[None], ctrl, substeps, warmstart)[0]
        else:  # a free joint's rotational dofs (3:6) are the base's angular velocity and torque, in the base frame
            applied[0, 3:6] = out["assist_torque"][frame] = damping * (assist.rates[frame] - state[batch.qvel][3:6])
            trajectory = batch.step_with_applied_forces(state[None], ctrl, applied, substeps, warmstart)[0]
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
    return Playback(standing_height=sim.morphology.standing_base_height, start=started, **out)
