"""Recordings of a transfer: the source robot, the retargeted reference and the simulated target side by side.

``record_motion`` plays a retargeted motion open loop; ``record_run`` plays a trained run's policy. Both log the
source motion on its own robot (the Go1 replay), the reference on the target, one simulated rollout on the target
(nominal gains, no perturbation), foot markers (green on the floor, grey in the air), non-foot floor contacts as
red markers, the time series under them, the rollout's metrics and, for a run, its training curves; the default
blueprint lays them out. Simulated frame i is the state that step i's reward compares with reference frame i.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import XferError
from ..evaluate.harness import RunSubject, evaluation_with_rollouts, run_subject
from ..evaluate.protocol import load_protocol
from ..retarget.kinematics import LegKinematics, feet_in_world
from ..robots import load_morphology, load_sim_model
from ..run_dir import RunDir
from ..sim.reference import Reference, reference_from_motion
from ..sim.task import load_task
from ..store import MotionStore
from ..atomic import atomic_path
from .blueprint import FOLLOW, default_blueprint
from .curves import log_joint_curves, log_metrics_document, log_series, log_training_line
from .robot import RobotTrack, time_column

APPLICATION = "robomimic-xfer"
NONFOOT_COLOUR = (230, 30, 30)
SPACING = 2.5  # robots stand this many standing heights apart


def record_motion(store: MotionStore, motion_id: str, path: Path) -> Path:
    """A retargeted motion: source, reference, and the reference played open loop on the target."""
    row = store.row(motion_id)
    if row["stage"] != "retargeted":
        raise XferError(f"motion {row['motion_id']} is {row['stage']}: `xfer view` shows retargeted motions "
                        f"(`xfer retarget --robot ROBOT --motion {row['motion_id']}` makes one) or run directories")
    return _record(path, store, row["motion_id"], row["robot"], None, "open loop")


def record_run(store: MotionStore, run_dir: Path, path: Path) -> Path:
    """A trained run: source, reference, the policy on the target, and the run's training curves."""
    subject = run_subject(run_dir)
    return _record(path, store, subject.motion_id, subject.robot, subject, f"policy of {run_dir}")


def _record(path: Path, store: MotionStore, motion_id: str, robot: str, subject: RunSubject | None, what: str) -> Path:
    import rerun as rr

    run_dir = None if subject is None else subject.run_dir
    target_motion = store.load(motion_id)
    source_motion = store.load(target_motion.provenance.parent_id)
    target = load_morphology(robot)
    source = load_morphology(source_motion.robot)
    reference = reference_from_motion(target_motion, target.canonical_joints)
    recorded = reference_from_motion(source_motion, source.canonical_joints)
    protocol = load_protocol(seeds=[0], gain_scales=[1.0], joint_noise_rad=0.0)
    task = subject.task if subject else load_task()
    policy = subject.policy if subject else None
    result, rollouts = evaluation_with_rollouts(store, robot, motion_id, protocol, task, policy, run_dir)
    spacing = SPACING * max(source.standing_base_height, target.standing_base_height)
    with atomic_path(path) as temporary:
        rec = rr.RecordingStream(APPLICATION)
        tracks = {
            "source": RobotTrack(rec, source, "source", spacing),
            "reference": RobotTrack(rec, target, "reference", 0.0),
            "simulated": RobotTrack(rec, target, "simulated", -spacing),
        }
        visual_roles = tuple(role for role, track in tracks.items() if track.draws_visuals)
        rec.save(temporary, default_blueprint=default_blueprint(visual_roles, spacing))
        _log_reference_track(tracks["source"], recorded, f"source: {source.robot} (recorded, replayed)")
        _log_reference_track(tracks["reference"], reference, f"reference: {target.robot} ({target_motion.provenance.params.get('method', 'retargeted')})")
        times = np.arange(rollouts.frames) / reference.fps
        simulated = tracks["simulated"]
        simulated.log_model(f"simulated: {target.robot}, {what}")
        simulated.log_motion(times, rollouts.base_pos[0], rollouts.base_quat[0], rollouts.joint_pos[0])
        simulated.log_feet(times, rollouts.feet_pos[0], rollouts.contacts[0])
        _log_nonfoot_contacts(rec, robot, times, rollouts.states[0], -spacing)
        _log_follow(rec, times, [recorded.base_pos, reference.base_pos, rollouts.base_pos[0]])
        _log_curves(rec, times, target.canonical_joints, reference, rollouts)
        log_metrics_document(rec, f"{target.robot} on {motion_id}: {what} (1 rollout, nominal gains; `xfer eval` for the protocol)", result["metrics"])
        if run_dir is not None:
            for line in RunDir(run_dir).metrics():
                log_training_line(rec, line)
        rec.flush()
        rec.disconnect()
    return path


def _log_reference_track(track: RobotTrack, motion: Reference, label: str) -> None:
    """A recorded or retargeted motion on its robot: model, pose every frame, and its feet with their contacts."""
    times = np.arange(motion.frames) / motion.fps
    track.log_model(label)
    track.log_motion(times, motion.base_pos, motion.base_quat, motion.joint_pos)
    feet = feet_in_world(motion.base_pos, motion.base_quat, LegKinematics(track.morphology).feet_trajectory(motion.joint_pos))
    track.log_feet(times, feet, motion.contacts)


def _log_follow(rec, times: np.ndarray, base_positions: list[np.ndarray]) -> None:
    """``/follow``, the point the 3D view's camera tracks: on the floor under the robots' mean forward position,
    so all of them stay in view at any speed, forward or backward."""
    import rerun as rr

    frames = len(times)
    forward = np.mean([positions[:frames, 0] for positions in base_positions], axis=0)
    rec.send_columns(FOLLOW, indexes=[time_column(times)],
                     columns=rr.Transform3D.columns(translation=np.stack([forward, np.zeros(frames), np.zeros(frames)], axis=1)))
    rec.log(f"{FOLLOW}/marker", rr.Points3D([[0.0, 0.0, 0.0]], radii=0.001), static=True)


def _log_nonfoot_contacts(rec, robot: str, times: np.ndarray, states: np.ndarray, offset: float) -> None:
    """Red markers where a non-foot part touches the floor, every frame (none on most frames of a good gait)."""
    import mujoco
    import rerun as rr

    sim = load_sim_model(robot)
    data = mujoco.MjData(sim.model)
    points = []
    for state in states:
        mujoco.mj_setState(sim.model, data, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        mujoco.mj_fwdPosition(sim.model, data)
        where, role = sim.floor_contacts(data)
        points.append(where[role < 0] + np.array([0.0, offset, 0.0]))
    flat = np.concatenate(points) if points else np.empty((0, 3))
    rec.send_columns(
        "simulated/nonfoot_contacts", indexes=[time_column(times)],
        columns=rr.Points3D.columns(positions=flat, colors=np.tile(np.array(NONFOOT_COLOUR, dtype=np.uint8), (len(flat), 1)),
                                    radii=np.full(len(flat), 0.025)).partition([len(p) for p in points]),
    )


def _log_curves(rec, times: np.ndarray, joints: list[str], reference: Reference, rollouts) -> None:
    frames = len(times)
    log_joint_curves(rec, times, joints, {"reference": reference.joint_pos[:frames], "simulated": rollouts.joint_pos[0]})
    for name, values in rollouts.rewards.items():
        log_series(rec, f"curves/reward/{name}", times, values[0])
    tracking = {
        "joint_error_rad": np.sqrt(np.mean(np.square(rollouts.joint_pos[0] - reference.joint_pos[:frames]), axis=1)),
        "contact_match": np.all(rollouts.contacts[0] == reference.contacts[:frames], axis=1),
        "nonfoot_contact": rollouts.nonfoot[0],
        "forward_velocity/reference": reference.base_lin_vel[:frames, 0],
        "forward_velocity/simulated": rollouts.base_vel[0, :, 0],
        "base_height/reference": reference.base_pos[:frames, 2],
        "base_height/simulated": rollouts.base_pos[0, :, 2],
    }
    for name, values in tracking.items():
        log_series(rec, f"curves/tracking/{name}", times, values.astype(np.float64))


