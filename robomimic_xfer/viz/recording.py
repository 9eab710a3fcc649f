"""Recordings of a transfer: the source robot, the retargeted reference and the simulated target side by side.

``record_motion`` plays a retargeted motion open loop; ``record_run`` plays a trained run's policy. Both log the
source motion on its own robot (the Go1 replay), the reference on the target, one simulated rollout on the target
(nominal gains, no perturbation), foot markers (green on the floor, grey in the air), non-foot floor contacts as
red markers, the time series under them, the rollout's metrics and, for a run, its training curves; the default
blueprint lays them out. Simulated frame i is the state that step i's reward compares with reference frame i.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import XferError
from ..evaluate.harness import RunSubject, evaluation_with_rollouts, run_subject
from ..evaluate.protocol import load_protocol
from ..retarget.kinematics import LegKinematics, feet_in_world
from ..motion import slugify
from ..robots import load_morphology, load_sim_model
from ..run_dir import RunDir
from ..sim.reference import Reference, reference_from_motion, resampled
from ..sim.task import load_task
from ..atomic import atomic_path
from ..store import MotionStore
from .blueprint import FOLLOW, default_blueprint
from .curves import log_joint_curves, log_metrics_document, log_series, log_training_line
from .robot import RobotTrack, time_column

APPLICATION = "robomimic-xfer"
NONFOOT_COLOUR = (230, 30, 30)
SPACING = 2.5  # robots stand this many standing heights apart


@dataclass(frozen=True)
class Lane:
    """One simulated robot of a recording: its name (as in the leaderboards) and the run it plays (None: open loop)."""

    name: str
    subject: RunSubject | None = None


def record_motion(store: MotionStore, motion_id: str, path: Path) -> Path:
    """A retargeted motion: source, reference, and the reference played open loop on the target."""
    row = store.row(motion_id)
    if row["stage"] != "retargeted":
        raise XferError(f"motion {row['motion_id']} is {row['stage']}: `xfer view` shows retargeted motions "
                        f"(`xfer retarget --robot ROBOT --motion {row['motion_id']}` makes one) or run directories")
    return _record(path, store, row["motion_id"], row["robot"], [Lane("open loop")])


def record_run(store: MotionStore, run_dir: Path, path: Path, motion_id: str | None = None) -> Path:
    """A trained run: source, reference, the policy on the target (on ``motion_id``, default the run's motion), and
    the run's training curves."""
    subject = run_subject(run_dir, motion_id=motion_id, robot=_robot_of(store, motion_id))
    return _record(path, store, subject.motion_id, subject.robot, [Lane(f"policy of {run_dir}", subject)])


def record_comparison(store: MotionStore, runs: list[tuple[str, Path]], path: Path, motion_id: str | None = None) -> Path:
    """Several runs (name, run directory) of one robot and reference side by side, each in its own lane after the
    open-loop playback; ``motion_id`` plays them all on that motion (default: each run's own)."""
    subjects = [run_subject(run_dir, motion_id=motion_id, robot=_robot_of(store, motion_id)) for _, run_dir in runs]
    first = subjects[0]
    for subject in subjects[1:]:
        if subject.motion_id != first.motion_id:  # a retargeted motion is one robot's, so one reference is one robot
            raise XferError(f"{subject.run_dir} plays {subject.motion_id}, {first.run_dir} {first.motion_id}: "
                            "a comparison needs one robot and one reference")
    lanes = [Lane("open loop")] + [Lane(name, subject) for (name, _), subject in zip(runs, subjects)]
    names = [lane.name for lane in lanes]
    if len(set(names)) < len(names):
        raise XferError(f"two lanes would have the same name ({', '.join(names)}): compare runs of different methods")
    return _record(path, store, first.motion_id, first.robot, lanes)


def _robot_of(store: MotionStore, motion_id: str | None) -> str | None:
    """The robot a retargeted ``motion_id`` is for, which the runs play it on (None: each run's own)."""
    return None if motion_id is None else store.row(motion_id)["robot"]


def _record(path: Path, store: MotionStore, motion_id: str, robot: str, lanes: list[Lane]) -> Path:
    import rerun as rr

    target_motion = store.load(motion_id)
    source_motion = store.load(target_motion.provenance.parent_id)
    target = load_morphology(robot)
    source = load_morphology(source_motion.robot)
    recorded = reference_from_motion(source_motion, source.canonical_joints)
    protocol = load_protocol(seeds=[0], gain_scales=[1.0], joint_noise_rad=0.0)
    open_loop_task = next((lane.subject.task for lane in lanes if lane.subject), None) or load_task()
    reference = resampled(reference_from_motion(target_motion, target.canonical_joints), open_loop_task.control.policy_hz)  # as played

    def play(subject: RunSubject | None):
        if subject is None:
            return evaluation_with_rollouts(store, robot, motion_id, protocol, open_loop_task)
        return evaluation_with_rollouts(store, robot, motion_id, protocol, subject.task, subject.policy, subject.run_dir)

    played = [play(lane.subject) for lane in lanes]
    spacing = SPACING * max(source.standing_base_height, target.standing_base_height)
    single = len(lanes) == 1
    roles = ["simulated"] if single else [f"simulated/{slugify(lane.name)}" for lane in lanes]
    with atomic_path(path) as temporary:
        rec = rr.RecordingStream(APPLICATION)
        tracks = {"source": RobotTrack(rec, source, "source", spacing), "reference": RobotTrack(rec, target, "reference", 0.0)}
        tracks |= {role: RobotTrack(rec, target, role, -spacing * (index + 1)) for index, role in enumerate(roles)}
        visual_roles = tuple(role for role, track in tracks.items() if track.draws_visuals)
        rec.save(temporary, default_blueprint=default_blueprint(visual_roles, spacing, lanes=len(lanes)))
        _log_reference_track(tracks["source"], recorded, f"source: {source.robot} (recorded, replayed)")
        _log_reference_track(tracks["reference"], reference, f"reference: {target.robot} ({target_motion.provenance.params.get('method', 'retargeted')})")
        times = np.arange(min(rollouts.frames for _, rollouts in played)) / reference.fps
        frames = len(times)
        for index, (lane, role, (_, rollouts)) in enumerate(zip(lanes, roles, played)):
            track = tracks[role]
            track.log_model(f"simulated: {target.robot}, {lane.name}")
            track.log_motion(times, rollouts.base_pos[0, :frames], rollouts.base_quat[0, :frames], rollouts.joint_pos[0, :frames])
            track.log_feet(times, rollouts.feet_pos[0, :frames], rollouts.contacts[0, :frames])
            _log_nonfoot_contacts(rec, robot, role, times, rollouts.states[0, :frames], -spacing * (index + 1))
            _log_curves(rec, times, target.canonical_joints, reference, rollouts, None if single else slugify(lane.name), index == 0)
        _log_follow(rec, times, [recorded.base_pos, reference.base_pos, *(rollouts.base_pos[0] for _, rollouts in played)],
                    -spacing * (len(lanes) - 1) / 2)
        title = f"{target.robot} on {motion_id} (1 rollout each, nominal gains; `xfer eval` for the protocol)"
        log_metrics_document(rec, title, {lane.name: result.metrics for lane, (result, _) in zip(lanes, played)})
        if single and lanes[0].subject is not None:
            for line in RunDir(lanes[0].subject.run_dir).metrics():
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


def _log_follow(rec, times: np.ndarray, base_positions: list[np.ndarray], sideways: float = 0.0) -> None:
    """``/follow``, the point the 3D view's camera tracks: on the floor under the robots' mean forward position and
    midway across their lanes (``sideways``), so all of them stay in view at any speed, forward or backward."""
    import rerun as rr

    frames = len(times)
    forward = np.mean([positions[:frames, 0] for positions in base_positions], axis=0)
    rec.send_columns(FOLLOW, indexes=[time_column(times)],
                     columns=rr.Transform3D.columns(translation=np.stack([forward, np.full(frames, sideways), np.zeros(frames)], axis=1)))
    rec.log(f"{FOLLOW}/marker", rr.Points3D([[0.0, 0.0, 0.0]], radii=0.001), static=True)


def _log_nonfoot_contacts(rec, robot: str, lane_role: str, times: np.ndarray, states: np.ndarray, offset: float) -> None:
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
        f"{lane_role}/nonfoot_contacts", indexes=[time_column(times)],
        columns=rr.Points3D.columns(positions=flat, colors=np.tile(np.array(NONFOOT_COLOUR, dtype=np.uint8), (len(flat), 1)),
                                    radii=np.full(len(flat), 0.025)).partition([len(p) for p in points]),
    )


def _log_curves(rec, times: np.ndarray, joints: list[str], reference: Reference, rollouts, lane: str | None = None,
                with_reference: bool = True) -> None:
    """Joint angles, reward terms and tracking per frame (and the reference's, ``with_reference``). One lane
    (``None``): its series are ``simulated``; in a comparison each lane's carry its name, so the methods overlay."""
    frames, who = len(times), lane or "simulated"
    series = {who: rollouts.joint_pos[0, :frames]} | ({"reference": reference.joint_pos[:frames]} if with_reference else {})
    log_joint_curves(rec, times, joints, series)
    for name, values in rollouts.rewards.items():
        log_series(rec, f"curves/reward/{name}" + (f"/{lane}" if lane else ""), times, values[0, :frames])
    per_lane = {
        "joint_error_rad": np.sqrt(np.mean(np.square(rollouts.joint_pos[0, :frames] - reference.joint_pos[:frames]), axis=1)),
        "contact_match": np.all(rollouts.contacts[0, :frames] == reference.contacts[:frames], axis=1),
        "nonfoot_contact": rollouts.nonfoot[0, :frames],
        f"forward_velocity/{who}": rollouts.base_vel[0, :frames, 0],
        f"base_height/{who}": rollouts.base_pos[0, :frames, 2],
    }
    for name, values in per_lane.items():
        path = f"curves/tracking/{name}" + (f"/{lane}" if lane and "/" not in name else "")
        log_series(rec, path, times, values.astype(np.float64))
    if with_reference:
        log_series(rec, "curves/tracking/forward_velocity/reference", times, reference.base_lin_vel[:frames, 0])
        log_series(rec, "curves/tracking/base_height/reference", times, reference.base_pos[:frames, 2])


