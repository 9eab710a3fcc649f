"""Store-level processing and retargeting: pick the motions, process raw ones on the way, store the results."""

from __future__ import annotations

import json

import pandas as pd

from ..canonical import LEGS, field_columns
from ..errors import XferError
from ..motion import Motion, derive_motion
from ..robots import load_morphology, load_robot_spec, load_sim_model
from ..store import MotionStore
from .ik import leg_length
from .kinematics import LegKinematics
from .methods import retarget_method
from .playback import play_open_loop
from .process import process_motion
from .quality import flags, playback_summary, reference_summary



def _children(store: MotionStore, parent_id: str, stage: str) -> pd.DataFrame:
    rows = store.catalog(stage=stage)
    return rows[rows["parent_id"] == parent_id]


def _has_robot_yaml(robot: str) -> bool:
    try:
        load_robot_spec(robot)
    except XferError:
        return False
    return True


def unprocessed_raw(store: MotionStore) -> list[str]:
    """Raw motions whose robot has a robot YAML (so they can be replayed) and that have no processed motion yet."""
    done = set(store.catalog(stage="processed")["parent_id"])
    rows = store.catalog(stage="raw")
    return [row.motion_id for row in rows.itertuples() if row.motion_id not in done and _has_robot_yaml(row.robot)]


def processed_motion(store: MotionStore, motion_id: str) -> Motion:
    """The processed motion of a raw or processed ``motion_id``, processing (and storing) it the first time."""
    row = store.row(motion_id)
    if row["stage"] == "processed":
        return store.load(motion_id)
    if row["stage"] != "raw":
        raise XferError(f"motion {motion_id} is {row['stage']}; expected a raw or processed motion")
    done = _children(store, motion_id, "processed")
    if len(done):
        return store.load(done["motion_id"].iloc[0])
    if not _has_robot_yaml(row["robot"]):
        raise XferError(f"motion {motion_id}: its robot has no robot YAML to replay it on (robot {row['robot']!r})")
    processed = process_motion(store.load(motion_id), load_sim_model(row["robot"]))
    store.add(processed)
    return processed


def source_replay(store: MotionStore, motion_id: str) -> dict | None:
    """The quality record of the open-loop source replay ``motion_id`` descends from (its processed ancestor, or
    itself when processed): recorded and simulated forward velocity, their correlation, the roll, pitch and yaw
    rates' correlations with the recorded gyro, the mean yaw rates, flags, and for a replay that fell open loop and
    was assisted (retarget/process.py) ``assisted`` and its torque over weight x height; None for raw ones.
    With a recorded velocity it also gives ``scaled_forward_mps``, the recorded speed times the leg-length ratio
    of ``motion_id``'s robot to the source robot: the speed a transfer of the same gait should reach."""
    row = store.row(motion_id)
    target_robot = row["robot"]
    while row["stage"] == "retargeted":
        row = store.row(row["parent_id"])
    if row["stage"] != "processed":
        return None
    quality = json.loads(row["quality"])
    keys = ("recorded_forward_mps", "simulated_forward_mps", "forward_correlation", "roll_rate_correlation", "pitch_rate_correlation",
            "yaw_rate_correlation", "recorded_yaw_rate", "simulated_yaw_rate", "assisted", "assist_torque_ratio")
    replay = {"motion_id": row["motion_id"], **{key: quality[key] for key in keys if key in quality}, "flags": flags(quality)}
    if "recorded_forward_mps" in replay:
        ratio = leg_length(load_morphology(target_robot)) / leg_length(load_morphology(row["robot"]))
        replay["scaled_forward_mps"] = ratio * replay["recorded_forward_mps"]
    return replay


def retarget_motion(source: Motion, robot: str, method: str, own_knees: bool = False) -> Motion:
    """``source`` (processed) retargeted to ``robot`` with its quality summary."""
    chosen = retarget_method(method)
    source_robot, target = load_morphology(source.robot), load_morphology(robot)
    data, report = chosen.run(source, source_robot, target, own_knees)
    params = {"method": method, "own_knees": own_knees} if chosen.uses_own_knees else {"method": method}
    motion = derive_motion(
        source,
        data=data,
        stage="retargeted",
        robot=target.robot,
        joint_names=target.joint_names,
        canonical_joints=target.canonical_joints,
        params=params,
        tag=f"{target.robot.replace('_', '')}-{method}",
    )
    motion.quality = report | reference_summary(target, LegKinematics(target), motion.frames, motion.fps) | open_loop_summary(motion, robot)
    return motion


def retargeted_like(store: MotionStore, motion_id: str, robot: str) -> Motion:
    """The source of the retargeted ``motion_id`` retargeted to ``robot`` the way ``motion_id`` was (its method and
    options), not stored: the references of robots that live only in one run (morphology variants)."""
    row = store.row(motion_id)
    if row["stage"] != "retargeted":
        raise XferError(f"motion {row['motion_id']} is {row['stage']}; expected a retargeted motion")
    params = json.loads(row["params"] or "{}")
    return retarget_motion(processed_motion(store, row["parent_id"]), robot, params["method"], params.get("own_knees", False))


def open_loop_summary(motion: Motion, robot: str) -> dict:
    """Play the reference open loop on its robot: falls, non-foot contacts, contact match, forward speed."""
    sim = load_sim_model(robot)
    joints = sim.morphology.canonical_joints
    playback = play_open_loop(
        sim,
        motion.frames[field_columns("joint_pos", joints)].to_numpy(),
        motion.frames[field_columns("joint_vel", joints)].to_numpy(),
        motion.fps,
    )
    contacts = motion.frames[[f"contact_{leg}" for leg in LEGS]].to_numpy()
    summary = playback_summary(playback, motion.fps, contacts)
    summary["open_loop_forward_mps"] = float(playback.base_lin_vel[:, 0].mean())
    return {f"open_loop_{key}" if not key.startswith("open_loop") else key: value for key, value in summary.items()}


def pick_sources(store: MotionStore, robot: str, method: str, motion_ids: list[str] | None) -> list[str]:
    """The motions to retarget: those asked for, else every raw or processed motion not yet retargeted for
    ``robot`` with ``method`` (raw ones whose robot has no YAML are left out)."""
    if motion_ids:
        for motion_id in motion_ids:
            stage = store.row(motion_id)["stage"]
            if stage == "retargeted":
                raise XferError(f"motion {motion_id} is retargeted; expected a raw or processed motion to retarget")
        return list(motion_ids)
    target = load_morphology(robot).robot
    rows = store.catalog()
    retargeted = rows[(rows["stage"] == "retargeted") & (rows["robot"] == target)]
    done_parents = {p for p, params in zip(retargeted["parent_id"], retargeted["params"]) if json.loads(params)["method"] == method}
    processed = rows[rows["stage"] == "processed"]
    return [m for m in processed["motion_id"] if m not in done_parents] + unprocessed_raw(store)


def process_many(store: MotionStore, motion_ids: list[str] | None) -> list[Motion]:
    """Process the raw motions asked for, else every raw motion with a robot YAML and no processed motion yet."""
    return [processed_motion(store, motion_id) for motion_id in motion_ids or unprocessed_raw(store)]


def retarget_many(store: MotionStore, robot: str, method: str, motion_ids: list[str] | None, own_knees: bool = False) -> list[Motion]:
    """Retarget (processing raw motions first) and store; returns the retargeted motions, new or already stored."""
    results = []
    for motion_id in pick_sources(store, robot, method, motion_ids):
        motion = retarget_motion(processed_motion(store, motion_id), robot, method, own_knees)
        store.add(motion)
        results.append(store.load(motion.motion_id))
    return results
